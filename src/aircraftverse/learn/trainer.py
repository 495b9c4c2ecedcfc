"""A seeded, CPU-friendly training loop for the torch surrogates: data holders, losses, fit, predict, checkpoints.

The loop follows the paper's notebook (spec §7.4): mini-batch training, the mean validation loss after every
epoch, and the model state with the best validation loss restored at the end. On top of it: a seed that fixes
initialisation-independent randomness (shuffling, dropout) without touching the caller's global RNG, a time
budget, early stopping and a per-epoch callback for progress display.

Data holders give batches as ``(inputs, target)``; the model is called as ``model(*inputs)`` and the loss as
``loss_fn(output, target)``. :class:`SequenceData` pads each batch to its own longest sequence (the models are
padding-invariant, so this only saves time).
"""

from __future__ import annotations

import contextlib
import io
import math
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor, nn

from ..errors import AircraftVerseError
from .nets import pad_sequences

Optimizer = Literal["sgd", "adam", "adamw"]
StopReason = Literal["epochs", "patience", "time", "diverged"]
Precision = Literal["float32", "bfloat16"]
Target = Tensor | dict[str, Tensor] | None
LossFn = Callable[[Any, Any], Tensor]

__all__ = [
    "Batches",
    "PAPER_CONFIGS",
    "PAPER_LOSSES",
    "FitResult",
    "SequenceData",
    "TargetScale",
    "TensorData",
    "TrainConfig",
    "bce_with_logits_loss",
    "build_model",
    "evaluate_loss",
    "fit",
    "load_state",
    "mse_loss",
    "multitask_loss",
    "predict",
    "predict_heads",
    "save_state",
    "selu_mse_loss",
]


# ----------------------------------------------------------------------------------------------------------------
# configuration and result


@dataclass(frozen=True)
class TrainConfig:
    """Hyper-parameters of :func:`fit`; the defaults are the paper's transformer run (SGD, lr 0.1, clip 0.5).

    Parameters
    ----------
    epochs
        Maximum number of passes over the training data [-].
    batch_size
        Training batch size [examples]; the paper uses 512.
    optimizer
        ``"sgd"``, ``"adam"`` or ``"adamw"``.
    lr, momentum, weight_decay
        Learning rate, SGD momentum (ignored by Adam) and weight decay [-].
    grad_clip
        Maximum global gradient norm, 0 for none [-]; the paper clips at 0.5.
    seed
        Seed of the shuffling and of dropout [-]; the weights are seeded where the model is built
        (:func:`build_model`).
    max_seconds
        Time budget [s], checked after every batch; None for none.
    patience
        Stop after this many epochs without a better validation loss; None for never.
    threads
        Torch intra-op threads during the fit (restored afterwards); None keeps the current setting.
    eval_batch_size
        Batch size of validation passes [examples].
    bucket
        Form each epoch's batches of sequences of similar length (data holders with ``lengths()``): the training
        set is shuffled, cut into pools of :data:`BUCKET_POOL` batches, each pool sorted by length and cut into
        batches, and the batches shuffled. Less padding (random batches of 512 av20k designs are ~1/3 real
        tokens); the same examples per epoch, other batches.
    precision
        Arithmetic of the training passes: ``"float32"``, or ``"bfloat16"`` (mixed precision: the forward pass
        under ``torch.autocast``, weights, gradients, optimiser and loss in float32). Validation and prediction
        always run in float32. bfloat16 pays on CPUs with native bfloat16 (AVX512-BF16, AMX): measured on this
        machine's Zen 4, one core, a paper-size transformer step of 512 designs 9.8 → 4.1 s, the LSTM's
        12.3 → 6.4 s, DGCNN's 3.1 → 3.9 s (slower: keep it float32).
    """

    epochs: int = 300
    batch_size: int = 512
    optimizer: Optimizer = "sgd"
    lr: float = 0.1
    momentum: float = 0.0
    weight_decay: float = 0.0
    grad_clip: float = 0.5
    seed: int = 0
    max_seconds: float | None = None
    patience: int | None = None
    threads: int | None = None
    eval_batch_size: int = 512
    bucket: bool = False
    precision: Precision = "float32"

    def __post_init__(self):
        positive = {"epochs": self.epochs, "batch_size": self.batch_size, "eval_batch_size": self.eval_batch_size}
        for name, value in positive.items():
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"TrainConfig.{name}={value!r}; expected an integer >= 1")
        if self.optimizer not in ("sgd", "adam", "adamw"):
            raise ValueError(f"TrainConfig.optimizer={self.optimizer!r}; expected 'sgd', 'adam' or 'adamw'")
        for name in ("lr", "momentum", "weight_decay", "grad_clip"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"TrainConfig.{name}={value!r}; expected a finite number >= 0")
        if self.lr == 0:
            raise ValueError("TrainConfig.lr=0; expected a learning rate > 0")
        if self.max_seconds is not None and not self.max_seconds > 0:
            raise ValueError(f"TrainConfig.max_seconds={self.max_seconds!r}; expected > 0 or None")
        if self.patience is not None and (not isinstance(self.patience, int) or self.patience < 1):
            raise ValueError(f"TrainConfig.patience={self.patience!r}; expected an integer >= 1 or None")
        if self.threads is not None and (not isinstance(self.threads, int) or self.threads < 1):
            raise ValueError(f"TrainConfig.threads={self.threads!r}; expected an integer >= 1 or None")
        if self.precision not in ("float32", "bfloat16"):
            raise ValueError(f"TrainConfig.precision={self.precision!r}; expected 'float32' or 'bfloat16'")


