"""Surrogate networks and their training loop: shapes, padding, k-NN, learning, determinism, checkpoints."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import torch.nn.functional as F  # noqa: E402

from aircraftverse.errors import AircraftVerseError  # noqa: E402
from aircraftverse.learn import nets, trainer  # noqa: E402
from aircraftverse.learn.nets import (  # noqa: E402
    DGCNN,
    MultiTaskSurrogate,
    PointNet,
    SequenceLSTM,
    SequenceTransformer,
)
from aircraftverse.learn.trainer import SequenceData, TensorData, TrainConfig  # noqa: E402

D = 12  # token dimension of the small synthetic tasks
SMALL = {
    "transformer": (SequenceTransformer, dict(D=D, d_model=16, nhead=2, d_hid=32, nlayers=2, dropout=0.1)),
    "transformer_mean": (SequenceTransformer, dict(D=D, d_model=16, nhead=2, d_hid=32, nlayers=2, dropout=0.1,
                                                   readout="mean")),
    "lstm": (SequenceLSTM, dict(D=D, emsize=16, hidden=16)),
    "multitask": (MultiTaskSurrogate, dict(heads={"y": 1}, D=D, d_model=16, nhead=2, d_hid=32, trunk=32)),
}


def _output(out):
    """The tensor of a single-output model, or head ``y`` of a multi-task one."""
    return out["y"] if isinstance(out, dict) else out


def _random_sequences(rng, n, dim=D, lo=2, hi=10):
    """``n`` float32 sequences ``(L, dim)`` with random lengths in [lo, hi]."""
    return [rng.normal(size=(int(rng.integers(lo, hi + 1)), dim)).astype(np.float32) for _ in range(n)]


# ----------------------------------------------------------------------------------------------------------------
# padding helpers and sequence models


def test_pad_sequences_and_mask():
    tokens, lengths = nets.pad_sequences([np.ones((2, 3)), np.full((4, 3), 2.0)])
    assert tokens.shape == (2, 4, 3) and tokens.dtype == torch.float32
    assert lengths.tolist() == [2, 4]
    assert torch.all(tokens[0, 2:] == 0) and torch.all(tokens[0, :2] == 1) and torch.all(tokens[1] == 2)
    assert nets.padding_mask(lengths, 4).tolist() == [[False, False, True, True], [False] * 4]
    for bad in ([], [np.ones((2, 3)), np.ones((2, 4))], [np.ones((0, 3))], [np.ones(3)]):
        with pytest.raises(ValueError):
            nets.pad_sequences(bad)


def test_paper_parameter_counts():
    assert nets.count_parameters(SequenceTransformer()) == 3_087_097  # spec §7.2: ~3.087 M
    assert nets.count_parameters(SequenceLSTM()) == 3_075_569  # spec §7.3: ~3.076 M


@pytest.mark.parametrize("name", sorted(SMALL))
def test_sequence_model_shapes(name):
    cls, cfg = SMALL[name]
    cfg = dict(cfg, heads={"y": 3, "p": 1}) if cls is MultiTaskSurrogate else dict(cfg, D_out=3)
    tokens, lengths = nets.pad_sequences(_random_sequences(np.random.default_rng(0), 5))
    out = _output(cls(**cfg)(tokens, lengths))
    assert out.shape == (5, 3)
    with pytest.raises(ValueError, match="lengths"):
        cls(**cfg)(tokens, torch.zeros(5, dtype=torch.int64))


@pytest.mark.parametrize("name", sorted(SMALL))
def test_padding_does_not_change_outputs(name):
    """The bug fix of spec §11.20: extra zero padding, batch-mates and no_grad leave each output unchanged."""
    cls, cfg = SMALL[name]
    model = trainer.build_model(cls, cfg, seed=1).eval()
    seqs = _random_sequences(np.random.default_rng(1), 4, lo=3, hi=9)
    tokens, lengths = nets.pad_sequences(seqs)
    padded = torch.cat([tokens, torch.zeros(4, 11, D)], dim=1)
    ref = _output(model(tokens, lengths)).detach()
    assert torch.allclose(_output(model(padded, lengths)).detach(), ref, atol=1e-5)
    with torch.no_grad():  # the eval fast path of PyTorch would kick in here
        assert torch.allclose(_output(model(padded, lengths)), ref, atol=1e-5)
    for i, s in enumerate(seqs):
        alone, n = nets.pad_sequences([s])
        assert torch.allclose(_output(model(alone, n)).detach(), ref[i:i + 1], atol=1e-5)


def test_transformer_train_and_eval_agree_without_dropout():
    """No nested-tensor / fused path: with dropout 0, train mode and eval mode compute the same thing."""
    model = SequenceTransformer(D=D, d_model=16, nhead=2, d_hid=32, nlayers=2, dropout=0.0)
    tokens, lengths = nets.pad_sequences(_random_sequences(np.random.default_rng(2), 3))
    train_out = model.train()(tokens, lengths).detach()
    with torch.no_grad():
        eval_out = model.eval()(tokens, lengths)
    assert torch.allclose(train_out, eval_out, atol=1e-6)


# ----------------------------------------------------------------------------------------------------------------
# point-cloud models


def test_knn_matches_brute_force():
    x = np.random.default_rng(3).normal(size=(2, 60, 4)).astype(np.float32)
    got = nets.knn(torch.from_numpy(x), 7).numpy()
    d = ((x[:, :, None, :].astype(np.float64) - x[:, None, :, :]) ** 2).sum(-1)
    want = np.argsort(d, axis=-1, kind="stable")[..., :7]
    assert got.shape == (2, 60, 7)
    assert (got[..., 0] == np.arange(60)).all()  # each point is its own nearest neighbour
    assert all(set(g) == set(w) for g, w in zip(got.reshape(-1, 7), want.reshape(-1, 7)))
    with pytest.raises(ValueError, match="k="):
        nets.knn(torch.from_numpy(x), 61)


def _dense_edge_conv(conv, x, neighbours):
    """Textbook EdgeConv: materialise every edge feature, then BN, LeakyReLU and max over the neighbours."""
    batch = torch.arange(x.shape[0])[:, None, None]
    x_j = x[batch, neighbours]
    x_i = x[:, :, None, :].expand_as(x_j)
    edges = conv.linear(torch.cat([x_j - x_i, x_i], dim=-1))
    z = conv.bn(edges.reshape(-1, edges.shape[-1])).reshape(edges.shape)
    return F.leaky_relu(z, conv.negative_slope).amax(dim=2)


def test_edge_conv_equals_dense_reference():
    conv = nets.EdgeConv(5, 7)
    with torch.no_grad():
        conv.bn.weight.copy_(torch.linspace(-1.5, 1.4, 7))  # γ < 0 exercises the min branch (γ = 0 is a tie)
        conv.bn.bias.normal_()
    dense = copy.deepcopy(conv)
    x = torch.randn(3, 30, 5, generator=torch.Generator().manual_seed(4), requires_grad=True)
    neighbours = nets.knn(x, 6)
    for mode in ("train", "eval"):
        conv.train(mode == "train")
        dense.train(mode == "train")
        out, ref = conv(x, neighbours), _dense_edge_conv(dense, x, neighbours)
        assert torch.allclose(out, ref, atol=1e-5), mode
        grads = torch.autograd.grad(out.square().sum(), [x, conv.linear.weight, conv.bn.weight])
        ref_grads = torch.autograd.grad(ref.square().sum(), [x, dense.linear.weight, dense.bn.weight])
        for g, r in zip(grads, ref_grads):
            assert torch.allclose(g, r, rtol=1e-4, atol=1e-5 * float(r.abs().max())), mode
    assert torch.allclose(conv.bn.running_mean, dense.bn.running_mean, atol=1e-6)
    assert torch.allclose(conv.bn.running_var, dense.bn.running_var, atol=1e-5)


@pytest.mark.parametrize("cls, cfg", [(DGCNN, dict(k=8, emb_dims=64, D_out=2)),
                                      (PointNet, dict(emb_dims=64, D_out=2))])
def test_point_models_shapes_and_order_invariance(cls, cfg):
    model = trainer.build_model(cls, cfg, seed=0)
    points = torch.randn(4, 40, 3, generator=torch.Generator().manual_seed(5))
    assert model(points).shape == (4, 2)  # train mode (batch statistics)
    model.eval()
    perm = torch.randperm(40, generator=torch.Generator().manual_seed(6))
    with torch.no_grad():
        assert torch.allclose(model(points), model(points[:, perm]), atol=1e-5)
    with pytest.raises(ValueError, match="points"):
        model(points[..., :2])
    if cls is DGCNN:
        with pytest.raises(ValueError, match="k=50"):
            DGCNN(k=50).eval()(points)  # more neighbours than points: say so, do not shrink k silently


# ----------------------------------------------------------------------------------------------------------------
# learning on small synthetic tasks


def _token_task(seed, n):
    """One-hot token sequences; the label is whether token 0 occurs (about half the sequences)."""
    rng = np.random.default_rng(seed)
    seqs, labels = [], []
    for _ in range(n):
        length = int(rng.integers(3, 13))
        ids = rng.integers(1, D, size=length)
        label = rng.random() < 0.5
        if label:
            ids[rng.integers(length)] = 0
        seqs.append(np.eye(D, dtype=np.float32)[ids])
        labels.append(float(label))
    return SequenceData(seqs, np.array(labels, dtype=np.float32))


def _trivial_bce(data):
    """BCE of the constant predictor at the base rate of ``data``."""
    p = float(data.target.mean())
    return -(p * math.log(p) + (1 - p) * math.log(1 - p))


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
@pytest.mark.parametrize("name", ["transformer", "lstm"])
def test_sequence_models_learn_token_presence(name):
    cls, cfg = SMALL[name]
    model = trainer.build_model(cls, cfg, seed=0)
    train, val = _token_task(10, 384), _token_task(11, 128)
    config = TrainConfig(epochs=10, batch_size=32, optimizer="adam", lr=3e-3, grad_clip=1.0, seed=0, threads=1,
                         max_seconds=20)
    result = trainer.fit(model, train, val, trainer.bce_with_logits_loss, config)
    assert result.train_loss[-1] < result.train_loss[0]
    assert result.best_val_loss < 0.5 * _trivial_bce(val), result.val_loss
    accuracy = ((trainer.predict(model, val)[:, 0] > 0) == (val.target.numpy() > 0.5)).mean()
    assert accuracy > 0.85


def _shape_task(seed, n, points=64):
    """Noisy, randomly rotated unit spheres (label 0) and cube surfaces (label 1), ``points`` per cloud."""
    rng = np.random.default_rng(seed)
    clouds, labels = [], []
    for i in range(n):
        p = rng.normal(size=(points, 3))
        if i % 2:
            p = p / np.abs(p).max(axis=1, keepdims=True)  # project onto the cube surface
        else:
            p = p / np.linalg.norm(p, axis=1, keepdims=True)
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        clouds.append(p @ q + 0.02 * rng.normal(size=p.shape))
        labels.append(float(i % 2))
    return TensorData([np.array(clouds, dtype=np.float32)], np.array(labels, dtype=np.float32))


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
@pytest.mark.parametrize("cls, cfg", [(PointNet, dict(emb_dims=64)),
                                      (DGCNN, dict(k=8, emb_dims=64, widths=(16, 16, 32, 32)))])
def test_point_models_learn_sphere_vs_cube(cls, cfg):
    model = trainer.build_model(cls, cfg, seed=0)
    train, val = _shape_task(20, 192), _shape_task(21, 64)
    config = TrainConfig(epochs=12, batch_size=32, optimizer="adam", lr=3e-3, grad_clip=0.0, seed=0, threads=1,
                         max_seconds=20)
    result = trainer.fit(model, train, val, trainer.bce_with_logits_loss, config)
    assert result.best_val_loss < 0.5 * math.log(2), result.val_loss
    accuracy = ((trainer.predict(model, val)[:, 0] > 0) == (val.target.numpy() > 0.5)).mean()
    assert accuracy > 0.85


def test_multitask_surrogate_learns_with_missing_targets():
    data = _token_task(30, 256)
    rng = np.random.default_rng(31)
    tabular = rng.normal(size=(256, 2)).astype(np.float32)
    regression = (2 * tabular[:, 0] + data.target.numpy()).astype(np.float32)
    regression[::4] = np.nan  # unknown for a quarter of the designs
    targets = {"present": data.target.numpy(), "value": regression}
    ds = SequenceData(data.sequences, targets, extra=[tabular])
    model = trainer.build_model(MultiTaskSurrogate, dict(heads={"present": 1, "value": 1}, n_tabular=2, D=D,
                                                         d_model=16, nhead=2, d_hid=32, trunk=32), seed=0)
    loss = trainer.multitask_loss({"present": "binary", "value": "regression"})
    config = TrainConfig(epochs=15, batch_size=32, optimizer="adamw", lr=3e-3, grad_clip=1.0, threads=1,
                         max_seconds=20)
    result = trainer.fit(model, ds, ds, loss, config)
    assert all(math.isfinite(v) for v in result.train_loss)
    assert result.best_val_loss < 0.5 * result.val_loss[0]
    heads = trainer.predict_heads(model, ds)
    assert heads["present"].shape == (256, 1) and heads["value"].shape == (256, 1)
    with pytest.raises(TypeError, match="predict_heads"):
        trainer.predict(model, ds)


def test_multitask_loss_ignores_nan_targets():
    loss = trainer.multitask_loss({"a": "regression", "b": "binary"}, weights={"b": 0.0})
    out = {"a": torch.tensor([[1.0], [5.0]]), "b": torch.zeros(2, 1)}
    assert float(loss(out, {"a": torch.tensor([2.0, math.nan]), "b": torch.ones(2)})) == pytest.approx(1.0)
    assert float(loss(out, {"a": torch.full((2,), math.nan), "b": torch.ones(2)})) == 0.0


# ----------------------------------------------------------------------------------------------------------------
# the loop itself: determinism, selection, stopping


def _fit_small(seed, config_seed):
    """A small transformer fitted for 3 epochs; returns its state and the fit result."""
    model = trainer.build_model(*SMALL["transformer"], seed=seed)
    data = _token_task(40, 96)
    config = TrainConfig(epochs=3, batch_size=16, optimizer="sgd", lr=0.05, momentum=0.9, seed=config_seed, threads=1)
    result = trainer.fit(model, data, data, trainer.bce_with_logits_loss, config)
    return model.state_dict(), result


def test_fit_is_deterministic_and_leaves_global_rng_alone():
    rng_before = torch.get_rng_state()
    state_a, result_a = _fit_small(0, 0)
    assert torch.equal(torch.get_rng_state(), rng_before)
    state_b, result_b = _fit_small(0, 0)
    assert result_a.train_loss == result_b.train_loss and result_a.val_loss == result_b.val_loss
    assert all(torch.equal(state_a[k], state_b[k]) for k in state_a)
    state_c, _ = _fit_small(0, 1)  # another shuffle / dropout seed
    assert not all(torch.equal(state_a[k], state_c[k]) for k in state_a)


class _Scripted(torch.nn.Module):
    """One weight; the scripted loss below returns fixed validation losses epoch by epoch."""

    def __init__(self):
        super().__init__()
        self.w = torch.nn.Parameter(torch.zeros(1))

    def forward(self, x):
        return x * self.w


def _scripted_loss(model, val_losses):
    """Training loss ``(w − 1)²``; in eval mode the next value of ``val_losses``."""
    script = iter(val_losses)

    def loss(output, target):
        if model.training:
            return (model.w - 1.0).square().sum()
        return torch.tensor(next(script))

    return loss


def test_fit_restores_best_state_and_stops_on_patience():
    model = _Scripted()
    data = TensorData([np.ones((4, 1), np.float32)], np.zeros(4, np.float32))
    val = TensorData([np.ones((1, 1), np.float32)], np.zeros(1, np.float32))  # one batch: one loss per epoch
    weights, calls = [], []

    def on_epoch(epoch, train_loss, val_loss, elapsed):
        calls.append((epoch, val_loss))
        weights.append(float(model.w.detach()))
        assert elapsed >= 0 and math.isfinite(train_loss)

    losses = [3.0, 2.0, 2.5, 1.0, 1.5, 1.25, 1.125, 0.5, 0.5]
    config = TrainConfig(epochs=9, batch_size=4, optimizer="sgd", lr=0.1, grad_clip=0.0, patience=3)
    result = trainer.fit(model, data, val, _scripted_loss(model, losses), config, on_epoch=on_epoch)
    assert calls == list(enumerate(losses[:7]))
    assert result.best_epoch == 3 and result.best_val_loss == 1.0
    assert result.stopped_early and result.stop_reason == "patience" and len(result.val_loss) == 7
    assert float(model.w.detach()) == pytest.approx(weights[3]) and weights[3] != weights[-1]
    assert not model.training


def test_fit_time_budget_and_divergence():
    data = TensorData([np.ones((8, 1), np.float32)], np.zeros(8, np.float32))
    model = _Scripted()
    config = TrainConfig(epochs=10**6, batch_size=1, lr=1e-3, grad_clip=0.0, max_seconds=0.2)
    result = trainer.fit(model, data, None, lambda out, tgt: (model.w - 1.0).square().sum(), config)
    assert result.stop_reason == "time" and result.stopped_early and result.seconds < 5
    assert math.isnan(result.best_val_loss) and result.best_epoch == len(result.train_loss) - 1
    nan_loss = trainer.fit(_Scripted(), data, data, lambda out, tgt: out.sum() * math.nan, TrainConfig(epochs=5))
    assert nan_loss.stop_reason == "diverged" and len(nan_loss.train_loss) == 1


def test_train_config_is_validated():
    for bad in (dict(optimizer="rmsprop"), dict(epochs=0), dict(lr=-1.0), dict(patience=0), dict(max_seconds=0)):
        with pytest.raises(ValueError, match=next(iter(bad))):
            TrainConfig(**bad)


def test_target_scale_round_trip():
    scale = trainer.TargetScale.from_values([1.0, 2.0, 3.0, math.nan])
    assert (scale.mean, scale.std) == (2.0, 1.0)
    z = scale.transform([1.0, 3.0])
    assert z.tolist() == [-1.0, 1.0] and scale.inverse(z).tolist() == [1.0, 3.0]


# ----------------------------------------------------------------------------------------------------------------
# checkpoints


def test_save_load_round_trip(tmp_path):
    cls, cfg = SMALL["lstm"]
    model = trainer.build_model(cls, cfg, seed=3).eval()
    path = trainer.save_state(model, tmp_path / "run" / "lstm.pt")
    loaded = trainer.load_state(cls, cfg, path)
    data = SequenceData(_random_sequences(np.random.default_rng(7), 6))
    assert np.array_equal(trainer.predict(model, data), trainer.predict(loaded, data))
    assert not loaded.training
    assert [p.name for p in path.parent.iterdir()] == ["lstm.pt"]  # no temporary file left


def test_bad_checkpoints_raise_one_line_errors(tmp_path):
    cls, cfg = SMALL["lstm"]
    good = trainer.save_state(trainer.build_model(cls, cfg), tmp_path / "good.pt")
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(good.read_bytes()[:100])
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint at all")
    code = tmp_path / "code.pt"
    torch.save({"w": torch.zeros(1), "obj": _Scripted()}, code)  # pickled module: refused by weights_only
    cases = [(truncated, cfg), (garbage, cfg), (code, cfg), (tmp_path / "missing.pt", cfg),
             (good, dict(cfg, hidden=8))]
    for path, config in cases:
        with pytest.raises(AircraftVerseError) as info:
            trainer.load_state(cls, config, path)
        message = str(info.value)
        assert path.name in message and "\n" not in message, message
    with pytest.raises(AircraftVerseError, match="shape"):
        trainer.load_state(cls, dict(cfg, hidden=8), good)
    with pytest.raises(AircraftVerseError, match="config"):
        trainer.load_state(cls, dict(cfg, bogus=1), good)
