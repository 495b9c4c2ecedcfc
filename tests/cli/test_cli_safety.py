"""Every command against bad inputs and bad output paths: exit 2, one line on stderr, no traceback,
nothing left behind and nothing of the user's lost."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from aircraftverse.cli import main
from aircraftverse.errors import AircraftVerseError

pytest.importorskip("build123d")  # cad/render/fly/evaluate need the cad and physics extras

PRECIOUS = b"the user's own data\n"


def run(argv, capsys):
    """Run the CLI in-process; return (exit code, stdout, stderr)."""
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse (--help, --version)
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def assert_user_error(rc, err, *, contains: str | None = None):
    """Exit 2 with exactly one line on stderr, starting with 'error:', and no traceback."""
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("error:"), err
    assert "Traceback" not in err
    if contains:
        assert contains in lines[0], lines[0]


def snapshot(root: Path) -> dict:
    """Every path under ``root`` with its content (files) or None (folders)."""
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


@pytest.fixture(scope="module")
def designs(tmp_path_factory):
    """A folder of two generated designs (seed 7)."""
    root = tmp_path_factory.mktemp("designs") / "designs"
    assert main(["generate", "-n", "2", "--seed", "7", "--out", str(root), "--no-progress"]) == 0
    return root


@pytest.fixture(scope="module")
def design(designs):
    return designs / "design_1"


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    """A one-design dataset written by build."""
    root = tmp_path_factory.mktemp("dataset") / "ds"
    assert main(["build", "--n", "1", "--out", str(root), "--workers", "1", "-q", "--no-turns", "--points", "50"]) == 0
    return root


@pytest.fixture(scope="module")
def bad_designs(tmp_path_factory, design):
    """Design inputs that every design-reading command must refuse: name → path."""
    root = tmp_path_factory.mktemp("bad")
    tree = json.loads((design / "design_tree.json").read_text())
    out = {"missing": root / "nope", "empty_folder": root / "empty"}
    out["empty_folder"].mkdir()
    (root / "malformed.json").write_text('{"name": "x", "hub": ')
    out["malformed"] = root / "malformed.json"
    text = json.dumps(tree)
    huge = re.sub(r'"armLength": [^,}]+', '"armLength": 1e308', text, count=1)
    (root / "huge_arm").mkdir()
    (root / "huge_arm" / "design_tree.json").write_text(huge)
    out["huge_arm"] = root / "huge_arm"
    digits = re.sub(r'("armLength":\s*)[^,}\s]+', lambda m: m.group(1) + "1" * 5000, text, count=1)
    assert "1" * 5000 in digits
    (root / "long_integer").mkdir()  # more than Python's 4,300-digit conversion limit
    (root / "long_integer" / "design_tree.json").write_text(digits)
    out["long_integer"] = root / "long_integer"
    net = json.loads((design / "design_low_level.json").read_text())
    for p in net["parameters"]:
        if p["parameter_name"] in ("FUSELAGE_LENGTH", "FUSELAGE_HORZ_DIAMETER", "FUSELAGE_VERT_DIAMETER"):
            p["value"] = "1e-300"
    (root / "tiny_fuselage").mkdir()
    (root / "tiny_fuselage" / "design_low_level.json").write_text(json.dumps(net))
    out["tiny_fuselage"] = root / "tiny_fuselage"
    net = json.loads((design / "design_low_level.json").read_text())
    next(p for p in net["parameters"] if p["parameter_name"].endswith("_Length"))["value"] = "1e308"
    (root / "huge_netlist").mkdir()
    (root / "huge_netlist" / "design_low_level.json").write_text(json.dumps(net))
    out["huge_netlist"] = root / "huge_netlist"
    seq = json.loads((design / "design_seq.json").read_text())
    arm = next(i for i, e in enumerate(seq) if "armLength" in e)
    variants = {"seq_ends_early": seq[:arm + 2], "seq_after_end": seq + [{"node_type": "PropArm"}],
                "seq_nan": seq[:arm] + [{"armLength": float("nan")}] + seq[arm + 1:],
                "seq_negative_arm": seq[:arm] + [{"armLength": -5}] + seq[arm + 1:],
                "seq_huge_arm": seq[:arm] + [{"armLength": 50000}] + seq[arm + 1:]}
    for name, entries in variants.items():
        (root / name).mkdir()
        (root / name / "design_seq.json").write_text(json.dumps(entries))
        out[name] = root / name
    return out


# ----------------------------------------------------------------------------- output paths

def _commands(design, designs, dataset):
    """(name, argv with OUT placeholder, what OUT is: 'folder' or 'file')."""
    return [
        ("generate", ["generate", "-n", "1", "--out", "OUT", "--no-progress"], "folder"),
        ("demo", ["demo", "-n", "1", "--out", "OUT"], "folder"),
        ("convert-file", ["convert", "tree2seq", design / "design_tree.json", "OUT"], "file"),
        ("convert-folders", ["convert", "tree2lowlevel", designs, "OUT"], "folder"),
        ("cad", ["cad", design, "--out", "OUT", "--no-step", "--points", "50"], "folder"),
        ("render", ["render", design, "--out", "OUT"], "file"),
        ("fly", ["fly", design, "--out", "OUT", "--quiet"], "folder"),
        ("fly-plot", ["fly", design, "--out", "FRESH", "--quiet", "--plot", "OUT"], "file"),
        ("evaluate", ["evaluate", design, "--out", "OUT", "--no-turns", "--points", "50"], "folder"),
        ("build", ["build", "--n", "1", "--out", "OUT", "--workers", "1", "-q", "--no-turns"], "folder"),
        ("stats", ["stats", dataset, "--figure", "OUT"], "file"),
        ("tokenize", ["tokenize", design, "--out", "OUT"], "file"),
        ("train", ["train", "--data", dataset, "--task", "mass", "--model", "gbm", "--out", "OUT"], "folder"),
        ("benchmark", ["benchmark", "--data", dataset, "--out", "OUT", "--profile", "quick"], "folder"),
        ("predict", ["predict", design, "--out", "OUT"], "file"),
    ]


COMMAND_NAMES = ["generate", "demo", "convert-file", "convert-folders", "cad", "render", "fly", "fly-plot",
                 "evaluate", "build", "stats", "tokenize", "train", "benchmark", "predict"]
#: the output file name a file-writing command gets in the tests
FILE_NAMES = {"convert-file": "seq.json", "tokenize": "tokens.npy", "predict": "predictions.csv"}
BAD_OUTPUTS = ["user_folder", "regular_file", "under_file"]


def _prepare(kind: str, where: Path, out_name: str) -> Path:
    where.mkdir()
    if kind == "user_folder":
        target = where / out_name
        target.mkdir()
        (target / "notes.txt").write_bytes(PRECIOUS)
    elif kind == "regular_file":
        target = where / out_name
        target.write_bytes(PRECIOUS)
    else:  # a path under a regular file
        (where / "afile").write_bytes(PRECIOUS)
        target = where / "afile" / out_name
    return target


@pytest.mark.parametrize("bad", BAD_OUTPUTS)
@pytest.mark.parametrize("name", COMMAND_NAMES)
def test_bad_output_is_refused_and_nothing_is_lost(name, bad, design, designs, dataset, tmp_path, capsys):
    argv, out_kind = next((a, k) for n, a, k in _commands(design, designs, dataset) if n == name)
    out_name = FILE_NAMES.get(name, "pic.png") if out_kind == "file" else "out"
    target = _prepare(bad, tmp_path / "work", out_name)
    argv = [target if a == "OUT" else tmp_path / "work" / "fresh" if a == "FRESH" else a for a in argv]
    before = snapshot(tmp_path)
    rc, out, err = run(argv, capsys)
    assert_user_error(rc, err)
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("name", ["generate", "demo", "build"])
def test_commands_without_force_do_not_suggest_it(name, design, designs, dataset, tmp_path, capsys):
    """Issue #26: generate, demo and build have no --force; their refusal must not suggest one."""
    argv = next(a for n, a, _ in _commands(design, designs, dataset) if n == name)
    target = _prepare("user_folder", tmp_path / "work", "out")
    rc, _, err = run([target if a == "OUT" else a for a in argv], capsys)
    assert_user_error(rc, err)
    assert "--force" not in err