#: the settings the paper reports (App. D) per baseline; the released notebook used lr 0.1 for the LSTM too
PAPER_CONFIGS: dict[str, TrainConfig] = {
    # the sequence models in bfloat16 mixed precision (2.4x and 1.9x faster on this CPU; the paper: float32 on a GPU)
    "transformer": TrainConfig(epochs=1000, batch_size=512, optimizer="sgd", lr=0.1, grad_clip=0.5,
                               precision="bfloat16"),
    "lstm": TrainConfig(epochs=2000, batch_size=512, optimizer="sgd", lr=0.01, grad_clip=0.5, precision="bfloat16"),
    # paper: "Adam, 200 epochs"; lr and batch size are those of the DGCNN reference code
    "dgcnn": TrainConfig(epochs=200, batch_size=32, optimizer="adam", lr=1e-3, grad_clip=0.0),
}


@dataclass
class FitResult:
    """What :func:`fit` did; epochs are 0-based indices into the loss lists.

    Attributes
    ----------
    train_loss
        Mean training loss per epoch (over the batches seen in that epoch).
    val_loss
        Mean validation loss per epoch (NaN without validation data).
    best_epoch
        Epoch whose state was restored: lowest validation loss, or the last epoch without validation data.
    best_val_loss
        ``val_loss[best_epoch]`` (NaN without validation data).
    seconds
        Wall time of the fit [s].
    stopped_early
        True when the fit ended before ``config.epochs`` (see ``stop_reason``).
    stop_reason
        ``"epochs"``, ``"patience"``, ``"time"`` (budget spent; the last epoch may be partial) or ``"diverged"``
        (non-finite training loss).
    """

    train_loss: list[float] = field(default_factory=list)
    val_loss: list[float] = field(default_factory=list)
    best_epoch: int = -1
    best_val_loss: float = math.nan
    seconds: float = 0.0
    stopped_early: bool = False
    stop_reason: StopReason = "epochs"


# ----------------------------------------------------------------------------------------------------------------
# data holders


class Batches(Protocol):
    """Anything :func:`fit` and :func:`predict` can draw batches from."""

    def __len__(self) -> int: ...

    def batch(self, index: Tensor) -> tuple[tuple[Tensor, ...], Target]: ...


