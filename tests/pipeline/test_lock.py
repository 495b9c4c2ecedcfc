"""One writer per output folder (issue #26): a second build or optimize into a folder in use is refused in one line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from aircraftverse.cli import main
from aircraftverse.errors import AircraftVerseError
from aircraftverse.pipeline.lock import writer_lock

HOLDER = """
import sys
from aircraftverse.pipeline.lock import writer_lock
with writer_lock(sys.argv[1], "build"):
    print("locked", flush=True)
    sys.stdin.read()
"""


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:") and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("argv", [
    ["build", "-n", "2", "--workers", "1", "-q"],
    ["optimize", "--objective", "hover_time", "--method", "random", "--budget", "4", "--workers", "1"]])
def test_a_second_writer_is_refused(argv, tmp_path, capsys):
    out = tmp_path / "run"
    with writer_lock(out, "build"):
        rc = main(argv + ["--out", str(out)])
        line = _one_error_line(capsys.readouterr().err)
    assert rc == 2 and "another aircraftverse run is writing to this folder" in line and str(out) in line
    assert list(out.iterdir()) == []  # the refused run wrote nothing


def test_the_lock_ends_with_its_process_even_when_killed(tmp_path):
    """A lock is never stale: it is released when its holder exits, normally or by SIGKILL."""
    out = tmp_path / "run"
    for stop in ("exit", "kill"):
        holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True)
        try:
            assert holder.stdout.readline().strip() == "locked"
            with pytest.raises(AircraftVerseError, match="another aircraftverse run"):
                with writer_lock(out, "optimize"):
                    pass
        finally:
            if stop == "kill":
                os.kill(holder.pid, signal.SIGKILL)
            holder.stdin.close()
            holder.wait(30)
        with writer_lock(out, "build"):  # free again
            pass


def test_a_folder_the_lock_created_goes_when_nothing_was_written(tmp_path):
    new = tmp_path / "new"
    with pytest.raises(AircraftVerseError):
        with writer_lock(new, "build"):
            raise AircraftVerseError("refused before any work")
    assert not new.exists()
    kept = tmp_path / "kept"
    kept.mkdir()
    with pytest.raises(AircraftVerseError):
        with writer_lock(kept, "build"):
            raise AircraftVerseError("refused before any work")
    assert kept.is_dir()  # the user's own folder stays