def test_convert_refuses_a_non_json_file(design, tmp_path, capsys):
    target = tmp_path / "seq.json"
    target.write_bytes(PRECIOUS)
    rc, _, err = run(["convert", "tree2seq", design / "design_tree.json", target], capsys)
    assert_user_error(rc, err, contains="--force")
    assert target.read_bytes() == PRECIOUS


@pytest.mark.parametrize("name", ["cad", "fly", "evaluate"])
def test_force_replaces_only_the_commands_files(name, design, designs, dataset, tmp_path, capsys):
    argv = next(a for n, a, _ in _commands(design, designs, dataset) if n == name)
    target = tmp_path / "out"
    target.mkdir()
    (target / "notes.txt").write_bytes(PRECIOUS)
    rc, _, err = run([target if a == "OUT" else a for a in argv] + ["--force"], capsys)
    assert rc == 0, err
    assert (target / "notes.txt").read_bytes() == PRECIOUS
    assert len(list(target.iterdir())) > 1


@pytest.mark.parametrize("name", ["evaluate", "fly", "cad", "render", "generate", "convert-file", "tokenize"])
def test_rerun_into_own_output_works(name, design, designs, dataset, tmp_path, capsys):
    argv, out_kind = next((a, k) for n, a, k in _commands(design, designs, dataset) if n == name)
    target = tmp_path / (FILE_NAMES.get(name, "pic.png") if out_kind == "file" else "out")
    argv = [target if a == "OUT" else a for a in argv]
    for _ in range(2):
        rc, _, err = run(argv, capsys)
        assert rc == 0, err
    assert target.exists()


