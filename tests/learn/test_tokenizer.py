"""The 749-dim token encoding (spec §6): hand-computed tokens, layout, unknowns, normaliser, CLI."""

from __future__ import annotations

import json
import shutil
import warnings

import numpy as np
import pytest
from refdata import REFERENCE, REFERENCE_DESIGNS, SHARED, require_shared

from aircraftverse.cli import main
from aircraftverse.design import to_sequence
from aircraftverse.errors import AircraftVerseError
from aircraftverse.learn import NormStats, Tokenizer, Vocabulary, normalize

K, V = 43, 673
MARKER = K + V - 1          # 715: value one-hot of 'Value'
MOTOR = slice(716, 733)
BATTERY = slice(733, 743)
PROP = slice(743, 748)
FLOAT = 748


def _nonzero(row) -> set:
    return set(np.flatnonzero(row).tolist())


def _seq(*tokens):
    """A sequence with the two header entries and the given ``(key, value)`` tokens."""
    return [{"generator_version": "UAV2_gen12"}, {"name": "t"}, *({k: v} for k, v in tokens)]


# --------------------------------------------------------------------------- vocabulary and layout


def test_layout_of_the_packaged_vocabulary(tokenizer):
    v = tokenizer.vocabulary
    assert (v.n_keys, v.n_values, v.n_attributes, v.dim, tokenizer.dim) == (43, 673, 32, 749, 749)
    assert v.marker_column == MARKER and v.values[-1] == "Value"
    assert v.attribute_slices == {"Motor": MOTOR, "Battery": BATTERY, "Propeller": PROP}
    # spec §6.7: the first and last keys of the index order
    assert v.keys[:3] == ("gpsY", "chordOuter", "battery2X") and v.keys[-1] == "battery1Y"
    assert Vocabulary.from_dict(v.to_dict()) == v


def test_packaged_vocabulary_equals_the_released_one():
    ref = require_shared(REFERENCE / "encoding_749.json")
    released = Vocabulary.load(ref)
    assert released == Vocabulary.load()
    doc = json.loads(ref.read_text())
    assert released.key_index == doc["encoding_dict_keys"]
    assert released.value_index == doc["encoding_dict_values"]


def test_catalog_covers_the_vocabulary(tokenizer):
    assert tokenizer.missing_components() == ()
    for cat, n in (("Motor", 146), ("Battery", 56), ("Propeller", 348)):
        names, rows = tokenizer.corpus_attributes(cat)
        assert rows.shape == (n, {"Motor": 17, "Battery": 10, "Propeller": 5}[cat])
        assert set(names) <= set(tokenizer.vocabulary.values)


def test_corpus_attributes_are_the_raw_corpus_values(tokenizer):
    corpus = json.loads(require_shared(SHARED / "data" / "corpus" / "corpus_dic.json").read_text())
    for cat in ("Motor", "Battery", "Propeller"):
        names, rows = tokenizer.corpus_attributes(cat)
        assert list(names) == list(corpus[cat])
        cols = dict(tokenizer.vocabulary.attribute_columns)[cat]
        expect = np.array([[corpus[cat][n][c] for c in cols] for n in names])
        np.testing.assert_array_equal(rows, expect)


# --------------------------------------------------------------------------- hand-computed tokens