def _as_target(target, n: int) -> Target:
    """Targets as float32 tensors with ``n`` rows (a dict for several targets, None for none)."""
    if target is None:
        return None
    if isinstance(target, Mapping):
        return {str(name): _as_target(value, n) for name, value in target.items()}
    t = torch.as_tensor(np.asarray(target, dtype=np.float32) if not isinstance(target, Tensor) else target,
                        dtype=torch.float32)
    if t.ndim == 0 or t.shape[0] != n:
        raise ValueError(f"target has shape {tuple(t.shape)!r}; expected {n} rows")
    return t


def _take(target: Target, index: Tensor) -> Target:
    """Rows ``index`` of a target (tensor, dict or None)."""
    if target is None:
        return None
    if isinstance(target, dict):
        return {name: value[index] for name, value in target.items()}
    return target[index]


class TensorData:
    """Fixed-shape examples (point clouds, tabular rows) with an optional target; batches are row subsets.

    Parameters
    ----------
    inputs
        One array per model argument, each with ``N`` rows (e.g. ``(points,)`` with points ``(N, P, 3)``).
    target
        ``(N,)`` or ``(N, k)`` array, a dict of those (several targets), or None (prediction only).
    """

    def __init__(self, inputs: Sequence, target=None):
        if len(inputs) == 0:
            raise ValueError("TensorData: inputs is empty; pass one array per model argument")
        self.inputs = tuple(torch.as_tensor(np.asarray(a) if not isinstance(a, Tensor) else a) for a in inputs)
        self.inputs = tuple(a.float() if a.is_floating_point() else a for a in self.inputs)
        n = self.inputs[0].shape[0]
        if any(a.shape[0] != n for a in self.inputs):
            raise ValueError(f"TensorData: inputs have {[a.shape[0] for a in self.inputs]} rows; expected equal")
        self.target = _as_target(target, n)

    def __len__(self) -> int:
        return self.inputs[0].shape[0]

    def batch(self, index: Tensor) -> tuple[tuple[Tensor, ...], Target]:
        """Inputs and target of the examples ``index``."""
        return tuple(a[index] for a in self.inputs), _take(self.target, index)


class SequenceData:
    """Variable-length token sequences, extra per-example arrays and an optional target; batches are padded.

    A batch is ``((tokens, lengths, *extra), target)`` with ``tokens`` ``(B, L_batch, D)`` zero-padded to the
    longest sequence of the batch (see :func:`~aircraftverse.learn.nets.pad_sequences`).

    Parameters
    ----------
    sequences
        ``N`` float arrays ``(L_i, D)``.
    target
        ``(N,)`` or ``(N, k)`` array, a dict of those, or None.
    extra
        Further model arguments with ``N`` rows (e.g. tabular features ``(N, F)``).
    """

    def __init__(self, sequences: Sequence, target=None, extra: Sequence = ()):
        if len(sequences) == 0:
            raise ValueError("SequenceData: no sequences; pass at least one (L, D) array")
        self.sequences = [torch.as_tensor(np.asarray(s) if not isinstance(s, Tensor) else s, dtype=torch.float32)
                          for s in sequences]
        n = len(self.sequences)
        self.extra = tuple(torch.as_tensor(np.asarray(a, dtype=np.float32) if not isinstance(a, Tensor) else a,
                                           dtype=torch.float32) for a in extra)
        if any(a.shape[0] != n for a in self.extra):
            raise ValueError(f"SequenceData: extra arrays have {[a.shape[0] for a in self.extra]} rows; expected {n}")
        self.target = _as_target(target, n)

    def __len__(self) -> int:
        return len(self.sequences)

    def lengths(self) -> Tensor:
        """``(N,)`` int64 number of tokens of each sequence."""
        return torch.tensor([s.shape[0] for s in self.sequences], dtype=torch.int64)

    def batch(self, index: Tensor) -> tuple[tuple[Tensor, ...], Target]:
        """Padded tokens, lengths, extra arrays and target of the examples ``index``."""
        tokens, lengths = pad_sequences([self.sequences[i] for i in index.tolist()])
        return (tokens, lengths, *(a[index] for a in self.extra)), _take(self.target, index)