def _foreign_file(kind: str, path: Path) -> None:
    """A file of the user's of this type that aircraftverse did not write (a PIL image, a pandas table)."""
    if kind in ("png", "jpg"):
        from PIL import Image

        Image.new("RGB", (8, 8), (200, 30, 30)).save(path, format="PNG" if kind == "png" else "JPEG")
    elif kind == "parquet":
        import pandas as pd

        pd.DataFrame({"design": [f"user_{i}" for i in range(200)], "value": range(200)}).to_parquet(path)
    else:
        path.write_text('{"my": "notes"}')


@pytest.mark.parametrize("name, kind, out_name", [
    ("render", "png", "photo.png"), ("render", "jpg", "photo.jpg"), ("stats", "png", "shot.png"),
    ("fly-plot", "png", "plot.png"), ("predict", "parquet", "user.parquet"), ("convert-file", "json", "mine.json")])
def test_a_file_of_the_same_type_is_not_the_commands_own(name, kind, out_name, design, designs, dataset, tmp_path,
                                                        capsys):
    """Issue #26: a file is replaced only when it is provably this command's earlier output (its writer mark or,
    for JSON, the kind of design file it writes), not when it merely has the same format."""
    argv = next(a for n, a, _ in _commands(design, designs, dataset) if n == name)
    target = tmp_path / out_name
    _foreign_file(kind, target)
    precious = target.read_bytes()
    rc, _, err = run([target if a == "OUT" else tmp_path / "fresh" if a == "FRESH" else a for a in argv], capsys)
    assert_user_error(rc, err, contains="--force")
    assert target.read_bytes() == precious


def test_another_commands_picture_is_not_renders_own(design, dataset, tmp_path, capsys):
    target = tmp_path / "fig.png"
    assert run(["stats", dataset, "--figure", target], capsys)[0] == 0
    stats_png = target.read_bytes()
    rc, _, err = run(["render", design, "--out", target], capsys)
    assert_user_error(rc, err, contains="--force")
    assert target.read_bytes() == stats_png
    assert run(["stats", dataset, "--figure", target], capsys)[0] == 0  # its own: replaced


def test_predict_replaces_its_own_parquet(design, tmp_path, capsys):
    import pyarrow.parquet as pq

    target = tmp_path / "p.parquet"
    for _ in range(2):
        rc, _, err = run(["predict", design, "--out", target, "-q"], capsys)
        assert rc == 0, err
    assert pq.read_metadata(target).metadata[b"aircraftverse"] == b"aircraftverse predict"


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_convert_never_writes_over_its_input(design, tmp_path, force, capsys):
    """`convert tree2seq X.json X.json` used to destroy its input; now refused, --force or not."""
    src = tmp_path / "tree.json"
    shutil.copy(design / "design_tree.json", src)
    before = src.read_bytes()
    for out in (src, tmp_path / "." / "tree.json"):
        rc, _, err = run(["convert", "tree2seq", src, out] + force, capsys)
        assert_user_error(rc, err, contains="is the input file")
        assert src.read_bytes() == before