def test_design_1_tokens_by_hand(tokenizer):
    path = require_shared(REFERENCE / "design_1" / "design_seq.json")
    X = tokenizer.encode_file(path)
    assert X.shape == (27, 749) and X.dtype == np.float32
    # entry 2 {node_type: ConnectedHub4_Sym}: key 18, value 443
    assert _nonzero(X[0]) == {18, K + 443}
    # entry 3 {node_type: PropArm}: value 406
    assert _nonzero(X[1]) == {18, K + 406}
    # entry 4 {armLength: 413.5996130739701}: key 28, 'Value' marker, float slot
    assert _nonzero(X[2]) == {28, MARKER, FLOAT}
    assert X[2, FLOAT] == np.float32(413.5996130739701)
    # entry 5 {motorType: t_motor_AT3530KV580}: key 31, value 147, the 17 motor attributes
    assert _nonzero(X[3]) == {31, K + 147, *range(716, 733)}
    np.testing.assert_array_equal(
        X[3, MOTOR],
        np.float32([43.0, 30.0, 99.99, 3.0, 18.0, 1.9, 0.12271767989951328, 0.016464304457782276, 580.0,
                    55.0, 65.0, 1400.0, 6.0, 4.0, 5.0, 75.0, 0.298]),
    )
    # entry 6 {propType: apc_propellers_18x8}: key 9, value 125, the 5 propeller attributes
    assert _nonzero(X[4]) == {9, K + 125, *range(743, 748)}
    np.testing.assert_array_equal(X[4, PROP], np.float32([457.2, 14.986, 203.2, 7.9375, 0.13213076699999998]))
    # entry 7 {offset: 41.65…}; entry 8 {angle: 0.0}: the float slot holds 0
    assert _nonzero(X[5]) == {20, MARKER, FLOAT}
    assert _nonzero(X[6]) == {26, MARKER} and X[6, FLOAT] == 0.0
    # entry 9 {node_type: SingleBatteryFuselageWithComponents}: value 95
    assert _nonzero(X[7]) == {18, K + 95}
    # entry 10 {batteryType: TurnigyGraphene2200mAh3S75C}: key 29, value 600, the 10 battery attributes
    assert _nonzero(X[8]) == {29, K + 600, *range(733, 743)}
    np.testing.assert_array_equal(X[8, BATTERY], np.float32([2200, 75, 32.73, 106, 10, 150, 31, 11.1, 0.23, 35]))
    # entry 11 {length: 106.0}: key 8
    assert _nonzero(X[9]) == {8, MARKER, FLOAT} and X[9, FLOAT] == 106.0
    # the remaining 17 fuselage floats are plain numeric tokens
    assert np.all(X[10:, MARKER] == 1.0) and np.all(X[10:, K:MARKER] == 0.0)


def test_every_reference_design_has_one_key_and_one_value_per_token(tokenizer):
    for name in REFERENCE_DESIGNS:
        path = require_shared(REFERENCE / name / "design_seq.json")
        entries = json.loads(path.read_text())
        X = tokenizer.encode(entries, file=str(path))
        assert X.shape == (len(entries) - 2, 749), name
        np.testing.assert_array_equal(X[:, :K].sum(axis=1), 1.0, err_msg=name)
        np.testing.assert_array_equal(X[:, K:K + V].sum(axis=1), 1.0, err_msg=name)
        numeric = np.array([not isinstance(v, str) for e in entries[2:] for v in e.values()])
        np.testing.assert_array_equal(X[:, MARKER] == 1.0, numeric, err_msg=name)
        np.testing.assert_array_equal(X[~numeric, FLOAT], 0.0, err_msg=name)


def test_booleans_go_to_the_float_slot(tokenizer):
    X = tokenizer.encode(_seq(("taperOffset", True), ("taperOffset", False)))
    assert _nonzero(X[0]) == {30, MARKER, FLOAT} and X[0, FLOAT] == 1.0
    assert _nonzero(X[1]) == {30, MARKER} and X[1, FLOAT] == 0.0
    path = require_shared(REFERENCE / "design_11" / "design_seq.json")
    entries = json.loads(path.read_text())
    i = next(i for i, e in enumerate(entries) if "taperOffset" in e)
    assert tokenizer.encode(entries)[i - 2, FLOAT] == float(entries[i]["taperOffset"])


def test_key_aliases(tokenizer):
    X = tokenizer.encode(_seq(("arm1length", 10.0), ("arm2length", 20.0), ("arm1Length", 10.0)))
    assert _nonzero(X[0]) == {38, MARKER, FLOAT} and _nonzero(X[1]) == {27, MARKER, FLOAT}
    np.testing.assert_array_equal(X[0], X[2])


