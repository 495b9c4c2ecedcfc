"""The surrogate models: trivial, gradient-boosted trees, the paper's sequence and point-cloud baselines, and ours.

Every model has the same life: ``fit`` on the training split (the validation split picks the best
epoch / number of trees), ``predict`` on :class:`~aircraftverse.learn.data.DesignInputs` (a
probability for a classification task, a value in the task's unit for a regression), ``save`` to a
checkpoint folder without pickled code (LightGBM text models, torch state dicts, JSON) and
:func:`load_model` back.
"""

from __future__ import annotations

import hashlib
import json
import time
from enum import StrEnum
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .. import _libm as libm
from .._io import write_atomic
from ..errors import AircraftVerseError
from .data import DesignInputs
from .feature_columns import BASIC_FEATURES, FEATURE_NAMES
from .tasks import Task

CHECKPOINT_FORMAT = "aircraftverse.surrogate/1"


@dataclass(frozen=True)
class Profile:
    """Training budget of a run: ``quick`` (CI, seconds) or ``full`` (the benchmark on this 2-core machine)."""

    name: str
    gbm_rounds: int
    gbm_leaves: int
    torch_epochs: int
    torch_seconds: float
    transformer: dict
    lstm: dict
    point_points: int
    pointnet: dict
    dgcnn: dict
    batch_size: int
    point_batch_size: int
    threads: int = 1
    gbm_learning_rate: float = 0.03
    #: the torch baselines with the paper's optimisers, batch sizes and target scalings (App. D, ``code/ssm.py``)
    paper: bool = False
    #: stop a torch fit after this many epochs without a better validation loss (None: the time budget only)
    patience: int | None = None
    #: length-bucketed batches for the sequence models (``TrainConfig.bucket``)
    bucket: bool = False
    #: point clouds moved to their centroid (the DGCNN reference code's input)
    center_points: bool = False


PROFILES = {
    "quick": Profile("quick", gbm_rounds=200, gbm_leaves=15, torch_epochs=80, torch_seconds=6.0,
                     transformer=dict(d_model=32, nhead=2, d_hid=64, nlayers=2, dropout=0.1),
                     lstm=dict(emsize=32, hidden=32), point_points=128,
                     pointnet=dict(emb_dims=64, widths=(32, 64), dropout=0.1),
                     dgcnn=dict(k=8, emb_dims=64, widths=(16, 16, 32, 32)),
                     batch_size=64, point_batch_size=32),
    # the paper's architectures; epochs bounded by a time budget per model and task (2 cores, no GPU)
    "full": Profile("full", gbm_rounds=4000, gbm_leaves=63, torch_epochs=1000, torch_seconds=150.0,
                    transformer=dict(d_model=200, nhead=2, d_hid=512, nlayers=8, dropout=0.2),
                    lstm=dict(emsize=200, hidden=512), point_points=512,
                    pointnet=dict(emb_dims=1024, widths=(64, 128), dropout=0.3),
                    dgcnn=dict(k=20, emb_dims=512, widths=(64, 64, 128, 256)),
                    batch_size=256, point_batch_size=32, threads=2),
}
#: the paper's baselines trained to a plateau on this machine: their settings (batch 512, SGD lr 0.1 transformer /
#: 0.01 LSTM, clip 0.5, Adam 1e-3 batch 32 and k = 40 on centred clouds for the point models, min-max + selu for the
#: distance), early stopping after 5 epochs without a better validation loss, resumable epoch by epoch; the time cap
#: (8 h per cell) is a safety net, not the stopping rule
PROFILES["paper"] = Profile(**{**asdict(PROFILES["full"]), "name": "paper", "torch_epochs": 2000,
                               "torch_seconds": 8 * 3600.0, "batch_size": 512,
                               "dgcnn": dict(k=40, emb_dims=512, widths=(64, 64, 128, 256)), "paper": True,
                               "patience": 5, "bucket": True, "center_points": True})
#: the shipped predictors: the full profile's boosting with fewer, smaller trees (the package stays small)
PROFILES["ship"] = Profile(**{**asdict(PROFILES["full"]), "name": "ship", "gbm_rounds": 300, "gbm_leaves": 15,
                              "gbm_learning_rate": 0.1})