@pytest.mark.parametrize("fmt", ["png", "svg", "pdf", "jpeg"])
def test_pictures_carry_the_writers_mark(fmt, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aircraftverse._io import figure_bytes, set_writer
    from aircraftverse.cli._output import check_file

    path = tmp_path / f"x.{fmt}"
    set_writer("stats")
    try:
        path.write_bytes(figure_bytes(plt.figure(), fmt))
        check_file(path, fmt)                         # its own: accepted
        set_writer("render")
        with pytest.raises(AircraftVerseError, match="--force"):
            check_file(path, fmt)                     # another command's: refused
    finally:
        set_writer(None)


def test_evaluate_keeps_every_file_of_an_earlier_own_output(design, tmp_path, capsys):
    target = tmp_path / "out"
    argv = ["evaluate", design, "--out", target, "--no-turns", "--points", "50"]
    assert run(argv, capsys)[0] == 0
    names = sorted(p.name for p in target.iterdir())
    assert len(names) == 8
    assert run(argv, capsys)[0] == 0
    assert sorted(p.name for p in target.iterdir()) == names


def test_build_refuses_a_folder_of_someone_elses_designs(designs, tmp_path, capsys):
    copy = tmp_path / "theirs"
    shutil.copytree(designs, copy)
    before = snapshot(copy)
    rc, _, err = run(["build", "--n", "1", "--out", copy, "--workers", "1", "-q", "--resume"], capsys)
    assert_user_error(rc, err, contains="not a dataset")
    assert snapshot(copy) == before


def test_build_resume_with_other_options_is_refused(dataset, capsys):
    before = snapshot(dataset)
    rc, _, err = run(["build", "--n", "1", "--seed", "5", "--out", dataset, "--workers", "1", "-q", "--resume",
                      "--no-turns", "--points", "50"], capsys)
    assert_user_error(rc, err, contains="seed")
    assert snapshot(dataset) == before


# ----------------------------------------------------------------------------- bad design inputs

DESIGN_COMMANDS = {
    "cad": ["cad", "IN", "--out", "OUT", "--no-step"],
    "render": ["render", "IN", "--out", "OUT.png"],
    "fly": ["fly", "IN", "--out", "OUT", "--quiet"],
    "evaluate": ["evaluate", "IN", "--out", "OUT"],
    "convert": ["convert", "tree2lowlevel", "IN", "OUT.json"],
    "validate": ["validate", "IN"],
    "tokenize": ["tokenize", "IN", "--out", "OUT.npy"],
    "predict": ["predict", "IN", "--out", "OUT.csv"],
}
BAD_INPUTS = ["missing", "empty_folder", "malformed", "huge_arm", "long_integer", "tiny_fuselage", "huge_netlist",
              "seq_ends_early", "seq_after_end", "seq_nan", "seq_negative_arm", "seq_huge_arm"]


@pytest.mark.parametrize("bad", BAD_INPUTS)
@pytest.mark.parametrize("name", sorted(DESIGN_COMMANDS))
def test_bad_design_input(name, bad, bad_designs, tmp_path, capsys):
    if name in ("evaluate", "convert", "validate", "tokenize", "predict") and bad in ("huge_netlist", "tiny_fuselage"):
        pytest.skip("reads the tree: a folder with only a netlist is a missing-input case for it")
    src = bad_designs[bad]
    argv = [src if a == "IN" else str(tmp_path / "o") + a[3:] if a.startswith("OUT") else a
            for a in DESIGN_COMMANDS[name]]
    rc, out, err = run(argv, capsys)
    if name == "validate" and bad in ("huge_arm", "seq_nan", "seq_negative_arm", "seq_huge_arm"):
        assert rc == 1 and ("out of range" in out or "finite" in out) and not err  # problems: listed on stdout
        return
    assert_user_error(rc, err)
    assert str(src.name) in err
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- bad option values

BAD_OPTIONS = [
    ["cad", "DESIGN", "--out", "OUT", "--points", "0"],
    ["cad", "DESIGN", "--out", "OUT", "--points", "-5"],
    ["cad", "DESIGN", "--out", "OUT", "--points", "1e12"],
    ["evaluate", "DESIGN", "--out", "OUT", "--points", "0"],
    ["fly", "DESIGN", "--out", "OUT", "--radii", "nan", "nan"],
    ["fly", "DESIGN", "--out", "OUT", "--radii", "inf", "inf"],
    ["fly", "DESIGN", "--out", "OUT", "--radii", "0", "0"],
    ["fly", "DESIGN", "--out", "OUT", "--family", "-1"],
    ["fly", "DESIGN", "--out", "OUT", "--family", "nan"],
    ["fly", "DESIGN", "--out", "OUT", "--plot", "OUT.txt"],
    ["render", "DESIGN", "--out", "OUT.gif"],
    ["build", "--n", str(10**12), "--out", "OUT"],
    ["build", "--n", "0", "--out", "OUT"],
    ["build", "-n", "-3", "--out", "OUT"],
    ["build", "--n", "1", "--workers", "0", "--out", "OUT"],
    ["optimize", "--objective", "hover_time", "--constraint", "5<=mass<=1", "--out", "OUT"],
    ["optimize", "--objective", "hover_time", "--constraint", "mass<=-1", "--out", "OUT"],
    ["optimize", "--objective", "hover_time", "--constraint", "interferences==0.5", "--out", "OUT"],
    ["optimize", "--objective", "hover_time", "--constraint", "mass>=5", "--constraint", "mass<=1", "--out", "OUT"],
    ["build", "--n", "1", "--artifacts", "", "--out", "OUT"],
    ["build", "--n", "1", "--artifacts", ",,,", "--out", "OUT"],
    ["build", "--n", "1", "--artifacts", " ", "--out", "OUT"],
    ["build", "--n", "1", "--points", "0", "--out", "OUT"],
    ["build", "--n", "1", "--scheduler", "bogus", "--out", "OUT"],
    ["build", "--n", "2", "--scheduler", "tcp://127.0.0.1:1", "--out", "OUT", "--workers", "1"],
    ["build", "--n", "1", "--hubs", "7_Sym", "--out", "OUT"],
    ["generate", "-n", "0", "--out", "OUT"],
    ["generate", "--n", "-1", "--out", "OUT"],
    ["generate", "-n", "1", "--seed", "-1", "--out", "OUT"],
    ["catalog", "motors", "--limit", "-3"],
    ["demo", "-n", "0", "--out", "OUT"],
    ["nosuchcommand"],
    ["cad"],
]


@pytest.mark.parametrize("argv", BAD_OPTIONS, ids=lambda a: " ".join(a))
def test_bad_option_values(argv, design, tmp_path, capsys):
    argv = [design if a == "DESIGN" else str(tmp_path / "o") + a[3:] if a.startswith("OUT") else a for a in argv]
    rc, _, err = run(argv, capsys)
    assert_user_error(rc, err)
    assert list(tmp_path.iterdir()) == []


def test_n_and_num_designs_spellings_agree(tmp_path, capsys):
    for i, flag in enumerate(("-n", "--n", "--num-designs")):
        rc, _, err = run(["generate", flag, "1", "--out", tmp_path / f"g{i}", "--no-progress"], capsys)
        assert rc == 0, err
    rc, _, err = run(["build", "-n", "0", "--out", tmp_path / "b"], capsys)
    rc2, _, err2 = run(["generate", "-n", "0", "--out", tmp_path / "b"], capsys)
    assert (rc == rc2 == 2 and "expected an integer in 1..1,000,000" in err
            and "expected an integer in 1..1,000,000" in err2)


def test_damaged_index_parquet(dataset, tmp_path, capsys):
    copy = tmp_path / "ds"
    shutil.copytree(dataset, copy)
    (copy / "index.parquet").write_bytes(b"PAR1 this is not parquet")
    rc, _, err = run(["stats", copy, "--figure", tmp_path / "f.png"], capsys)
    assert_user_error(rc, err, contains="index.parquet")
    assert not (tmp_path / "f.png").exists()


def test_stats_on_a_generate_folder_writes_its_documented_default(designs, tmp_path, capsys, monkeypatch):
    copy = tmp_path / "gen"
    shutil.copytree(designs, copy)
    monkeypatch.chdir(tmp_path)
    rc, out, err = run(["stats", copy], capsys)
    assert rc == 0, err
    assert (copy / "figures" / "summary.png").is_file()
    assert not (tmp_path / "summary.png").exists()


def test_generate_retry_after_a_failure_with_other_options(tmp_path, capsys):
    out = tmp_path / "g"
    rc, _, err = run(["generate", "-n", "1", "--hubs", "4_Sym", "--max-props", "2", "--out", out], capsys)
    assert_user_error(rc, err, contains="no design within the limits")
    assert not (out / "generator.json").exists()
    rc, _, err = run(["generate", "-n", "1", "--out", out, "--no-progress"], capsys)
    assert rc == 0, err


def test_files_follow_the_umask(design, tmp_path, capsys):
    import os

    old = os.umask(0o022)
    try:
        rc, _, err = run(["convert", "tree2seq", design / "design_tree.json", tmp_path / "s.json"], capsys)
        assert rc == 0, err
        rc, _, err = run(["generate", "-n", "1", "--out", tmp_path / "g", "--no-progress"], capsys)
        assert rc == 0, err
    finally:
        os.umask(old)
    assert (tmp_path / "s.json").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "g" / "design_1").stat().st_mode & 0o777 == 0o755
    assert (tmp_path / "g" / "design_1" / "design_tree.json").stat().st_mode & 0o777 == 0o644