# ----------------------------------------------------------------------------------------------------------------
# losses and target scaling


def _like(target: Tensor, output: Tensor) -> Tensor:
    """``target`` reshaped to ``output`` (``(B,)`` targets against ``(B, 1)`` outputs)."""
    return target.reshape(output.shape) if target.numel() == output.numel() else target


def bce_with_logits_loss(output: Tensor, target: Tensor) -> Tensor:
    """Binary cross-entropy on logits: the paper's ``BCELoss(sigmoid(output))``, computed without overflow.

    ``binary_cross_entropy_with_logits`` uses the log-sum-exp form, so a confident logit gives a finite loss and
    gradient where ``sigmoid`` followed by ``BCELoss`` saturates (``BCELoss`` clamps log(0) to −100).
    """
    return F.binary_cross_entropy_with_logits(output, _like(target, output).to(output.dtype))


def mse_loss(output: Tensor, target: Tensor) -> Tensor:
    """Mean squared error; use on z-scored targets (:class:`TargetScale`), as the paper does for mass and hover."""
    return F.mse_loss(output, _like(target, output).to(output.dtype))


def selu_mse_loss(output: Tensor, target: Tensor) -> Tensor:
    """The paper's distance loss ``MSE(selu(output), target)`` on min-max scaled targets."""
    return F.mse_loss(F.selu(output), _like(target, output).to(output.dtype))


#: the paper's loss per prediction target of ``prepare_sequence_data`` (spec §7.4)
PAPER_LOSSES: dict[str, LossFn] = {
    "airworthy": bce_with_logits_loss,
    "interference": bce_with_logits_loss,
    "mass": mse_loss,
    "hover": mse_loss,
    "dist": selu_mse_loss,
}


def multitask_loss(kinds: Mapping[str, Literal["binary", "regression"]],
                   weights: Mapping[str, float] | None = None) -> LossFn:
    """A loss for dict outputs: the weighted sum over heads of BCE-with-logits or MSE on the finite targets.

    Targets that are NaN (unknown, e.g. the hover time of a design whose simulation failed) are left out of their
    head's mean; a head with no finite target in a batch adds 0.
    """
    for name, kind in kinds.items():
        if kind not in ("binary", "regression"):
            raise ValueError(f"multitask_loss: kind of {name!r} is {kind!r}; expected 'binary' or 'regression'")
    weights = dict(weights or {})

    def loss(output: Mapping[str, Tensor], target: Mapping[str, Tensor]) -> Tensor:
        """Weighted sum of the per-head losses on finite targets."""
        total = next(iter(output.values())).new_zeros(())
        for name, kind in kinds.items():
            out, tgt = output[name], _like(target[name], output[name]).to(output[name].dtype)
            keep = torch.isfinite(tgt)
            if not bool(keep.any()):
                continue
            fn = F.binary_cross_entropy_with_logits if kind == "binary" else F.mse_loss
            total = total + weights.get(name, 1.0) * fn(out[keep], tgt[keep])
        return total

    return loss


@dataclass(frozen=True)
class TargetScale:
    """A z-score of a regression target: ``z = (y − mean) / std`` (NaN-aware, unbiased std as in the paper)."""

    mean: float
    std: float

    @classmethod
    def from_values(cls, values) -> TargetScale:
        """Mean and unbiased standard deviation of the finite ``values``; std 1 where it would be 0 or undefined."""
        y = np.asarray(values, dtype=np.float64).ravel()
        y = y[np.isfinite(y)]
        if y.size == 0:
            raise ValueError("TargetScale.from_values: no finite values to scale")
        std = float(np.std(y, ddof=1)) if y.size > 1 else 0.0
        return cls(float(np.mean(y)), std if std > 0 else 1.0)

    def transform(self, values) -> np.ndarray:
        """Z-scores of ``values`` (float32)."""
        return ((np.asarray(values, dtype=np.float64) - self.mean) / self.std).astype(np.float32)

    def inverse(self, z) -> np.ndarray:
        """Values of z-scores ``z`` (float64, the target's unit)."""
        return np.asarray(z, dtype=np.float64) * self.std + self.mean