def get_profile(name: str) -> Profile:
    """The profile of a name; an unknown one is a user error."""
    if name not in PROFILES:
        raise AircraftVerseError(f"unknown profile {name!r}; expected one of: {', '.join(PROFILES)}")
    return PROFILES[name]


@dataclass
class TrainLog:
    """What a fit did: loss per epoch (or per 50 trees), best step, seconds."""

    train_loss: list[float] = field(default_factory=list)
    val_loss: list[float] = field(default_factory=list)
    best_step: int = -1
    seconds: float = 0.0
    step_name: str = "epoch"
    note: str = ""


class Surrogate:
    """Base class: a model of one task.

    The class attributes describe the model: ``name`` (its registry key), ``needs_points`` (it reads point
    clouds, so it is trained only for the tasks with ``Task.is_point_task``), ``needs_tokens`` (it reads the
    sequence tokens), ``is_tabular`` (it reads the tabular features, so its checkpoint records their names) and
    ``is_torch`` (a torch network: the slow models); ``feature_columns`` names the tabular columns it reads.
    """

    name = "base"
    needs_points = False
    needs_tokens = False
    is_tabular = False
    is_torch = False
    feature_columns: tuple = ()

    def __init__(self, task: Task, profile: Profile, seed: int = 0):
        self.task, self.profile, self.seed = task, profile, seed

    # subclasses implement _fit, predict, _save, _load
    def fit(self, train: DesignInputs, y_train, val: DesignInputs, y_val) -> TrainLog:
        """Train on ``train`` (labels ``y_train``), selecting on ``val``; returns the log."""
        t0 = time.perf_counter()
        y_val = np.asarray(y_val, float)
        log = self._fit(train, np.asarray(y_train, float), val, y_val)
        log.seconds = time.perf_counter() - t0
        if self.task.is_classification and len(val):  # kept for recall thresholds (the generation filter)
            p = self.predict(val)[y_val > 0]
            self.val_positive_probabilities = sorted(round(float(v), 6) for v in p)
        return log

    def config(self) -> dict:
        """What :func:`load_model` needs besides the weights (JSON data)."""
        return {}

    def save(self, folder) -> None:
        """Write the weights into ``folder`` (the caller writes ``model.json``)."""
        self._save(Path(folder))

    def _fit(self, train, y_train, val, y_val) -> TrainLog:  # pragma: no cover - abstract
        raise NotImplementedError

    def predict(self, inputs: DesignInputs) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _save(self, folder: Path) -> None:
        pass

    def _load(self, folder: Path, config: dict) -> None:
        pass


class TrivialModel(Surrogate):
    """The majority class (as a probability: the training share of positives) or the training mean."""

    name = "trivial"

    def _fit(self, train, y_train, val, y_val):
        self.value = float(np.mean(y_train)) if len(y_train) else 0.0
        if self.task.is_classification:
            self.value = 1.0 if self.value > 0.5 else 0.0
        return TrainLog(step_name="-", note="majority class" if self.task.is_classification else "training mean")

    def predict(self, inputs):
        return np.full(len(inputs), self.value)

    def config(self):
        return {"value": self.value}

    def _load(self, folder, config):
        self.value = float(config["value"])


def _lgb():
    try:
        import lightgbm
    except ImportError:  # pragma: no cover - in the learn extra
        raise AircraftVerseError("the gbm and ours models need LightGBM: pip install 'aircraftverse[learn]'") from None
    return lightgbm


def _booster_params(task_kind: str, profile: Profile, seed: int) -> dict:
    return {"objective": "binary" if task_kind == "classification" else "regression",
            "learning_rate": profile.gbm_learning_rate, "num_leaves": profile.gbm_leaves, "min_data_in_leaf": 5,
            "feature_fraction": 0.9, "bagging_fraction": 0.9, "bagging_freq": 1, "lambda_l2": 1.0,
            "seed": seed, "deterministic": True, "force_row_wise": True, "num_threads": profile.threads, "verbose": -1}