def test_propeller_name_plus_E_rule(catalog, tokenizer):
    stem_e = next(n for n in catalog.propellers if n.endswith("E") and n[:-1] not in catalog.propellers)
    stem = stem_e[:-1]
    want = np.float32(list(catalog.propellers[stem_e].raw.values()))
    # a vocabulary that has the stem as a value (as the original's data-driven vocabulary could)
    v = tokenizer.vocabulary
    vocab = Vocabulary(v.keys, (*v.values[:-1], stem, "Value"), v.attribute_columns)
    X = Tokenizer(vocab, catalog).encode(_seq(("propType", stem)))
    assert _nonzero(X[0]) == {9, K + V - 1, *range(744, 749)}  # V grew by one: blocks shift by one
    np.testing.assert_array_equal(X[0, 744:749], want)
    # the packaged vocabulary lacks the stem: ignore mode zeroes its one-hot but keeps the attributes
    X = Tokenizer(catalog=catalog, unknown="ignore").encode(_seq(("propType", stem)))
    assert _nonzero(X[0]) == {9, *range(743, 748)}
    np.testing.assert_array_equal(X[0, PROP], want)


def test_tree_and_folder_inputs(tokenizer, generated, tmp_path):
    from aircraftverse.design import dumps_tree

    tree = generated[0].tree
    X = tokenizer.encode(to_sequence(tree))
    np.testing.assert_array_equal(tokenizer.encode(tree), X)
    (tmp_path / "design_tree.json").write_text(dumps_tree(tree))
    np.testing.assert_array_equal(tokenizer.encode_file(tmp_path), X)
    assert X.shape == (len(to_sequence(tree)) - 2, 749)


# --------------------------------------------------------------------------- unknowns and malformed input


def test_unknown_value_names_file_and_entry(tokenizer, sequences):
    seq = [dict(e) for e in sequences[0]]
    i = next(i for i, e in enumerate(seq) if "motorType" in e)
    seq[i] = {"motorType": "Foo"}
    with pytest.raises(AircraftVerseError) as err:
        tokenizer.encode(seq, file="design_seq.json")
    assert str(err.value) == f"design_seq.json: at entry {i}: unknown value 'Foo' for key 'motorType'"


def test_unknown_key_suggests_the_close_one(tokenizer):
    with pytest.raises(AircraftVerseError,
                       match=r"x\.json: at entry 3: unknown key 'armLenght'; did you mean 'armLength'"):
        tokenizer.encode(_seq(("node_type", "PropArm"), ("armLenght", 1.0)), file="x.json")


def test_ignore_mode_zeroes_unknown_parts(catalog, tokenizer):
    seq = _seq(("motorType", "Foo"), ("fooKey", 3.0), ("node_type", "NoSuchNode"), ("nacaProfile", None),
               ("armLength", 5.0))
    with pytest.raises(AircraftVerseError):
        tokenizer.encode(seq)
    X = Tokenizer(catalog=catalog, unknown="ignore").encode(seq)
    assert X.shape == (5, 749)
    assert _nonzero(X[0]) == {31}                      # key kept, value and motor block zero
    assert _nonzero(X[1]) == {MARKER, FLOAT}           # unknown key: no key one-hot
    assert _nonzero(X[2]) == {18}
    assert _nonzero(X[3]) == {35}
    np.testing.assert_array_equal(X[4], tokenizer.encode(_seq(("armLength", 5.0)))[0])


@pytest.mark.parametrize(
    "entries, message",
    [
        ({"a": 1}, "must be a JSON list"),
        ([{"generator_version": "UAV2_gen12"}], "at entry 1: sequence ended"),
        ([{"name": "x"}, {"generator_version": "g"}], "at entry 0: expected the header key 'generator_version'"),
        (_seq(("node_type", "PropArm"))[:2] + [{"a": 1, "b": 2}], "at entry 2: expected a one-entry object"),
        (_seq(("motorType", "PropArm")), "at entry 2: 'PropArm' for key 'motorType' is not a motor of the catalog"),
    ],
)
def test_malformed_sequences(tokenizer, entries, message):
    with pytest.raises(AircraftVerseError, match=message):
        tokenizer.encode(entries, file="f.json")


def test_bad_unknown_option():
    with pytest.raises(ValueError, match="unknown must be one of"):
        Tokenizer(unknown="skip")


# --------------------------------------------------------------------------- normaliser