# ----------------------------------------------------------------------------------------------------------------
# fit / predict


@contextlib.contextmanager
def _threads(n: int | None) -> Iterator[None]:
    """Run with ``n`` torch intra-op threads and restore the previous number afterwards."""
    previous = torch.get_num_threads()
    if n is not None:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


def _optimizer(model: nn.Module, config: TrainConfig) -> torch.optim.Optimizer:
    """The optimiser named by ``config``."""
    params = [p for p in model.parameters() if p.requires_grad]
    if config.optimizer == "sgd":
        return torch.optim.SGD(params, lr=config.lr, momentum=config.momentum, weight_decay=config.weight_decay)
    cls = torch.optim.Adam if config.optimizer == "adam" else torch.optim.AdamW
    return cls(params, lr=config.lr, weight_decay=config.weight_decay)


def _index_batches(n: int, batch_size: int, order: Tensor | None = None) -> Iterator[Tensor]:
    """Consecutive slices of ``order`` (default ``0 … n-1``) of at most ``batch_size`` indices."""
    order = torch.arange(n) if order is None else order
    for start in range(0, n, batch_size):
        yield order[start:start + batch_size]


#: batches per pool of a length-bucketed epoch (see ``TrainConfig.bucket``)
BUCKET_POOL = 50


def bucketed_order(order: Tensor, lengths: Tensor, batch_size: int, generator: torch.Generator) -> Tensor:
    """``order`` rearranged so that its consecutive ``batch_size`` slices hold sequences of similar length, in a
    shuffled batch order (see ``TrainConfig.bucket``)."""
    pool = batch_size * BUCKET_POOL
    batches = []
    for start in range(0, len(order), pool):
        part = order[start:start + pool]
        part = part[torch.sort(lengths[part], stable=True).indices]
        batches += list(torch.split(part, batch_size))
    pick = torch.randperm(len(batches), generator=generator)
    return torch.cat([batches[i] for i in pick.tolist()]) if batches else order


def _copy_state(model: nn.Module) -> dict[str, Tensor]:
    """A detached copy of the model's state_dict."""
    return {name: value.detach().clone() for name, value in model.state_dict().items()}


def evaluate_loss(model: nn.Module, data: Batches, loss_fn: LossFn, batch_size: int = 512) -> float:
    """Mean loss of ``model`` over ``data`` in eval mode (batch losses weighted by batch size)."""
    was_training = model.training
    model.eval()
    total, count = 0.0, 0
    try:
        with torch.no_grad():
            for index in _index_batches(len(data), batch_size):
                inputs, target = data.batch(index)
                total += float(loss_fn(model(*inputs), target)) * len(index)
                count += len(index)
    finally:
        model.train(was_training)
    return total / max(count, 1)


def _train_epoch(model, data, loss_fn, optimizer, config, order, deadline) -> tuple[float, bool]:
    """One pass over ``data`` in ``order``; returns the mean batch loss and whether the deadline passed."""
    model.train()
    total, count = 0.0, 0
    for index in _index_batches(len(data), config.batch_size, order):
        if len(index) == 1 and count > 0:
            continue  # a batch of one cannot train BatchNorm; its example is shuffled elsewhere next epoch
        inputs, target = data.batch(index)
        optimizer.zero_grad(set_to_none=True)
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=config.precision == "bfloat16"):
            output = model(*inputs)
        loss = loss_fn(_float32(output), target)
        loss.backward()
        if config.grad_clip > 0:
            nn.utils.clip_grad_norm_(model.parameters(), config.grad_clip)
        optimizer.step()
        total += float(loss.detach()) * len(index)
        count += len(index)
        if not math.isfinite(total) or (deadline is not None and time.perf_counter() > deadline):
            break
    return total / max(count, 1), deadline is not None and time.perf_counter() > deadline


