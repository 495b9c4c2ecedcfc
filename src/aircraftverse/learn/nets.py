"""Torch networks of the surrogate benchmark (spec §7): the paper's sequence baselines, two point-cloud models, ours.

* :class:`SequenceTransformer` and :class:`SequenceLSTM` re-implement ``code/ssm.py`` of AircraftVerse (spec §7.2,
  §7.3) with its padding bugs fixed: both read the sequence at its true length, so padding never changes a result.
* :class:`DGCNN` is the paper's point-cloud GCNN (spec §7.7; no code was released), :class:`PointNet` a cheap
  point-cloud baseline.
* :class:`MultiTaskSurrogate` is ours: a small pre-norm transformer over tokens plus tabular features, with one
  output head per target.

Every model maps a batch to raw outputs: logits for classification, z-scored values for regression (the losses
live in :mod:`aircraftverse.learn.trainer`). Sequence models take ``(tokens, lengths)`` with ``tokens`` of shape
``(B, L, D)`` zero-padded after each sequence (see :func:`pad_sequences`), point-cloud models take ``(B, N, 3)``.
Parameter names of the two sequence baselines are those of the original, so an original ``state_dict`` loads.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Literal

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor, nn
from torch.nn.utils.rnn import pack_padded_sequence

#: dimension of one AircraftVerse token vector (spec §6.3: 43 keys + 673 values + 32 attributes + 1 float)
TOKEN_DIM = 749

Readout = Literal["last", "mean"]

__all__ = [
    "TOKEN_DIM",
    "DGCNN",
    "EdgeConv",
    "MultiTaskSurrogate",
    "PointNet",
    "PositionalEncoding",
    "SequenceLSTM",
    "SequenceTransformer",
    "count_parameters",
    "knn",
    "last_real",
    "masked_mean",
    "pad_sequences",
    "padding_mask",
]


# ----------------------------------------------------------------------------------------------------------------
# padding helpers


def pad_sequences(sequences: Sequence) -> tuple[Tensor, Tensor]:
    """Zero-pad a list of ``(L_i, D)`` arrays into one batch.

    Parameters
    ----------
    sequences
        ``B >= 1`` float arrays or tensors of shape ``(L_i, D)`` with ``L_i >= 1`` and a common ``D``.

    Returns
    -------
    tokens : (B, L_max, D) float32 tensor
        Each sequence at the start of its row, zeros after it.
    lengths : (B,) int64 tensor
        ``L_i``; the padding mask is ``positions >= lengths`` (:func:`padding_mask`).
    """
    if len(sequences) == 0:
        raise ValueError("pad_sequences: got no sequences; pass at least one (L, D) array")
    rows = [torch.as_tensor(s if isinstance(s, Tensor) else np.asarray(s), dtype=torch.float32) for s in sequences]
    dim = rows[0].shape[-1] if rows[0].ndim == 2 else None
    for i, r in enumerate(rows):
        if r.ndim != 2 or r.shape[0] < 1 or r.shape[1] != dim:
            raise ValueError(f"pad_sequences: sequence {i} has shape {tuple(r.shape)!r}; expected (L >= 1, {dim})")
    lengths = torch.tensor([r.shape[0] for r in rows], dtype=torch.int64)
    tokens = rows[0].new_zeros((len(rows), int(lengths.max()), dim))
    for i, r in enumerate(rows):
        tokens[i, : r.shape[0]] = r
    return tokens, lengths


def padding_mask(lengths: Tensor, max_len: int) -> Tensor:
    """``(B, max_len)`` bool mask, True at padding (positions ``>= lengths``)."""
    return torch.arange(max_len, device=lengths.device)[None, :] >= lengths[:, None]


def last_real(hidden: Tensor, lengths: Tensor) -> Tensor:
    """``(B, C)`` rows of ``hidden`` ``(B, L, C)`` at each sequence's last real position ``lengths - 1``."""
    return hidden[torch.arange(hidden.shape[0], device=hidden.device), lengths - 1]


def masked_mean(hidden: Tensor, lengths: Tensor) -> Tensor:
    """``(B, C)`` mean of ``hidden`` ``(B, L, C)`` over the real positions of each sequence."""
    keep = (~padding_mask(lengths, hidden.shape[1])).to(hidden.dtype)[..., None]
    return (hidden * keep).sum(1) / lengths.to(hidden.dtype)[:, None]