def test_norm_stats_by_hand(tokenizer, sequences):
    train = sequences[:30]
    stats = tokenizer.fit_norm(train)
    k = tokenizer.vocabulary.key_index
    arm = np.array([v for s in train for e in s[2:] for key, v in e.items() if key == "armLength"])
    assert stats.count[k["armLength"]] == len(arm)
    assert stats.mean[k["armLength"]] == pytest.approx(arm.mean(), rel=1e-12)
    assert stats.std[k["armLength"]] == pytest.approx(arm.std(ddof=1), rel=1e-12)
    assert stats.is_boolean[k["taperOffset"]] == (stats.count[k["taperOffset"]] > 0)
    assert not stats.is_boolean[k["armLength"]]

    X = tokenizer.encode(sequences[35])
    Xn = stats.normalize(X)
    assert Xn.dtype == np.float32 and Xn.shape == X.shape
    np.testing.assert_array_equal(Xn[:, :K + V], X[:, :K + V])       # one-hots untouched
    rows = np.flatnonzero(X[:, k["armLength"]])
    want = (X[rows, FLOAT].astype(np.float64) - arm.mean()) / arm.std(ddof=1)
    np.testing.assert_allclose(Xn[rows, FLOAT], want, rtol=1e-6)
    # motor block: z-score over all 146 corpus motors (unbiased std)
    _, motors = tokenizer.corpus_attributes("Motor")
    m = np.flatnonzero(X[:, k["motorType"]])[0]
    np.testing.assert_allclose(Xn[m, MOTOR], (X[m, MOTOR] - motors.mean(0)) / motors.std(0, ddof=1), rtol=1e-5,
                               atol=1e-6)
    # rows without attributes keep zero blocks
    other = np.flatnonzero(X[:, k["node_type"]])
    np.testing.assert_array_equal(Xn[other, 716:748], 0.0)


def test_norm_special_cases(tokenizer):
    train = [_seq(("taperOffset", True), ("taperOffset", False), ("load", 7.0), ("load", 7.0), ("span", 3.0),
                  ("span", float("nan")))]
    stats = tokenizer.fit_norm(train)
    X = tokenizer.encode(_seq(("taperOffset", True), ("load", 9.0), ("span", 5.0), ("length", 4.0)))
    X = np.vstack([X, np.zeros((2, 749), np.float32)])                 # padding rows
    with pytest.warns(UserWarning, match="length"):
        Xn = stats.normalize(X)
    assert Xn[0, FLOAT] == 1.0          # boolean key: unchanged
    assert Xn[1, FLOAT] == 2.0          # std 0: v − mean
    assert Xn[2, FLOAT] == 2.0          # seen once: std undefined → v − mean
    assert Xn[3, FLOAT] == 0.0          # never seen while fitting
    np.testing.assert_array_equal(Xn[4:], 0.0)
    with pytest.raises(ValueError, match="shape"):
        stats.normalize(X[:, :-1])


def test_norm_stats_round_trip(tokenizer, sequences):
    stats = tokenizer.fit_norm(sequences[:30])
    text = json.dumps(stats.to_dict(), allow_nan=False)
    back = NormStats.from_dict(json.loads(text))
    assert back == stats
    X = tokenizer.encode(sequences[31])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(back.normalize(X), stats.normalize(X))
        np.testing.assert_array_equal(tokenizer.normalize(X, back), normalize(X, stats))
    with pytest.raises(AircraftVerseError, match="malformed normalisation stats"):
        NormStats.from_dict({**stats.to_dict(), "mean": [0.0]}, file="stats.json")


def test_fit_norm_unknown_key(tokenizer, catalog):
    seq = _seq(("fooKey", 1.0), ("load", 2.0), ("load", 4.0))
    with pytest.raises(AircraftVerseError, match="s.json: at entry 2: unknown key 'fooKey'"):
        tokenizer.fit_norm([seq], files=["s.json"])
    stats = Tokenizer(catalog=catalog, unknown="ignore").fit_norm([seq])
    assert sum(stats.count) == 2


# --------------------------------------------------------------------------- CLI


@pytest.fixture
def designs_dir(tmp_path, generated):
    """A folder of three design folders (design_seq.json only) and one with a tree only."""
    from aircraftverse.design import dumps_sequence, dumps_tree

    root = tmp_path / "designs"
    for k, d in enumerate(generated[:3], start=1):
        (root / f"design_{k}").mkdir(parents=True)
        (root / f"design_{k}" / "design_seq.json").write_text(dumps_sequence(d.tree))
    (root / "design_10").mkdir()
    (root / "design_10" / "design_tree.json").write_text(dumps_tree(generated[3].tree))
    (root / "notes").mkdir()
    return root