def test_convert_to_a_json_name_writes_a_file(design, tmp_path, capsys):
    rc, _, err = run(["convert", "tree2seq", design, tmp_path / "s1.json"], capsys)
    assert rc == 0, err
    assert (tmp_path / "s1.json").is_file()


def test_validate_accepts_a_folder_of_design_folders(designs, capsys):
    rc, out, err = run(["validate", designs], capsys)
    assert rc == 0, err
    assert out.count(": ok") == 2


def test_render_jpeg_is_jpeg(design, tmp_path, capsys):
    rc, _, err = run(["render", design, "--out", tmp_path / "r.jpg"], capsys)
    assert rc == 0, err
    assert (tmp_path / "r.jpg").read_bytes()[:3] == b"\xff\xd8\xff"


def test_fly_counts_interferences_it_computed(design, tmp_path, capsys):
    rc, _, err = run(["fly", design, "--out", tmp_path / "f", "--quiet"], capsys)
    assert rc == 0, err
    rc, _, err = run(["evaluate", design, "--out", tmp_path / "e", "--no-turns", "--points", "50"], capsys)
    assert rc == 0, err
    flown = json.loads((tmp_path / "f" / "output.json").read_text())["Interferences"]
    evaluated = json.loads((tmp_path / "e" / "output.json").read_text())["Interferences"]
    assert flown == evaluated