def _train_booster(x, y, xv, yv, kind: str, profile: Profile, seed: int, log: TrainLog | None = None, *,
                   weight=None, weight_val=None, min_leaf: int | None = None):
    """A LightGBM booster with early stopping on the validation rows (the number of trees is the 'epoch');
    ``weight``/``weight_val``: optional row weights of both; ``min_leaf``: the fewest training rows per leaf
    (default: the profile's boosting, 5)."""
    lgb = _lgb()
    train = lgb.Dataset(x, y, weight=weight, free_raw_data=False)
    sets, names = [train], ["train"]
    if len(yv):
        sets.append(lgb.Dataset(xv, yv, weight=weight_val, reference=train))
        names.append("val")
    record: dict = {}
    callbacks = [lgb.record_evaluation(record)]
    if len(yv):
        callbacks.append(lgb.early_stopping(max(50, profile.gbm_rounds // 20), verbose=False))
    params = _booster_params(kind, profile, seed)
    if min_leaf is not None:
        params["min_data_in_leaf"] = int(min_leaf)
    booster = lgb.train(params, train, num_boost_round=profile.gbm_rounds,
                        valid_sets=sets, valid_names=names, callbacks=callbacks)
    if log is not None:
        metric = next(iter(record.get("train", {"": []})), None)
        if metric:
            log.train_loss = [float(v) for v in record["train"][metric][::10]]
            log.val_loss = [float(v) for v in record.get("val", {}).get(metric, [])[::10]]
            log.step_name = f"10 trees ({metric})"
        log.best_step = int(booster.best_iteration or booster.current_iteration())
    return booster


def _model_text(booster) -> str:
    """The booster as LightGBM's text format, cut at the best iteration (the trees after it are never used)."""
    best = booster.best_iteration or None
    return booster.model_to_string(num_iteration=best)


def _load_booster(path: Path):
    lgb = _lgb()
    if not path.is_file():
        raise AircraftVerseError("checkpoint file missing", file=str(path))
    try:
        return lgb.Booster(model_str=path.read_text(encoding="utf-8"))
    except Exception as err:  # LightGBM raises LightGBMError / ValueError on a damaged model
        raise AircraftVerseError(f"not a readable LightGBM model ({type(err).__name__})", file=str(path)) from None


def _basic(x: np.ndarray) -> np.ndarray:
    """The columns of :data:`~aircraftverse.learn.features.BASIC_FEATURES` of a feature matrix."""

    return x[:, [FEATURE_NAMES.index(n) for n in BASIC_FEATURES]]


class GBMModel(Surrogate):
    """LightGBM on the plain tabular features (:data:`aircraftverse.learn.features.BASIC_FEATURES`)."""

    name = "gbm"
    is_tabular = True
    feature_columns = BASIC_FEATURES

    def _fit(self, train, y_train, val, y_val):
        log = TrainLog()
        self.booster = _train_booster(_basic(train.features), y_train, _basic(val.features), y_val, self.task.kind,
                                      self.profile, self.seed, log)
        return log

    def predict(self, inputs):
        return np.asarray(self.booster.predict(_basic(inputs.features)), dtype=np.float64)

    def _save(self, folder):
        write_atomic(folder / "booster.txt", _model_text(self.booster))

    def _load(self, folder, config):
        self.booster = _load_booster(folder / "booster.txt")


class GBMPhysicsModel(GBMModel):
    """LightGBM with the ``gbm`` baseline's settings and plain targets on all features, physics screen included:
    the ablation between ``gbm`` (what the physics features add) and ``ours`` (what the target shaping adds)."""

    name = "gbm_physics"
    feature_columns = FEATURE_NAMES

    def _fit(self, train, y_train, val, y_val):
        log = TrainLog()
        self.booster = _train_booster(train.features, y_train, val.features, y_val, self.task.kind, self.profile,
                                      self.seed, log)
        return log

    def predict(self, inputs):
        return np.asarray(self.booster.predict(inputs.features), dtype=np.float64)


#: weights of the hurdle product tried against the direct regression (on the validation split)
_BLEND_WEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)
#: the hurdle gate's fewest training rows per leaf, as a share of the training split (at least 5): 50 leaves
#: of av20k's 13,983, picked on the validation log-loss (range gate 0.087 -> 0.083 against 5 rows; hover time
#: and max speed alike)
_GATE_MIN_LEAF_SHARE = 0.0036


class OursMode(StrEnum):
    """How :class:`OursModel` shapes its target: the boosted trees alone, a hurdle (zero-inflated targets) or a
    ratio to a closed-form estimate (the mass)."""

    PLAIN = "plain"
    HURDLE = "hurdle"
    RATIO = "ratio"


class OursModel(Surrogate):
    """Ours: physics features + gradient boosting, shaped by what the labels are.

    * Zero-inflated targets (``Task.is_zero_inflated``: hover time, max distance, max speed are 0 when
      nothing trims) are a hurdle model: P(y > 0) from a classifier (with larger leaves: calibrated
      probabilities matter more than sharp ones) times E[y | y > 0] from a regressor
      trained on the positive designs only (the product is the MSE-optimal prediction), blended with a
      direct regressor at the weight that does best on the validation split.
      Where the task has a scale feature (``Task.scale_feature``: the battery energy for the hover time and the
      range) the regressor learns the target per unit of it, weighted by its square.
    * A target with a closed-form estimate among the features (``Task.estimate_feature``: the mass) is
      learnt as the ratio to it (so the trees only correct the estimate's 5–10 % bias per part mix).
    * Classification tasks: boosting with more trees and leaves than the ``gbm`` baseline.
    """

    name = "ours"
    is_tabular = True
    feature_columns = FEATURE_NAMES
    #: the hurdle regressor's scale feature (``Task.scale_feature``), or None
    scale_feature: str | None = None

    def _fit(self, train, y_train, val, y_val):
        log = TrainLog()
        params = Profile(**{**asdict(self.profile), "gbm_leaves": self.profile.gbm_leaves * 2,
                            "gbm_rounds": self.profile.gbm_rounds * 2})
        self.mode = OursMode.PLAIN
        if self.task.is_zero_inflated:
            self.mode = OursMode.HURDLE
            pos, pos_v = y_train > 0, y_val > 0
            if pos.sum() < 5:
                raise AircraftVerseError(f"too few designs with {self.task.column} > 0 in the training split "
                                         f"({int(pos.sum())}) to fit the {self.task.name} model")
            self.gate = _train_booster(train.features, pos.astype(float), val.features, pos_v.astype(float),
                                       "classification", params, self.seed, log,
                                       min_leaf=max(5, round(_GATE_MIN_LEAF_SHARE * len(y_train))))
            # with a scale feature the regressor learns the target per unit of it, weighted by its square
            # (the loss stays the squared error in the target's units); a ratio extrapolates to the
            # longest ranges, which few training designs reach
            self.scale_feature = self.task.scale_feature
            s_tr, s_va = self._scale(train.features[pos]), self._scale(val.features[pos_v])
            self.booster = _train_booster(train.features[pos], y_train[pos] / s_tr, val.features[pos_v],
                                          y_val[pos_v] / s_va, "regression", params, self.seed + 1,
                                          weight=s_tr**2 if self.scale_feature else None,
                                          weight_val=s_va**2 if self.scale_feature else None)
            # a direct regressor on all designs, blended with the hurdle product at the weight that
            # scores best on the validation split (the two err on different designs)
            self.direct = _train_booster(train.features, y_train, val.features, y_val, "regression", params,
                                         self.seed + 2)
            self.blend = 1.0
            if len(y_val) > 1 and np.var(y_val) > 0:
                hurdle, direct = self._parts(val.features)
                scores = {w: -np.mean((w * hurdle + (1.0 - w) * direct - y_val) ** 2) for w in _BLEND_WEIGHTS}
                self.blend = max(scores, key=scores.get)
            per = f" per unit of {self.scale_feature}" if self.scale_feature else ""
            log.note = (f"hurdle: P(y>0) x E[y | y>0]{per}, blended {self.blend:.2f} : {1 - self.blend:.2f} "
                        "with a direct regressor")
        elif self.task.estimate_feature is not None:
            self.mode = OursMode.RATIO
            est = FEATURE_NAMES.index(self.task.estimate_feature)
            ratio = y_train / np.maximum(train.features[:, est], 1e-6)
            ratio_v = y_val / np.maximum(val.features[:, est], 1e-6)
            self.booster = _train_booster(train.features, ratio, val.features, ratio_v, "regression", params,
                                          self.seed, log)
            log.note = "ratio to the closed-form mass estimate"
        else:
            self.booster = _train_booster(train.features, y_train, val.features, y_val, self.task.kind, params,
                                          self.seed, log)
        return log

    def _scale(self, x) -> np.ndarray:
        """The scale feature's column of ``x`` (floored at 1e-3), or ones without one."""
        if not self.scale_feature:
            return np.ones(len(x))
        return np.maximum(x[:, FEATURE_NAMES.index(self.scale_feature)], 1e-3)

    def _parts(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(hurdle product, direct regression) of a hurdle model, both clipped at 0."""
        hurdle = self.gate.predict(x) * np.maximum(self.booster.predict(x), 0.0) * self._scale(x)
        direct = np.maximum(self.direct.predict(x), 0.0) if self.direct is not None else hurdle
        return hurdle, direct

    def predict(self, inputs):
        x = inputs.features
        if self.mode == OursMode.HURDLE:
            hurdle, direct = self._parts(x)
            return np.asarray(self.blend * hurdle + (1.0 - self.blend) * direct, dtype=np.float64)
        if self.mode == OursMode.RATIO:
            est = x[:, FEATURE_NAMES.index(self.task.estimate_feature)]
            return np.asarray(self.booster.predict(x) * est, dtype=np.float64)
        return np.asarray(self.booster.predict(x), dtype=np.float64)

    def config(self):
        hurdle = {"blend": self.blend, "scale_feature": self.scale_feature} if self.mode == OursMode.HURDLE else {}
        return {"mode": self.mode.value, **hurdle}

    def _save(self, folder):
        write_atomic(folder / "booster.txt", _model_text(self.booster))
        if self.mode == OursMode.HURDLE:
            write_atomic(folder / "gate.txt", _model_text(self.gate))
            if self.blend < 1.0:
                write_atomic(folder / "direct.txt", _model_text(self.direct))

    def _load(self, folder, config):
        try:
            self.mode = OursMode(config.get("mode", "plain"))
        except ValueError:
            raise AircraftVerseError(f"unknown mode {str(config.get('mode'))[:40]!r}; expected one of "
                                     f"{', '.join(m.value for m in OursMode)}",
                                     file=str(folder / "model.json")) from None
        self.booster = _load_booster(folder / "booster.txt")
        if self.mode == OursMode.HURDLE:
            self.gate = _load_booster(folder / "gate.txt")
            self.blend = float(config.get("blend", 1.0))
            self.scale_feature = config.get("scale_feature")
            self.direct = _load_booster(folder / "direct.txt") if self.blend < 1.0 else None


class TorchModel(Surrogate):
    """Shared life of the torch baselines: z-scored targets, BCE/MSE, best-validation checkpoint."""

    is_torch = True
    optimizer = dict(optimizer="sgd", lr=0.1, grad_clip=0.5)
    #: the network computes padded positions (so length-bucketed batches save time; the LSTM packs its input)
    pads = False

    #: the network class in :mod:`aircraftverse.learn.nets`; its config is the profile field named like the model
    net_name = ""

    def net_class(self):
        """The torch module class of this model."""
        from . import nets

        return getattr(nets, self.net_name)

    def net_config(self) -> dict:
        """The constructor arguments of the network (from the profile)."""
        return dict(getattr(self.profile, self.name))

    def data(self, inputs: DesignInputs, target=None):  # pragma: no cover - abstract
        raise NotImplementedError

    def _prepare(self, train: DesignInputs) -> None:
        pass

    def _fit(self, train, y_train, val, y_val):

        from . import trainer

        self._prepare(train)
        self.selu = self.profile.paper and self.task.name == "max_distance"
        if self.task.is_classification:
            self.scale = None
            z, zv, loss = y_train, y_val, trainer.bce_with_logits_loss
        else:
            if self.selu:  # the paper's distance target: min-max scaled, MSE of selu(output)
                low, high = float(np.min(y_train)), float(np.max(y_train))
                self.scale = trainer.TargetScale(low, high - low if high > low else 1.0)
            else:
                self.scale = trainer.TargetScale.from_values(y_train)
            z, zv = self.scale.transform(y_train), self.scale.transform(y_val)
            loss = trainer.selu_mse_loss if self.selu else trainer.mse_loss
        self.net = trainer.build_model(self.net_class(), self.net_config(), seed=self.seed)
        batch = self.profile.point_batch_size if self.needs_points else self.profile.batch_size
        settings = dict(self.optimizer)
        if self.profile.paper:
            paper = trainer.PAPER_CONFIGS[self.name if self.name in trainer.PAPER_CONFIGS else "dgcnn"]
            settings = dict(optimizer=paper.optimizer, lr=paper.lr, grad_clip=paper.grad_clip,
                            precision=paper.precision)
            batch = paper.batch_size
        config = trainer.TrainConfig(epochs=self.profile.torch_epochs, batch_size=batch, seed=self.seed,
                                     max_seconds=self.profile.torch_seconds, threads=self.profile.threads,
                                     eval_batch_size=512, patience=self.profile.patience,
                                     bucket=self.profile.bucket and self.pads, **settings)
        result = trainer.fit(self.net, self.data(train, z), self.data(val, zv) if len(val) else None, loss, config,
                             on_epoch=getattr(self, "on_epoch", None),
                             progress_file=getattr(self, "progress_file", None))
        why = (f"plateau (no better validation loss in {config.patience} epochs)"
               if result.stop_reason == "patience" else result.stop_reason)
        return TrainLog(result.train_loss, result.val_loss, result.best_epoch, step_name="epoch",
                        note=f"stopped: {why}, {len(result.train_loss)} epochs, {result.seconds:,.0f} s, "
                             f"batch {batch}, {config.optimizer} lr {config.lr:g}, {config.threads} thread(s)"
                        + (", bfloat16 mixed precision" if config.precision == "bfloat16" else ""))

    def predict(self, inputs):
        from . import trainer

        out = trainer.predict(self.net, self.data(inputs), batch_size=512)[:, 0]
        if self.task.is_classification:
            return 1.0 / (1.0 + libm.exp(-out.astype(np.float64)))
        if getattr(self, "selu", False):
            import torch

            out = torch.nn.functional.selu(torch.from_numpy(out)).numpy()
        return self.scale.inverse(out)

    def config(self):
        return {"net": self.net_config(), "scale": None if self.scale is None else [self.scale.mean, self.scale.std],
                **({"output": "selu"} if getattr(self, "selu", False) else {})}

    def _save(self, folder):
        from . import trainer

        trainer.save_state(self.net, folder / "state_dict.pt")

    def _load(self, folder, config):
        from . import trainer

        self.scale = None if config.get("scale") is None else trainer.TargetScale(*config["scale"])
        self.selu = config.get("output") == "selu"
        self.net = trainer.load_state(self.net_class(), _tuples(config["net"]), folder / "state_dict.pt")


def _tuples(config: dict) -> dict:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in config.items()}


class SequenceModel(TorchModel):
    """A sequence baseline on the normalised 749-dim tokens (``X_norm``, statistics of the training split)."""

    needs_tokens = True

    def _prepare(self, train):
        from .tokenizer import Tokenizer

        self.norm = Tokenizer().fit_norm(train.sequences)

    def data(self, inputs, target=None):
        from .tokenizer import normalize
        from .trainer import SequenceData

        seqs = [normalize(inputs.tokens(i), self.norm) for i in range(len(inputs))]
        return SequenceData(seqs, target)

    def config(self):
        return {**super().config(), "norm": self.norm.to_dict()}

    def _load(self, folder, config):
        from .tokenizer import NormStats

        super()._load(folder, config)
        self.norm = NormStats.from_dict(config["norm"], file=str(folder / "model.json"))


class TransformerModel(SequenceModel):
    """The paper's transformer encoder (SGD lr 0.1, clip 0.5), read out at the last real token."""

    name = "transformer"
    net_name = "SequenceTransformer"
    pads = True


class LSTMModel(SequenceModel):
    """The paper's bidirectional LSTM (SGD, clip 0.5) on packed sequences."""

    name = "lstm"
    net_name = "SequenceLSTM"


class PointModel(TorchModel):
    """A point-cloud baseline on ``pointCloud.npy`` sub-sampled to the profile's number of points (Adam)."""

    needs_points = True
    optimizer = dict(optimizer="adam", lr=1e-3, grad_clip=0.0)

    def data(self, inputs, target=None):
        from .trainer import TensorData

        points = inputs.point_clouds(self.profile.point_points, self.seed)
        if self.profile.center_points:
            points = points - points.mean(axis=1, keepdims=True)
        return TensorData((points,), target)


class PointNetModel(PointModel):
    """PointNet (shared MLP, global max pool): the cheap point-cloud model."""

    name = "pointnet"
    net_name = "PointNet"


class DGCNNModel(PointModel):
    """DGCNN (EdgeConv on a dynamic k-NN graph built in plain torch), as the paper's GCNN."""

    name = "dgcnn"
    net_name = "DGCNN"


#: the model registry: name → class (its class attributes say what it reads; see :class:`Surrogate`)
MODEL_CLASSES = {m.name: m for m in (TrivialModel, GBMModel, GBMPhysicsModel, TransformerModel, LSTMModel,
                                     PointNetModel, DGCNNModel, OursModel)}
MODEL_NAMES = tuple(MODEL_CLASSES)


def make_model(name: str, task: Task, profile: Profile, seed: int = 0) -> Surrogate:
    """A new, untrained model of a name; an unknown name is a user error."""
    if name not in MODEL_CLASSES:
        raise AircraftVerseError(f"unknown model {name!r}; expected one of: {', '.join(MODEL_CLASSES)}")
    return MODEL_CLASSES[name](task, profile, seed)


def applies_to(model_name: str, task: Task) -> bool:
    """Whether a model is trained for a task: a point-cloud model only for the tasks with ``is_point_task``."""
    cls = MODEL_CLASSES.get(model_name)
    return cls is None or not cls.needs_points or task.is_point_task


def _columns_digest(columns) -> str:
    return hashlib.sha256(",".join(columns).encode()).hexdigest()[:12]


#: :func:`features_digest` of a model that reads no tabular column
NO_FEATURES = _columns_digest(())


def features_digest(model_name: str) -> str:
    """A short hash of the tabular columns a model reads (:data:`NO_FEATURES` for the models that read none): a
    benchmark reuses a finished cell only when its model read these columns."""
    return _columns_digest(MODEL_CLASSES[model_name].feature_columns)


def is_torch_model(model_name: str) -> bool:
    """Whether a model name is one of the torch networks (False for an unknown name)."""
    cls = MODEL_CLASSES.get(model_name)
    return cls is not None and cls.is_torch


def save_model(model: Surrogate, folder, extra: dict | None = None) -> Path:
    """Write ``model.json`` (task, model, profile, config, ``extra``) and the weights into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder)

    meta = {"format": CHECKPOINT_FORMAT, "task": model.task.name, "model": model.name, "profile": model.profile.name,
            "seed": model.seed, "config": model.config(), **(extra or {})}
    if model.is_tabular:
        meta["features"] = list(FEATURE_NAMES)
    if getattr(model, "val_positive_probabilities", None) is not None:
        meta["val_positive_probabilities"] = model.val_positive_probabilities
    write_atomic(folder / "model.json", json.dumps(meta, indent=1, allow_nan=False) + "\n")
    return folder


def load_model(folder, task: str | None = None) -> Surrogate:
    """The model saved in ``folder``; a missing, corrupt or other-task checkpoint is a one-line user error."""
    from .._io import read_json
    from .tasks import get_task

    folder = Path(folder)
    meta_path = folder / "model.json"
    if not folder.is_dir() or not meta_path.is_file():
        raise AircraftVerseError("not a model checkpoint folder (no model.json)", file=str(folder))
    meta = read_json(meta_path)
    if not isinstance(meta, dict) or meta.get("format") != CHECKPOINT_FORMAT:
        raise AircraftVerseError(f"not an {CHECKPOINT_FORMAT} checkpoint", file=str(meta_path))
    try:
        model_task = get_task(meta["task"])
        if task is not None and meta["task"] != task:
            raise AircraftVerseError(f"this checkpoint is a {meta['task']} model, not {task}", file=str(meta_path))
        model = make_model(meta["model"], model_task, get_profile(meta["profile"]), int(meta.get("seed", 0)))
        if model.is_tabular:

            if meta.get("features") != list(FEATURE_NAMES):
                raise AircraftVerseError(f"this checkpoint was trained on other tabular features "
                                         f"({len(meta.get('features') or [])} columns, this version computes "
                                         f"{len(FEATURE_NAMES)}): retrain it", file=str(meta_path))
        model._load(folder, meta.get("config") or {})
        if meta.get("val_positive_probabilities") is not None:
            model.val_positive_probabilities = [float(v) for v in meta["val_positive_probabilities"]]
    except AircraftVerseError as err:
        raise err.with_file(meta_path)
    except (KeyError, TypeError, ValueError) as err:
        raise AircraftVerseError(f"damaged checkpoint ({type(err).__name__}: {err})", file=str(meta_path)) from None
    return model