def test_cli_one_design(tokenizer, designs_dir, tmp_path, capsys):
    out = tmp_path / "tokens.npy"
    assert main(["tokenize", str(designs_dir / "design_1"), "--out", str(out)]) == 0
    X = np.load(out)
    np.testing.assert_array_equal(X, tokenizer.encode_file(designs_dir / "design_1" / "design_seq.json"))
    assert json.loads(capsys.readouterr().out)["designs"] == 1
    # rerunning over our own output is fine; a foreign file is refused, then replaced with --force
    assert main(["tokenize", str(designs_dir / "design_2"), "--out", str(out)]) == 0
    foreign = tmp_path / "other.npy"
    foreign.write_bytes(b"not ours")
    assert main(["tokenize", str(designs_dir / "design_1"), "--out", str(foreign)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "other.npy: --out: file exists and is not a" in err
    assert foreign.read_bytes() == b"not ours"
    assert main(["tokenize", str(designs_dir / "design_1"), "--out", str(foreign), "--force"]) == 0
    np.testing.assert_array_equal(np.load(foreign), X)


def test_cli_folder_of_designs(tokenizer, designs_dir, tmp_path, capsys):
    out = tmp_path / "all.npz"
    assert main(["tokenize", str(designs_dir), "--out", str(out)]) == 0
    with np.load(out) as z:
        assert z.files == ["design_1", "design_2", "design_3", "design_10"]
        for name in z.files:
            np.testing.assert_array_equal(z[name], tokenizer.encode_file(designs_dir / name))
    first = out.read_bytes()
    assert main(["tokenize", str(designs_dir), "--out", str(out)]) == 0
    assert out.read_bytes() == first                      # deterministic archive
    assert main(["tokenize", str(designs_dir), "--out", str(tmp_path / "all.npy")]) == 2
    assert "is a .npz file" in capsys.readouterr().err


def test_cli_unknown_value(designs_dir, tmp_path, capsys):
    seq_file = designs_dir / "design_2" / "design_seq.json"
    seq = json.loads(seq_file.read_text())
    i = next(i for i, e in enumerate(seq) if "propType" in e)
    seq[i] = {"propType": "apc_propellers_99x1"}
    seq_file.write_text(json.dumps(seq))
    out = tmp_path / "all.npz"
    capsys.readouterr()
    assert main(["tokenize", str(designs_dir), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{seq_file}: at entry {i}: unknown value 'apc_propellers_99x1' for key 'propType'" in err
    assert "1 of 4 designs could not be tokenized; nothing written" in err
    assert not out.exists()
    assert main(["tokenize", str(designs_dir), "--out", str(out), "--unknown", "ignore"]) == 0
    with np.load(out) as z:
        assert not z["design_2"][i - 2, K:K + V].any()


def test_cli_bad_paths(designs_dir, tmp_path, capsys):
    assert main(["tokenize", str(tmp_path / "nope"), "--out", str(tmp_path / "t.npy")]) == 2
    assert "no such file or folder" in capsys.readouterr().err
    (tmp_path / "dir.npy").mkdir()
    assert main(["tokenize", str(designs_dir / "design_1"), "--out", str(tmp_path / "dir.npy")]) == 2
    assert "is a folder" in capsys.readouterr().err
    other = tmp_path / "other.npy"
    np.save(other, np.zeros((3, 5)))            # an .npy, but not a token matrix of ours
    assert main(["tokenize", str(designs_dir / "design_1"), "--out", str(other)]) == 2
    assert "749 columns" in capsys.readouterr().err
    assert np.load(other).shape == (3, 5)


def test_cli_reference_folder(tmp_path):
    src = require_shared(REFERENCE / "design_1")
    dst = tmp_path / "design_1"
    shutil.copytree(src, dst)
    assert main(["tokenize", str(dst / "design_seq.json"), "--out", str(tmp_path / "d1.npy")]) == 0
    assert np.load(tmp_path / "d1.npy").shape == (27, 749)