def _check_batch(tokens: Tensor, lengths: Tensor, dim: int) -> None:
    """Raise ValueError unless ``tokens`` is ``(B, L, dim)`` and ``1 <= lengths <= L``."""
    if tokens.ndim != 3 or tokens.shape[-1] != dim:
        raise ValueError(f"tokens have shape {tuple(tokens.shape)!r}; expected (B, L, {dim})")
    if lengths.shape != (tokens.shape[0],):
        raise ValueError(f"lengths have shape {tuple(lengths.shape)!r}; expected ({tokens.shape[0]},)")
    if len(lengths) and (int(lengths.min()) < 1 or int(lengths.max()) > tokens.shape[1]):
        raise ValueError(f"lengths must lie in [1, {tokens.shape[1]}]; got {lengths.tolist()!r}")


def count_parameters(model: nn.Module) -> int:
    """Number of trainable parameters of ``model``."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


# ----------------------------------------------------------------------------------------------------------------
# sequence models


class PositionalEncoding(nn.Module):
    """Sinusoidal positional encoding plus dropout on ``(L, B, d_model)`` input (sin on even, cos on odd dims)."""

    def __init__(self, d_model: int, dropout: float = 0.1, max_len: int = 5000):
        super().__init__()
        self.dropout = nn.Dropout(p=dropout)
        position = torch.arange(max_len).unsqueeze(1)
        div_term = torch.exp(torch.arange(0, d_model, 2) * (-math.log(10000.0) / d_model))
        pe = torch.zeros(max_len, 1, d_model)
        pe[:, 0, 0::2] = torch.sin(position * div_term)
        pe[:, 0, 1::2] = torch.cos(position * div_term[: d_model // 2])
        self.register_buffer("pe", pe)  # same name and shape as the original (state_dict compatible)

    def forward(self, x: Tensor) -> Tensor:
        """Add the encoding of positions ``0 … L-1`` to ``x`` ``(L, B, d_model)`` and apply dropout."""
        if x.shape[0] > self.pe.shape[0]:
            raise ValueError(f"sequence length {x.shape[0]} exceeds max_len {self.pe.shape[0]}")
        return self.dropout(x + self.pe[: x.shape[0]])


def _sequence_encoder(d_model: int, nhead: int, d_hid: int, nlayers: int, dropout: float, *,
                      norm_first: bool = False, activation: str = "relu") -> nn.TransformerEncoder:
    """A ``(L, B, d)`` transformer encoder that never takes PyTorch's fast paths.

    ``batch_first=False`` switches off the fused eval-mode kernel and ``enable_nested_tensor=False`` the
    nested-tensor conversion (which returns zeros at padded positions in eval mode only): train and eval then run
    the same arithmetic, and with ``no_grad`` or without it.
    """
    if d_model % nhead:
        raise ValueError(f"d_model={d_model!r} must be a multiple of nhead={nhead!r}")
    layer = nn.TransformerEncoderLayer(d_model, nhead, d_hid, dropout, activation=activation,
                                       batch_first=False, norm_first=norm_first)
    return nn.TransformerEncoder(layer, nlayers, enable_nested_tensor=False)


class SequenceTransformer(nn.Module):
    """The paper's transformer encoder over token sequences (``TransformerModel`` of ``ssm.py``, spec §7.2).

    Linear(D → d_model, U(−0.1, 0.1)) × √d_model → sinusoidal positions + dropout → ``nlayers`` post-norm encoder
    layers (ReLU, key-padding mask) → read-out → Linear(d_model → D_out, U(−0.1, 0.1), bias 0). Defaults are the
    paper's (3,087,097 parameters at D = 749).

    Read-out. The original takes the output at the last *padded* position, so a design's prediction depends on the
    longest sequence of its batch (and, in eval mode with nested tensors, can be all zeros). Here ``"last"``
    (default) takes the output at the last *real* token: like the original read-out it is one position attending
    to the whole design, so it is the closest faithful fix, and a sequence's output no longer depends on padding.
    ``"mean"`` pools over the real tokens instead (every token gets a direct gradient; often steadier on small
    data). Both are padding-invariant.

    Parameters
    ----------
    D
        Token dimension [-].
    D_out
        Number of outputs [-].
    d_model, nhead, d_hid, nlayers, dropout
        Width, attention heads, feed-forward width, layers and dropout of the encoder; paper 200, 2, 512, 8, 0.2.
    readout
        ``"last"`` or ``"mean"`` (see above).
    max_len
        Longest sequence the positional encoding covers [tokens].
    """

    def __init__(self, D: int = TOKEN_DIM, D_out: int = 1, d_model: int = 200, nhead: int = 2, d_hid: int = 512,
                 nlayers: int = 8, dropout: float = 0.2, readout: Readout = "last", max_len: int = 5000):
        super().__init__()
        if readout not in ("last", "mean"):
            raise ValueError(f"readout={readout!r}; expected 'last' or 'mean'")
        self.D, self.D_out, self.d_model, self.readout = D, D_out, d_model, readout
        self.encoder = nn.Linear(D, d_model)
        self.pos_encoder = PositionalEncoding(d_model, dropout, max_len)
        self.transformer_encoder = _sequence_encoder(d_model, nhead, d_hid, nlayers, dropout)
        self.decoder = nn.Linear(d_model, D_out)
        self.init_weights()

    def init_weights(self) -> None:
        """The original initialisation: U(−0.1, 0.1) input and output weights, zero output bias."""
        self.encoder.weight.data.uniform_(-0.1, 0.1)
        self.decoder.weight.data.uniform_(-0.1, 0.1)
        self.decoder.bias.data.zero_()

    def encode(self, tokens: Tensor, lengths: Tensor) -> Tensor:
        """``(B, L, d_model)`` encoder outputs of ``tokens`` ``(B, L, D)``; rows past ``lengths`` are padding."""
        _check_batch(tokens, lengths, self.D)
        src = self.pos_encoder(self.encoder(tokens.transpose(0, 1)) * math.sqrt(self.d_model))
        out = self.transformer_encoder(src, src_key_padding_mask=padding_mask(lengths, tokens.shape[1]))
        return out.transpose(0, 1)

    def forward(self, tokens: Tensor, lengths: Tensor) -> Tensor:
        """``(B, D_out)`` outputs of the zero-padded ``tokens`` ``(B, L, D)`` with true ``lengths`` ``(B,)``."""
        hidden = self.encode(tokens, lengths)
        pooled = last_real(hidden, lengths) if self.readout == "last" else masked_mean(hidden, lengths)
        return self.decoder(pooled)


class SequenceLSTM(nn.Module):
    """The paper's bidirectional LSTM over token sequences (``LSTM`` of ``ssm.py``, spec §7.3).

    Linear(D → emsize) → one bidirectional LSTM layer (hidden ``hidden``, batch first) → concat(forward state at
    the last real token, backward state at token 0) → Dropout(0.5) → Linear(2·hidden → D_out). Defaults are the
    paper's (3,075,569 parameters at D = 749).

    Fix. The released notebook passes the *padded* length, so the forward read-out of a short sequence is taken
    after running over padding, and the unpacked backward direction starts in the padding too. Here the sequences
    are packed (``pack_padded_sequence``), so both directions see exactly the real tokens and the final states
    ``h_n`` are the outputs at ``lengths - 1`` (forward) and 0 (backward): padding never changes a result.
    """

    def __init__(self, D: int = TOKEN_DIM, D_out: int = 1, emsize: int = 200, hidden: int = 512,
                 dropout: float = 0.5):
        super().__init__()
        self.D, self.D_out, self.dimension = D, D_out, hidden
        self.embedding = nn.Linear(D, emsize)
        self.lstm = nn.LSTM(input_size=emsize, hidden_size=hidden, num_layers=1, batch_first=True,
                            bidirectional=True)
        self.drop = nn.Dropout(p=dropout)
        self.fc = nn.Linear(2 * hidden, D_out)

    def forward(self, tokens: Tensor, lengths: Tensor) -> Tensor:
        """``(B, D_out)`` outputs of the zero-padded ``tokens`` ``(B, L, D)`` with true ``lengths`` ``(B,)``."""
        _check_batch(tokens, lengths, self.D)
        packed = pack_padded_sequence(self.embedding(tokens), lengths.cpu(), batch_first=True, enforce_sorted=False)
        _, (h_n, _) = self.lstm(packed)  # h_n: (2, B, hidden), in the caller's order
        return self.fc(self.drop(torch.cat((h_n[0], h_n[1]), dim=1)))


# ----------------------------------------------------------------------------------------------------------------
# point-cloud models


def knn(x: Tensor, k: int) -> Tensor:
    """``(B, N, k)`` int64 indices of the ``k`` nearest points (Euclidean, the point itself included) of ``x``.

    ``x`` is ``(B, N, C)``; distances by ``torch.cdist`` (matrix-product form for large N), neighbours by
    ``topk``, no gradient (indices are constants of the graph).
    """
    if x.ndim != 3:
        raise ValueError(f"knn: x has shape {tuple(x.shape)!r}; expected (B, N, C)")
    if not 1 <= k <= x.shape[1]:
        raise ValueError(f"knn: k={k!r} must lie in [1, N={x.shape[1]}]; use fewer neighbours or more points")
    with torch.no_grad():
        dist = torch.cdist(x, x)
        return dist.topk(k, dim=-1, largest=False, sorted=True).indices


class EdgeConv(nn.Module):
    """One DGCNN EdgeConv layer: ``max_j LeakyReLU(BN(W · [x_j − x_i, x_i]))`` over the k-NN graph.

    Computed without materialising the ``(B, N, k, C_out)`` edge tensor, with the same parameters, outputs and
    gradients as the textbook layer: the edge feature is linear, ``W·[x_j − x_i, x_i] = a_j + b_i`` with
    ``a = W₁x`` and ``b = (W₂ − W₁)x``; batch-norm statistics over all edges follow from neighbour sums; and
    ``LeakyReLU ∘ BN`` is monotone per channel (increasing for γ ≥ 0, decreasing for γ < 0), so the max over
    edges is taken on ``a_j`` (its max, or its min where γ < 0) before the activation. The neighbour max and sum
    run in ``F.embedding_bag`` (no copy of the edges, sparse backward).

    Parameters
    ----------
    in_channels, out_channels
        Feature widths [-].
    negative_slope
        Slope of the LeakyReLU for negative input [-].
    """

    def __init__(self, in_channels: int, out_channels: int, negative_slope: float = 0.2):
        super().__init__()
        self.in_channels, self.out_channels, self.negative_slope = in_channels, out_channels, negative_slope
        self.linear = nn.Linear(2 * in_channels, out_channels, bias=False)  # acts on [x_j − x_i, x_i]
        self.bn = nn.BatchNorm1d(out_channels)  # holds γ, β and the running statistics

    def forward(self, x: Tensor, neighbours: Tensor) -> Tensor:
        """``(B, N, C_out)`` features of ``x`` ``(B, N, C_in)`` over the graph ``neighbours`` ``(B, N, k)``."""
        batch, n, k = neighbours.shape
        w_nbr, w_self = self.linear.weight[:, : self.in_channels], self.linear.weight[:, self.in_channels:]
        a = (x @ w_nbr.T).reshape(batch * n, -1)  # term of the neighbour x_j
        b = (x @ (w_self - w_nbr).T).reshape(batch * n, -1)  # term of the centre x_i
        bags = (neighbours + torch.arange(batch, device=x.device)[:, None, None] * n).reshape(batch * n, k)
        mean, var = self._edge_statistics(a, b, bags) if self._uses_batch_stats() else self._running()
        sign = torch.where(self.bn.weight.detach() < 0, -1.0, 1.0).to(a.dtype)
        a_ext = sign * F.embedding_bag(bags, a * sign, mode="max")
        z = (a_ext + b - mean) * torch.rsqrt(var + self.bn.eps) * self.bn.weight + self.bn.bias
        return F.leaky_relu(z, self.negative_slope).reshape(batch, n, -1)

    def _uses_batch_stats(self) -> bool:
        """Whether batch statistics normalise (training, or no running statistics), as in ``nn.BatchNorm1d``."""
        return self.training or self.bn.running_mean is None

    def _running(self) -> tuple[Tensor, Tensor]:
        """The running mean and variance (eval mode)."""
        return self.bn.running_mean, self.bn.running_var

    def _edge_statistics(self, a: Tensor, b: Tensor, bags: Tensor) -> tuple[Tensor, Tensor]:
        """Mean and biased variance of ``a_j + b_i`` over all edges (differentiable); updates running stats."""
        k = bags.shape[1]
        count = float(bags.numel())
        # shift by constant (detached) point means: same value and gradient, no cancellation in E[e²] − E[e]²
        shift_a, shift_b = a.detach().mean(0), b.detach().mean(0)
        a, b = a - shift_a, b - shift_b
        uses = torch.bincount(bags.reshape(-1), minlength=a.shape[0]).to(a.dtype)[:, None]  # in-degree
        nbr_sum = F.embedding_bag(bags, a, mode="sum")
        s1 = (uses * a).sum(0) + k * b.sum(0)
        s2 = (uses * a * a).sum(0) + 2.0 * (b * nbr_sum).sum(0) + k * (b * b).sum(0)
        centred = s1 / count
        var = (s2 / count - centred * centred).clamp_min(0.0)
        mean = centred + shift_a + shift_b
        if self.training and self.bn.track_running_stats:
            self._update_running(mean.detach(), var.detach(), count)
        return mean, var

    def _update_running(self, mean: Tensor, var: Tensor, count: float) -> None:
        """Update the running statistics as ``nn.BatchNorm1d`` does (unbiased variance, momentum or average)."""
        with torch.no_grad():
            self.bn.num_batches_tracked += 1
            m = self.bn.momentum if self.bn.momentum is not None else 1.0 / float(self.bn.num_batches_tracked)
            unbiased = var * count / max(count - 1.0, 1.0)
            self.bn.running_mean.mul_(1 - m).add_(m * mean.to(self.bn.running_mean.dtype))
            self.bn.running_var.mul_(1 - m).add_(m * unbiased.to(self.bn.running_var.dtype))


def _pointwise(in_channels: int, out_channels: int, act: nn.Module) -> nn.Sequential:
    """A shared 1×1 conv (no bias) + BatchNorm + activation on ``(B, C, N)``."""
    return nn.Sequential(nn.Conv1d(in_channels, out_channels, 1, bias=False), nn.BatchNorm1d(out_channels), act)


def _mlp_head(in_features: int, widths: Sequence[int], D_out: int, dropout: float, act) -> nn.Sequential:
    """Linear(no bias) + BN + activation + dropout per width, then Linear(→ D_out)."""
    layers: list[nn.Module] = []
    for width in widths:
        layers += [nn.Linear(in_features, width, bias=False), nn.BatchNorm1d(width), act(), nn.Dropout(dropout)]
        in_features = width
    layers.append(nn.Linear(in_features, D_out))
    return nn.Sequential(*layers)


def _check_points(points: Tensor) -> None:
    """Raise ValueError unless ``points`` is ``(B, N, 3)``."""
    if points.ndim != 3 or points.shape[-1] != 3:
        raise ValueError(f"points have shape {tuple(points.shape)!r}; expected (B, N, 3)")


class DGCNN(nn.Module):
    """The paper's point-cloud GCNN (Wang et al. 2019 DGCNN, spec §7.7) on ``(B, N, 3)`` points.

    Four :class:`EdgeConv` layers (widths 64-64-128-256, LeakyReLU 0.2, BatchNorm), each on a k-NN graph rebuilt
    from its input features (k = 40 in the paper) → concat (512) → shared 1×1 conv to ``emb_dims`` → global max and
    mean pooling → MLP 512-256 (BN, LeakyReLU, dropout 0.5) → Linear(→ D_out). Sees geometry only; centre and
    scale the clouds first (e.g. into the unit ball), as the first graph and layer act on raw coordinates.

    Parameters
    ----------
    D_out
        Number of outputs [-].
    k
        Neighbours per point, the point itself included [-]; at most N.
    emb_dims
        Width of the last shared layer [-].
    widths
        EdgeConv output widths [-].
    dropout
        Dropout of the MLP head [-].
    """

    def __init__(self, D_out: int = 1, k: int = 40, emb_dims: int = 1024, widths: Sequence[int] = (64, 64, 128, 256),
                 dropout: float = 0.5):
        super().__init__()
        if not (isinstance(k, int) and k >= 1):
            raise ValueError(f"k={k!r}; expected an integer >= 1 (the paper uses 40)")
        self.D_out, self.k = D_out, k
        ins = [3, *widths[:-1]]
        self.edge_convs = nn.ModuleList(EdgeConv(i, o) for i, o in zip(ins, widths))
        self.embed = _pointwise(sum(widths), emb_dims, nn.LeakyReLU(0.2))
        self.head = _mlp_head(2 * emb_dims, (512, 256), D_out, dropout, lambda: nn.LeakyReLU(0.2))

    def forward(self, points: Tensor) -> Tensor:
        """``(B, D_out)`` outputs of the point clouds ``points`` ``(B, N, 3)``."""
        _check_points(points)
        x, features = points, []
        for conv in self.edge_convs:
            x = conv(x, knn(x, self.k))
            features.append(x)
        h = self.embed(torch.cat(features, dim=-1).transpose(1, 2))  # (B, emb, N)
        return self.head(torch.cat((h.amax(dim=-1), h.mean(dim=-1)), dim=1))


class PointNet(nn.Module):
    """A cheap point-cloud baseline (PointNet without T-nets) on ``(B, N, 3)`` points.

    Shared MLP 64-128-``emb_dims`` (1×1 conv + BN + ReLU) → global max pool → MLP 512-256 (BN, ReLU, dropout) →
    Linear(→ D_out). Invariant to the order of the points.
    """

    def __init__(self, D_out: int = 1, emb_dims: int = 1024, widths: Sequence[int] = (64, 128), dropout: float = 0.3):
        super().__init__()
        self.D_out = D_out
        chans = [3, *widths, emb_dims]
        self.features = nn.Sequential(*(_pointwise(i, o, nn.ReLU()) for i, o in zip(chans[:-1], chans[1:])))
        self.head = _mlp_head(emb_dims, (512, 256), D_out, dropout, nn.ReLU)

    def forward(self, points: Tensor) -> Tensor:
        """``(B, D_out)`` outputs of the point clouds ``points`` ``(B, N, 3)``."""
        _check_points(points)
        return self.head(self.features(points.transpose(1, 2)).amax(dim=-1))


# ----------------------------------------------------------------------------------------------------------------
# ours


class MultiTaskSurrogate(nn.Module):
    """Our surrogate: a small pre-norm transformer over tokens, joined with tabular features, one head per target.

    Tokens → Linear(D → d_model) + sinusoidal positions → ``nlayers`` pre-norm encoder layers (GELU; pre-norm
    trains stably with Adam(W) and no warm-up) → masked mean and max over real tokens and log(length) → concat
    with an embedding of the tabular features → shared trunk MLP → ``heads``. Sharing one trunk between targets
    (hover, mass, distance, interference) regularises each of them; the tabular block carries aggregate physics
    the sequence model would otherwise have to learn (e.g. total battery energy, thrust-to-weight).

    Parameters
    ----------
    heads
        Target name → number of outputs of its head [-].
    n_tabular
        Number of tabular features (z-scored, finite), 0 for tokens only [-].
    D, d_model, nhead, d_hid, nlayers, dropout
        Token dimension and encoder size [-].
    trunk
        Width of the shared trunk [-].
    """

    def __init__(self, heads: Mapping[str, int], n_tabular: int = 0, D: int = TOKEN_DIM, d_model: int = 64,
                 nhead: int = 4, d_hid: int = 128, nlayers: int = 2, dropout: float = 0.1, trunk: int = 128,
                 max_len: int = 5000):
        super().__init__()
        if not heads:
            raise ValueError("heads is empty; name at least one target, e.g. {'hover_time_s': 1}")
        self.D, self.n_tabular, self.d_model = D, n_tabular, d_model
        self.embed = nn.Linear(D, d_model)
        self.pos_encoder = PositionalEncoding(d_model, dropout, max_len)
        self.encoder = _sequence_encoder(d_model, nhead, d_hid, nlayers, dropout, norm_first=True, activation="gelu")
        self.norm = nn.LayerNorm(d_model)
        self.tabular = nn.Sequential(nn.Linear(n_tabular, trunk), nn.GELU()) if n_tabular else None
        joined = 2 * d_model + 1 + (trunk if n_tabular else 0)
        self.trunk = nn.Sequential(nn.Linear(joined, trunk), nn.GELU(), nn.Dropout(dropout),
                                   nn.Linear(trunk, trunk), nn.GELU())
        self.heads = nn.ModuleDict({name: nn.Linear(trunk, int(dim)) for name, dim in heads.items()})

    def forward(self, tokens: Tensor, lengths: Tensor, tabular: Tensor | None = None) -> dict[str, Tensor]:
        """Target name → ``(B, dim)`` outputs for ``tokens`` ``(B, L, D)``, ``lengths`` and ``tabular`` ``(B, F)``."""
        _check_batch(tokens, lengths, self.D)
        pad = padding_mask(lengths, tokens.shape[1])
        src = self.pos_encoder(self.embed(tokens.transpose(0, 1)))
        hidden = self.norm(self.encoder(src, src_key_padding_mask=pad)).transpose(0, 1)
        maxed = hidden.masked_fill(pad[..., None], float("-inf")).amax(dim=1)
        parts = [masked_mean(hidden, lengths), maxed, torch.log(lengths.to(hidden.dtype))[:, None]]
        if self.tabular is not None:
            if tabular is None or tabular.shape != (tokens.shape[0], self.n_tabular):
                got = None if tabular is None else tuple(tabular.shape)
                raise ValueError(f"tabular has shape {got!r}; expected ({tokens.shape[0]}, {self.n_tabular})")
            parts.append(self.tabular(tabular))
        shared = self.trunk(torch.cat(parts, dim=1))
        return {name: head(shared) for name, head in self.heads.items()}