def _float32(output):
    """A model output (a tensor or a mapping of them) in float32: losses are taken in full precision."""
    if isinstance(output, Mapping):
        return {name: value.float() for name, value in output.items()}
    return output.float()


def _save_progress(path: Path, state: dict) -> None:
    """Write a fit's progress atomically (a run cut off mid-write leaves the previous epoch's file)."""
    from .._io import write_atomic

    buf = io.BytesIO()
    torch.save(state, buf)
    write_atomic(path, buf.getvalue())


def _load_progress(path: Path | None, fingerprint: str) -> dict | None:
    """The saved progress of the same fit (same config and data sizes), or None."""
    if path is None or not Path(path).is_file():
        return None
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception:  # damaged (cut off by a crash): start over
        return None
    return state if isinstance(state, dict) and state.get("fingerprint") == fingerprint else None


def fit(model: nn.Module, train: Batches, val: Batches | None = None, loss_fn: LossFn = mse_loss,
        config: TrainConfig = TrainConfig(),
        on_epoch: Callable[[int, float, float, float], None] | None = None,
        progress_file: Path | str | None = None) -> FitResult:
    """Train ``model`` in place on ``train``, restore the state with the best loss on ``val``, leave it in eval mode.

    Parameters
    ----------
    model
        A torch module called as ``model(*inputs)``; its initial weights are the caller's (see
        :func:`build_model`).
    train, val
        Data holders (:class:`SequenceData`, :class:`TensorData` or anything with ``__len__`` and ``batch``);
        without ``val`` the last state is kept and ``patience`` is ignored.
    loss_fn
        ``loss_fn(output, target) -> scalar tensor``, e.g. :func:`bce_with_logits_loss`, :func:`mse_loss`.
    config
        Hyper-parameters; ``config.seed`` fixes the shuffling and dropout, so the same model, data and config give
        identical weights on CPU. The caller's global torch RNG state is restored afterwards.
    on_epoch
        Called after every epoch as ``on_epoch(epoch, train_loss, val_loss, elapsed_s)`` (epoch 0-based,
        val_loss NaN without validation data, elapsed in [s]).
    progress_file
        Where the fit's state (weights, optimiser, best state, curves, random generators, time spent) is saved
        after every epoch; a fit with the same config and data sizes that finds it continues from there and
        ends with the same weights as an uninterrupted one. The time budget counts the time of every run.
        The caller deletes it once the result is kept.

    Returns
    -------
    FitResult
        Loss curves, best epoch, time and why the fit stopped.
    """
    if len(train) == 0:
        raise ValueError("fit: the training data is empty")
    result = FitResult()
    start = time.perf_counter()
    fingerprint = (f"{config!r} {len(train)} {0 if val is None else len(val)} {type(model).__name__} "
                   f"{sum(p.numel() for p in model.parameters())}")
    saved = _load_progress(progress_file, fingerprint)
    spent = 0.0 if saved is None else float(saved["seconds"])
    deadline = None if config.max_seconds is None else start + config.max_seconds - spent
    best_state, since_best, first = None, 0, 0
    lengths = train.lengths() if config.bucket and hasattr(train, "lengths") else None
    with _threads(config.threads), torch.random.fork_rng(devices=[]):
        torch.manual_seed(config.seed)
        shuffle = torch.Generator().manual_seed(config.seed)
        optimizer = _optimizer(model, config)
        if saved is not None:
            model.load_state_dict(saved["model"])
            optimizer.load_state_dict(saved["optimizer"])
            best_state, since_best, first = saved["best_state"], int(saved["since_best"]), int(saved["epoch"]) + 1
            shuffle.set_state(saved["shuffle"])
            torch.set_rng_state(saved["rng"])
            result.train_loss, result.val_loss = list(saved["train_loss"]), list(saved["val_loss"])
            result.best_epoch, result.best_val_loss = int(saved["best_epoch"]), float(saved["best_val_loss"])
            if saved.get("stop_reason"):
                result.stop_reason, result.stopped_early = saved["stop_reason"], bool(saved["stopped_early"])
                first = config.epochs  # the fit had ended: only its result is restored
        for epoch in range(first, config.epochs):
            order = torch.randperm(len(train), generator=shuffle)
            if lengths is not None:
                order = bucketed_order(order, lengths, config.batch_size, shuffle)
            train_loss, out_of_time = _train_epoch(model, train, loss_fn, optimizer, config, order, deadline)
            diverged = not math.isfinite(train_loss)
            val_loss = math.nan if val is None or diverged else evaluate_loss(model, val, loss_fn,
                                                                                config.eval_batch_size)
            result.train_loss.append(train_loss)
            result.val_loss.append(val_loss)
            if val is None:
                if not diverged:  # no selection: keep the last finite state
                    result.best_epoch, best_state = epoch, _copy_state(model)
            elif math.isfinite(val_loss) and not val_loss >= result.best_val_loss:  # NaN best: first finite wins
                result.best_epoch, result.best_val_loss, since_best = epoch, val_loss, 0
                best_state = _copy_state(model)
            else:
                since_best += 1
            if on_epoch is not None:
                on_epoch(epoch, train_loss, val_loss, spent + time.perf_counter() - start)
            reason = ("diverged" if diverged else "time" if out_of_time
                      else "patience" if val is not None and config.patience and since_best >= config.patience
                      else None)
            if reason is not None:
                result.stopped_early = epoch + 1 < config.epochs or reason == "diverged"
                result.stop_reason = reason
            if progress_file is not None:
                _save_progress(Path(progress_file), {
                    "fingerprint": fingerprint, "epoch": epoch, "model": model.state_dict(),
                    "optimizer": optimizer.state_dict(), "best_state": best_state, "since_best": since_best,
                    "shuffle": shuffle.get_state(), "rng": torch.get_rng_state(),
                    "train_loss": result.train_loss, "val_loss": result.val_loss, "best_epoch": result.best_epoch,
                    "best_val_loss": result.best_val_loss, "seconds": spent + time.perf_counter() - start,
                    "stop_reason": reason, "stopped_early": result.stopped_early})
            if reason is not None:
                break
        if best_state is not None:
            model.load_state_dict(best_state)
    model.eval()
    result.seconds = spent + time.perf_counter() - start
    return result


