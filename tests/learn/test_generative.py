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

    draws = [s.draw for s in sample(small_model, 40, seed=3)]
    assert all(d.netlist is not None and not validate(d.tree) for d in draws)
    again = [s.draw for s in sample(small_model, 40, seed=3)]
    assert [dumps_tree(d.tree) for d in draws] == [dumps_tree(d.tree) for d in again]
    other = [s.draw for s in sample(small_model, 40, seed=4)]
    assert [dumps_tree(d.tree) for d in draws] != [dumps_tree(d.tree) for d in other]
    conditioned = sample(small_model, 10, seed=3, conditions=["hover_time=300", "mass<=5"], guidance=2.0)
    assert all(s.draw.netlist is not None and s.met is None for s in conditioned)


def test_the_screen_keeps_candidates_the_surrogates_say_meet_the_conditions(small_model):
    from aircraftverse.design.tree_io import dumps_tree
    from aircraftverse.learn.generative import Screen, sample
    from aircraftverse.learn.predict import load_predictors

    models = load_predictors()
    kept = sample(small_model, 4, seed=5, conditions=["hover_time>=60", "mass<=8"], screen=Screen(models, batch=8))
    assert all(s.met and s.predicted["hover_time"] >= 60 and s.predicted["mass"] <= 8 for s in kept)
    assert sum(s.tries for s in kept) > 4  # the generator's designs hover one time in seven
    # a sample does not depend on the screen's batch size
    again = sample(small_model, 4, seed=5, conditions=["hover_time>=60", "mass<=8"], screen=Screen(models, batch=3))
    assert [dumps_tree(s.draw.tree) for s in kept] == [dumps_tree(s.draw.tree) for s in again]
    assert [s.tries for s in kept] == [s.tries for s in again]
    # interferences=0: a screen-only condition (the interference classifier's probability below one half)
    clean = sample(small_model, 2, seed=5, conditions=["hover_time>=1", "interferences=0"], screen=Screen(models))
    assert all(s.met and s.predicted["interferences"] < 0.5 and s.predicted["hover_time"] >= 1 for s in clean)
    # out of tries: the candidate that misses least, marked as not met
    hard = sample(small_model, 1, seed=5, conditions=["hover_time=5000"], screen=Screen(models, tries=6, batch=4))
    assert hard[0].met is False and hard[0].tries == 6


def test_a_model_that_does_not_beat_the_generator_stays_the_generator():
    """Labels that say nothing about the decisions: no epoch beats the uniform start on validation, so the start
    is kept (its last layer zero: the generator's own draws)."""
    from aircraftverse.learn.generative import UNIFORM_LOSS, GenerativeConfig, fit

    ts = _training_set(120, seed=2)
    rng = np.random.default_rng(0)
    ts.labels = {name: rng.permutation(values) for name, values in ts.labels.items()}
    model = fit(ts, GenerativeConfig(hidden=16, embed=8, epochs=3, batch_size=16, lr=0.05, patience=2))
    assert min(model.val_loss) > UNIFORM_LOSS + 0.01 and model.best_epoch == -1
    assert not np.any(model.weights["head.2.weight"]) and not np.any(model.weights["head.2.bias"])
    # such a policy skips its network: the same designs as running it
    from aircraftverse.design.tree_io import dumps_tree
    from aircraftverse.learn.generative import _Policy, sample

    fast = _Policy(model)
    slow = _Policy(model)
    slow.uniform = False
    assert fast.uniform
    trees = {}
    for name, policy in (("fast", fast), ("slow", slow)):
        import aircraftverse.learn.generative as gm

        original = gm._Policy
        gm._Policy = lambda _m, p=policy: p
        try:
            trees[name] = [dumps_tree(s.draw.tree) for s in sample(model, 12, seed=9, guidance=1.5)]
        finally:
            gm._Policy = original
    assert trees["fast"] == trees["slow"]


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
    assert [s.draw.tree.name for s in sample(back, 3, seed=1)] == ["design_1", "design_2", "design_3"]
    assert parse_condition("mass<=8").op == "<="
    assert parse_condition("interferences=0").name == "interferences"
    for text, words in [("speed=3", "unknown metric 'speed'"), ("mass<=0", "impossible"), ("mass", "expected NAME"),
                        ("hover_time=-5", "impossible"), ("interferences=2", "expected interferences=0")]:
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
                 "--tries", "20", "--seed", "2", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["design_1", "design_2", "design_3", "design_4", "sample.json"]
    assert main(["sample", "-n", "2", "--seed", "1", "--out", str(tmp_path / "shipped")]) == 0  # the shipped model
    assert sorted(p.name for p in (tmp_path / "shipped").iterdir()) == ["design_1", "design_2", "sample.json"]
    manifest = json.loads((out / "sample.json").read_text())
    assert manifest["screen"]["tries"] == 20 and len(manifest["samples"]) == 4
    assert all(1 <= s["tries"] <= 20
               and set(s["predicted"]) == {"hover_time", "max_distance", "mass", "interferences"}
               for s in manifest["samples"])
    assert {p.name for p in (out / "design_1").iterdir()} >= {"design_tree.json", "design_low_level.json"}
    capsys.readouterr()
    for argv, words in [
        (["sample", "--model", str(tmp_path / "gm"), "--condition", "mass<=0", "--out", str(tmp_path / "x")],
         "impossible"),
        (["sample", "--model", str(tmp_path / "nowhere"), "--out", str(tmp_path / "x")], "no model.json"),
        (["sample", "--model", str(tmp_path / "gm"), "--condition", "mass<=5", "--tolerance", "2",
          "--out", str(tmp_path / "x")], "--tolerance"),
    ]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
        assert not (tmp_path / "x").exists()


def test_a_surrogate_labelled_corpus_is_made_in_chunks_and_read_back(tmp_path, monkeypatch):
    import aircraftverse.learn.generative as gm
    from aircraftverse.design.generator import Generator
    from aircraftverse.learn.data import inputs_of_trees
    from aircraftverse.learn.predict import load_predictors, predict_inputs

    monkeypatch.setattr(gm, "CORPUS_CHUNK", 20)
    models = load_predictors()
    corpus = gm.surrogate_corpus(tmp_path / "corpus", 30, seed=11, models=models)
    assert sorted(p.name for p in (tmp_path / "corpus").iterdir()) == ["corpus_s11_1-20.npz", "corpus_s11_21-30.npz"]
    assert len(corpus.records) == 30 and set(corpus.split) == {"train"}
    tree, record = gm.decision_record(Generator(), 11, 27)
    assert corpus.records[26].sites == record.sites and corpus.records[26].values == record.values
    want = predict_inputs(inputs_of_trees([tree]), models)
    assert corpus.labels["mass"][26] == pytest.approx(float(want["mass_kg"][0]))
    again = gm.surrogate_corpus(tmp_path / "corpus", 30, seed=11, models="unused: read from the chunks")
    assert all(np.array_equal(again.labels[c], corpus.labels[c]) for c in gm.CONDITIONS)
    both = gm.joined(_training_set(40), corpus)
    assert len(both.records) == 70 and list(both.split[-30:]) == ["train"] * 30
