"""The generative model: a learned policy over the generator's decisions (grammar-valid by construction)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aircraftverse.cli import main


def _training_set(n=160, seed=0):
    """Decision records of generator designs with labels made up from their records (a test stand-in)."""
    from aircraftverse.design.generator import Generator
    from aircraftverse.learn.generative import TrainingSet, decision_record

    gen = Generator()
    records = [decision_record(gen, seed, k)[1] for k in range(1, n + 1)]
    first = np.array([r.values[0] for r in records])
    labels = {"hover_time": 300.0 * (first > 0.5), "max_distance": 1000.0 * first, "mass": 2.0 + 4.0 * first}
    split = np.array(["train" if i % 5 else "val" for i in range(n)])
    return TrainingSet([f"design_{k}" for k in range(1, n + 1)], records, labels, split)


@pytest.fixture(scope="module")
def small_model():
    from aircraftverse.learn.generative import GenerativeConfig, fit

    return fit(_training_set(), GenerativeConfig(hidden=16, embed=8, epochs=3, batch_size=32))


def test_records_replay_the_generator():
    """A design's record, fed back as the stream, gives the same design: the record is the design."""
    from aircraftverse.design.gen_random import RandomStream
    from aircraftverse.design.generator import Generator, design_streams
    from aircraftverse.design.tree_io import dumps_tree
    from aircraftverse.learn.generative import decision_record

    class Replay(RandomStream):
        __slots__ = ("values",)

        def __init__(self, values):
            super().__init__(np.random.default_rng(0))
            self.values = list(values)

        def random(self):
            return self.values.pop(0)

    gen = Generator()
    for k in (1, 2, 7, 30):
        tree, rec = decision_record(gen, 0, k)
        assert dumps_tree(tree) == dumps_tree(gen.design(0, k))
        assert len(rec.sites) == len(rec.values) and all(rec.sites) and rec.sites[0] == "hub"
        name = f"design_{k}_{design_streams(0, k)[0]}"
        again = gen.draw_from(Replay(rec.values), name, k).tree
        assert dumps_tree(again) == dumps_tree(tree)


def test_the_numpy_policy_is_the_torch_network(small_model):
    import torch

    from aircraftverse.learn.generative import BINS, _net, _Policy

    net = _net(len(small_model.vocab), small_model.config.hidden, small_model.config.embed)
    net.load_state_dict({k: torch.from_numpy(v) for k, v in small_model.weights.items()})
    net.double()
    sites = torch.tensor([[1, 3, 2, 5]])
    prev = torch.tensor([[BINS, 7, 100, 0]])
    cond = torch.tensor([[0.5, 0.2, 0.3, 1.0, 1.0, 1.0]], dtype=torch.float64)
    with torch.no_grad():
        want, _ = net(sites, prev, cond)
    policy = _Policy(small_model)
    h = np.zeros(policy.hidden)
    c = policy.condition(cond[0].numpy())
    for t in range(4):
        logits, h = policy.step(int(sites[0, t]), int(prev[0, t]), c, h)
        np.testing.assert_allclose(logits, want[0, t].numpy(), rtol=1e-9, atol=1e-9)


def test_samples_validate_compile_and_repeat(small_model):
    from aircraftverse.design.tree_io import dumps_tree
    from aircraftverse.design.validate import validate
    from aircraftverse.learn.generative import sample

    draws = sample(small_model, 40, seed=3)
    assert all(d.netlist is not None and not validate(d.tree) for d in draws)
    again = sample(small_model, 40, seed=3)
    assert [dumps_tree(d.tree) for d in draws] == [dumps_tree(d.tree) for d in again]
    other = sample(small_model, 40, seed=4)
    assert [dumps_tree(d.tree) for d in draws] != [dumps_tree(d.tree) for d in other]
    conditioned = sample(small_model, 10, seed=3, conditions=["hover_time=300", "mass<=5"], guidance=2.0)
    assert all(d.netlist is not None for d in conditioned)


def test_training_resumes_to_the_uninterrupted_model(tmp_path):
    from aircraftverse.learn.generative import GenerativeConfig, fit

    ts = _training_set(100)
    whole = fit(ts, GenerativeConfig(hidden=8, embed=4, epochs=4, batch_size=32, patience=10))
    progress = tmp_path / "progress.pt"
    fit(ts, GenerativeConfig(hidden=8, embed=4, epochs=2, batch_size=32, patience=10), progress_file=progress)
    import torch

    saved = torch.load(progress, weights_only=False)
    saved["fingerprint"] = (str(GenerativeConfig(hidden=8, embed=4, epochs=4, batch_size=32, patience=10)),
                            *saved["fingerprint"][1:])
    torch.save(saved, progress)
    resumed = fit(ts, GenerativeConfig(hidden=8, embed=4, epochs=4, batch_size=32, patience=10),
                  progress_file=progress)
    assert resumed.val_loss == whole.val_loss
    for k in whole.weights:
        np.testing.assert_array_equal(resumed.weights[k], whole.weights[k])


def test_checkpoint_round_trip_and_bad_conditions(small_model, tmp_path):
    from aircraftverse.errors import AircraftVerseError
    from aircraftverse.learn.generative import load, parse_condition, sample, save

    save(small_model, tmp_path / "gm")
    back = load(tmp_path / "gm")
    assert back.vocab.sites == small_model.vocab.sites
    assert [d.tree.name for d in sample(back, 3, seed=1)] == ["design_1", "design_2", "design_3"]
    assert parse_condition("mass<=8").op == "<="
    for text, words in [("speed=3", "unknown metric 'speed'"), ("mass<=0", "impossible"), ("mass", "expected NAME"),
                        ("hover_time=-5", "impossible")]:
        with pytest.raises(AircraftVerseError, match=words):
            parse_condition(text)
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "model.json").write_text(json.dumps({"format": "aircraftverse-model-1", "model": "ours"}))
    with pytest.raises(AircraftVerseError, match="not a generative model checkpoint"):
        load(tmp_path / "other")


def test_sample_command(small_model, tmp_path, capsys):
    from aircraftverse.learn.generative import save

    save(small_model, tmp_path / "gm")
    out = tmp_path / "samples"
    assert main(["sample", "--model", str(tmp_path / "gm"), "-n", "4", "--condition", "hover_time=200",
                 "--seed", "2", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["design_1", "design_2", "design_3", "design_4", "sample.json"]
    assert {p.name for p in (out / "design_1").iterdir()} >= {"design_tree.json", "design_low_level.json"}
    capsys.readouterr()
    for argv, words in [
        (["sample", "--model", str(tmp_path / "gm"), "--condition", "mass<=0", "--out", str(tmp_path / "x")],
         "impossible"),
        (["sample", "--model", str(tmp_path / "nowhere"), "--out", str(tmp_path / "x")], "no model.json"),
    ]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
        assert not (tmp_path / "x").exists()