def _predict_batches(model: nn.Module, data: Batches, batch_size: int) -> Iterator[Any]:
    """Model outputs batch by batch in eval mode without gradients (training mode restored afterwards)."""
    was_training = model.training
    model.eval()
    try:
        with torch.no_grad():
            for index in _index_batches(len(data), batch_size):
                inputs, _ = data.batch(index)
                yield model(*inputs)
    finally:
        model.train(was_training)


def predict(model: nn.Module, data: Batches, batch_size: int = 512) -> np.ndarray:
    """``(N, D_out)`` float32 raw outputs (logits or z-scores) of a single-output-tensor model on ``data``."""
    parts = []
    for out in _predict_batches(model, data, batch_size):
        if not isinstance(out, Tensor):
            raise TypeError(f"predict: {type(model).__name__} returns {type(out).__name__}; use predict_heads")
        parts.append(out.float().numpy())
    return np.concatenate(parts, axis=0)


def predict_heads(model: nn.Module, data: Batches, batch_size: int = 512) -> dict[str, np.ndarray]:
    """Head name → ``(N, dim)`` float32 raw outputs of a dict-returning model (e.g. MultiTaskSurrogate)."""
    parts: dict[str, list[np.ndarray]] = {}
    for out in _predict_batches(model, data, batch_size):
        if not isinstance(out, Mapping):
            raise TypeError(f"predict_heads: {type(model).__name__} returns {type(out).__name__}; use predict")
        for name, value in out.items():
            parts.setdefault(name, []).append(value.float().numpy())
    return {name: np.concatenate(values, axis=0) for name, values in parts.items()}


