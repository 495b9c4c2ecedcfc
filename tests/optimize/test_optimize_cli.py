"""``aircraftverse optimize``: one-line user errors (exit 2), a small run, and kill + ``--resume``."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aircraftverse.cli import main

pytestmark = pytest.mark.slow  # runs inverse-design searches (left out by make test-fast)

ARGS = ["--objective", "hover_time", "--constraint", "interferences==0", "--budget", "30", "--seed", "11",
        "--workers", "1", "-q"]


@pytest.mark.parametrize("args, message", [
    (["--objective", "hovr_time"], "unknown metric 'hovr_time'"),
    (["--objective", "hover_time:maxi"], "must be max or min"),
    (["--objective", "2*hover_time+*mass"], "malformed expression"),
    (["--objective", "hub"], "is a category"),
    ([], "at least one --objective"),
    (["--objective", "hover_time", "--constraint", "mass<<8"], "malformed expression"),
    (["--objective", "hover_time", "--constraint", "masss<=8"], "unknown metric 'masss'"),
    (["--objective", "hover_time", "--constraint", "hub in 7_Sym"], "unknown hub type"),
    (["--objective", "hover_time", "--constraint", "props>=17"], "no number of propellers"),
    (["--objective", "hover_time", "--constraint", "wings==12", "--constraint", "props==1", "--budget", "8"],
     "no design within the limits"),
    (["--objective", "hover_time", "--budget", "5"], "--budget 5 is impossible"),
    (["--objective", "hover_time", "--budget", "20", "--population", "12"], "needs at least 24"),
    (["--objective", "hover_time", "--budget", "0"], "expected an integer in 1..1,000,000"),
    (["--objective", "hover_time", "--budget", "2e3"], "expected an integer"),
    (["--objective", "hover_time", "--method", "annealing"], "invalid choice"),
    (["--objective", "hover_time", "--method", "random", "--surrogate"], "--surrogate"),
])
def test_bad_input_is_one_line_exit_2(args, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["optimize", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert err.count("\n") == 1 and err.startswith("error:")
    assert not out.exists(), "nothing is written for a user error"


def test_foreign_folder_is_refused(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["optimize", "--objective", "hover_time", "--out", str(tmp_path)]) == 2
    assert "not an optimize run" in capsys.readouterr().err
    assert (tmp_path / "notes.txt").read_text() == "mine" and len(list(tmp_path.iterdir())) == 1


def test_metrics_table(capsys):
    assert main(["optimize", "--metrics"]) == 0
    out = capsys.readouterr().out
    assert "hover_time" in out and "span" in out and "aliases:" in out


def _records(root: Path) -> int:
    return len(list((root / "records").glob("design_*.json"))) if (root / "records").is_dir() else 0


def test_kill_and_resume_gives_the_uninterrupted_history(tmp_path):
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    assert main(["optimize", *ARGS, "--out", str(whole)]) == 0 or (whole / "best.json").is_file()
    cmd = [sys.executable, "-m", "aircraftverse", "optimize", *ARGS, "--out", str(cut)]
    paused = tmp_path / "paused"  # the run stops for good once 12 designs are stored (pipeline.pause)
    env = {**os.environ, "AIRCRAFTVERSE_PAUSE_AFTER": "12", "AIRCRAFTVERSE_PAUSE_FILE": str(paused)}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                            env=env)
    deadline = time.time() + 180
    try:
        while not paused.exists() and proc.poll() is None and time.time() < deadline:
            time.sleep(0.05)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert paused.exists(), "the run did not reach its pause point"
    done = _records(cut)
    assert 12 <= done < 30, f"the run should be cut part way, {done} designs were finished"
    assert not (cut / "best.json").exists()
    rc = subprocess.run([*cmd, "--resume"], capture_output=True, text=True)
    assert rc.returncode in (0, 1), rc.stderr
    assert f"({done} read back)" in rc.stdout, rc.stdout
    assert (cut / "history.parquet").read_bytes() == (whole / "history.parquet").read_bytes()
    assert (cut / "best.json").read_bytes() == (whole / "best.json").read_bytes()