def test_help_and_version(capsys):
    rc, out, _ = run(["--version"], capsys)
    assert rc == 0 and out.startswith("aircraftverse ")
    rc, out, _ = run(["--help"], capsys)
    assert rc == 0
    from aircraftverse.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name, parser in sub.choices.items():
        assert parser.description, f"{name} has no description"
        assert "§" not in parser.format_help(), f"{name} help cites the spec"
        for action in parser._actions:
            if action.dest != "help":
                assert action.help, f"{name}: {action.dest} has no help"


def test_a_reader_that_stops_early_is_no_error():
    """`aircraftverse catalog motors | head -1` printed `error: Broken pipe` (issue #26). The reader's end of
    the pipe is closed before the command writes, so the first write fails (no race with the pipe buffer)."""
    import os
    import subprocess
    import sys

    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        proc = subprocess.run([sys.executable, "-m", "aircraftverse", "catalog", "motors"], stdout=write_end,
                              stderr=subprocess.PIPE, timeout=120)
    finally:
        os.close(write_end)
    assert proc.stderr.decode() == "" and proc.returncode == 141, (proc.returncode, proc.stderr[-300:])



@pytest.mark.parametrize("damage", [b'{"Mass": 1.0,', b"", "{}".encode("utf-16"), b"[1, 2]",
                                    b'{"Mass": ' + b"1" * 5000 + b"}"])
@pytest.mark.parametrize("command", [["stats", "ROOT"], ["serve", "ROOT", "--port", "0"]])
def test_a_damaged_output_json_in_an_original_layout_folder_is_one_line(damage, command, dataset, tmp_path, capsys):
    """Issue #26: one damaged output.json in an original-layout dataset was a traceback."""
    root = tmp_path / "original"
    shutil.copytree(dataset / "design_1", root / "design_1")
    shutil.copytree(dataset / "design_1", root / "design_2")
    (root / "design_2" / "output.json").write_bytes(damage)
    rc, _, err = run([root if a == "ROOT" else a for a in command], capsys)
    assert_user_error(rc, err, contains="design_2/output.json")


