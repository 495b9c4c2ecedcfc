"""The torch fit resumes from its progress file with the weights of an uninterrupted fit; length buckets."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from torch import nn  # noqa: E402

from aircraftverse.learn.trainer import (SequenceData, TrainConfig, bucketed_order, fit,  # noqa: E402
                                         mse_loss)


class _Mean(nn.Module):
    """A tiny sequence model with dropout (the resumed fit must restore the random generators too)."""

    def __init__(self):
        super().__init__()
        torch.manual_seed(0)
        self.lin = nn.Linear(3, 8)
        self.drop = nn.Dropout(0.3)
        self.out = nn.Linear(8, 1)

    def forward(self, tokens, lengths):
        h = self.drop(torch.relu(self.lin(tokens))).sum(1) / lengths[:, None]
        return self.out(h)


def _data(n=300, seed=0):
    rng = np.random.default_rng(seed)
    seqs = [rng.normal(size=(int(rng.integers(2, 30)), 3)).astype(np.float32) for _ in range(n)]
    y = np.array([s[:, 0].mean() for s in seqs], dtype=np.float32)
    return SequenceData(seqs, y)


class _Stop(Exception):
    pass


def test_a_resumed_fit_ends_with_the_uninterrupted_weights(tmp_path):
    config = TrainConfig(epochs=6, batch_size=32, optimizer="adam", lr=1e-2, seed=4, bucket=True)
    train, val = _data(), _data(80, seed=1)
    whole = _Mean()
    ref = fit(whole, train, val, mse_loss, config)

    def stop_after_two(epoch, *_):
        if epoch == 2:
            raise _Stop

    part = _Mean()
    state = tmp_path / "progress.pt"
    with pytest.raises(_Stop):
        fit(part, train, val, mse_loss, config, on_epoch=stop_after_two, progress_file=state)
    assert state.is_file()
    again = _Mean()  # a fresh process would build the model anew
    res = fit(again, train, val, mse_loss, config, progress_file=state)
    assert res.train_loss == ref.train_loss and res.best_epoch == ref.best_epoch
    for a, b in zip(whole.state_dict().values(), again.state_dict().values()):
        assert torch.equal(a, b)
    # a finished fit's file gives its result back without training; another config starts over
    done = fit(_Mean(), train, val, mse_loss, config, progress_file=state)
    assert done.train_loss == ref.train_loss
    other = fit(_Mean(), train, val, mse_loss, TrainConfig(epochs=1, batch_size=32, seed=4), progress_file=state)
    assert len(other.train_loss) == 1


def test_length_buckets_keep_every_example_and_cut_the_padding():
    data = _data(2000)
    lengths = data.lengths()
    gen = torch.Generator().manual_seed(0)
    order = torch.randperm(len(data), generator=gen)
    bucketed = bucketed_order(order, lengths, 64, gen)
    assert sorted(bucketed.tolist()) == list(range(len(data)))

    def padded(o):
        return sum(int(lengths[o[i:i + 64]].max()) * len(o[i:i + 64]) for i in range(0, len(o), 64))

    assert padded(bucketed) < 0.7 * padded(order)
    first = bucketed_order(order, lengths, 64, torch.Generator().manual_seed(5))
    assert torch.equal(first, bucketed_order(order, lengths, 64, torch.Generator().manual_seed(5)))  # seeded


def test_bfloat16_training_learns_keeps_float32_weights_and_is_seeded():
    train, val = _data(), _data(80, seed=1)
    config = TrainConfig(epochs=8, batch_size=32, optimizer="adam", lr=1e-2, seed=2, precision="bfloat16")
    first, second, full = _Mean(), _Mean(), _Mean()
    res = fit(first, train, val, mse_loss, config)
    assert res.val_loss[res.best_epoch] < 0.5 * res.val_loss[0]
    assert all(p.dtype == torch.float32 for p in first.parameters())
    fit(second, train, val, mse_loss, config)
    assert all(torch.equal(a, b) for a, b in zip(first.state_dict().values(), second.state_dict().values()))
    fit(full, train, val, mse_loss, TrainConfig(epochs=8, batch_size=32, optimizer="adam", lr=1e-2, seed=2))
    assert not all(torch.equal(a, b) for a, b in zip(first.state_dict().values(), full.state_dict().values()))
    with pytest.raises(ValueError, match="precision"):
        TrainConfig(precision="float16")