# ----------------------------------------------------------------------------------------------------------------
# building, saving, loading


def _construct(model_cls: type[nn.Module], config: Mapping[str, Any]) -> nn.Module:
    """``model_cls(**config)``; a config it does not accept raises AircraftVerseError."""
    try:
        return model_cls(**dict(config))
    except (TypeError, ValueError) as exc:
        raise AircraftVerseError(f"bad {model_cls.__name__} config {dict(config)!r}: {exc}") from exc


def build_model(model_cls: type[nn.Module], config: Mapping[str, Any] | None = None, seed: int = 0) -> nn.Module:
    """``model_cls(**config)`` with weights drawn from ``seed`` (the caller's global RNG state is left as it was)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return _construct(model_cls, config or {})


def save_state(model: nn.Module, path) -> Path:
    """Write ``model.state_dict()`` (tensors only) to ``path`` atomically and return the path.

    The model's class and constructor config are not stored: keep them next to the file (e.g. in a JSON report)
    and load with :func:`load_state`. An existing file at ``path`` is replaced.
    """
    import io

    from .._io import write_atomic

    path = Path(path)
    buffer = io.BytesIO()
    torch.save(_copy_state(model), buffer)
    write_atomic(path, buffer.getvalue())
    return path


def _first_line(exc: BaseException) -> str:
    """``Type: first line of the message`` of an exception."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _read_state(path: Path) -> dict[str, Tensor]:
    """The state_dict stored at ``path`` (weights only, no code is unpickled)."""
    if not path.is_file():
        raise AircraftVerseError("checkpoint not found; pass the file written by save_state", file=str(path))
    try:
        state = torch.load(io.BytesIO(path.read_bytes()), map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises RuntimeError, UnpicklingError, EOFError, … on a bad file
        raise AircraftVerseError(f"not a readable torch state_dict ({_first_line(exc)})", file=str(path)) from exc
    if not isinstance(state, Mapping) or not all(isinstance(k, str) and isinstance(v, Tensor)
                                                 for k, v in state.items()):
        raise AircraftVerseError("not a state_dict (expected a mapping of names to tensors)", file=str(path))
    return dict(state)


def _mismatch(expected: Mapping[str, Tensor], found: Mapping[str, Tensor]) -> str | None:
    """One line describing how ``found`` differs from ``expected`` (keys, shapes), or None if it fits."""
    missing = [k for k in expected if k not in found]
    unexpected = [k for k in found if k not in expected]
    shapes = [k for k in expected if k in found and tuple(found[k].shape) != tuple(expected[k].shape)]
    problems = []
    if missing:
        problems.append(f"{len(missing)} missing key(s) (e.g. {missing[0]!r})")
    if unexpected:
        problems.append(f"{len(unexpected)} unexpected key(s) (e.g. {unexpected[0]!r})")
    if shapes:
        k = shapes[0]
        problems.append(f"{len(shapes)} shape mismatch(es) (e.g. {k!r}: {tuple(found[k].shape)} in the file, "
                        f"{tuple(expected[k].shape)} in the model)")
    return "; ".join(problems) or None


def load_state(model_cls: type[nn.Module], config: Mapping[str, Any] | None, path) -> nn.Module:
    """A ``model_cls(**config)`` with the weights of ``path`` (written by :func:`save_state`), in eval mode.

    Raises
    ------
    AircraftVerseError
        One line naming the file when it is missing, not a torch state_dict, or does not fit the model (missing
        or unexpected parameters, other shapes: usually another config).
    """
    path = Path(path)
    model = _construct(model_cls, config or {})
    state = _read_state(path)
    problem = _mismatch(model.state_dict(), state)
    if problem:
        raise AircraftVerseError(f"checkpoint does not fit {model_cls.__name__}({dict(config or {})!r}): {problem}",
                                 file=str(path))
    model.load_state_dict(state)
    return model.eval()