def test_convert_of_a_folder_is_all_or_nothing(designs, tmp_path, capsys):
    """Issue #26: one bad design among several wrote the others and printed two lines; now nothing and one."""
    root = tmp_path / "in"
    shutil.copytree(designs, root)
    (root / "design_2" / "design_tree.json").write_text('{"name": "x", "hub": ')
    out = tmp_path / "out"
    rc, _, err = run(["convert", "tree2lowlevel", root, out], capsys)
    assert_user_error(rc, err, contains="design_2")
    assert "nothing was written" in err and not out.exists()
    (root / "design_2" / "design_tree.json").write_text((designs / "design_2" / "design_tree.json").read_text())
    rc, _, err = run(["convert", "tree2lowlevel", root, out], capsys)
    assert rc == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["design_1", "design_2"]


def test_fly_says_its_metrics_are_the_straight_passes(design, tmp_path, capsys):
    """Issue #26: fly (turns off) and evaluate (turns on) print different Max_Speed / Max_Distance for one
    design; fly now says why."""
    rc, out, err = run(["fly", design, "--out", tmp_path / "f"], capsys)
    assert rc == 0, err
    assert "straight flight only" in out and "--turns" in out
    rc, out, err = run(["fly", design, "--out", tmp_path / "g", "--turns"], capsys)
    assert rc == 0, err
    assert "straight flight only" not in out


@pytest.mark.parametrize("hub, words", [("4sym", "did you mean 4_Sym?"), ("XYZ", "16 hub types")])
def test_an_unknown_hub_type_is_a_short_hint(hub, words, tmp_path, capsys):
    """Issue #26: the one-line error listed every hub type; now a suggestion, or a count and where the list is."""
    rc, _, err = run(["generate", "-n", "1", "--hubs", hub, "--out", tmp_path / "g"], capsys)
    assert_user_error(rc, err, contains=words)
    assert len(err) < 200


@pytest.mark.parametrize("foreign", ["mine.txt", "gbm/mass/notes.txt", "photos/a.png"])
def test_benchmark_save_models_keeps_out_of_a_users_folder(foreign, dataset, tmp_path, capsys):
    from aircraftverse.cli.learn import _is_saved_model

    keep = tmp_path / "keep"
    (keep / "gbm" / "mass").mkdir(parents=True)
    (keep / "gbm" / "mass" / "model.json").write_text("{}")
    assert _is_saved_model(keep / "gbm")  # an earlier run's checkpoints are its own
    (keep / foreign).parent.mkdir(parents=True, exist_ok=True)
    (keep / foreign).write_bytes(PRECIOUS)
    before = snapshot(keep)
    rc, _, err = run(["benchmark", "--data", dataset, "--out", tmp_path / "report", "--profile", "quick",
                      "--save-models", keep], capsys)
    assert_user_error(rc, err, contains="--save-models")
    assert snapshot(keep) == before and not (tmp_path / "report").exists()


READERS = [["fly", "IN.inp", "--out", "OUT"], ["validate", "IN.json"], ["cad", "IN.json", "--out", "OUT"],
           ["tokenize", "IN.json", "--out", "OUT.npy"], ["predict", "IN.json", "--out", "OUT.csv"]]


@pytest.mark.parametrize("argv", READERS, ids=lambda a: a[0])
@pytest.mark.parametrize("content", [bytes(range(256)) * 2, b"\x1b[31m\x01\x02 not a design\x07\n"],
                         ids=["binary", "control"])
def test_binary_input_is_never_echoed_raw(argv, content, tmp_path, capsys):
    src = tmp_path / ("in" + Path(argv[1]).suffix)
    src.write_bytes(content)
    argv = [src if a.startswith("IN") else str(tmp_path / "o") + a[3:] if a.startswith("OUT") else a for a in argv]
    rc, _, err = run(argv, capsys)
    assert_user_error(rc, err)
    assert all(c.isprintable() for c in err.rstrip("\n")), ascii(err)
    assert "\ufffd" not in err
