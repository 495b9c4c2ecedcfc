"""Dataset builds: local pool vs Dask give identical files; SIGKILL or Ctrl-C + resume; failures are recorded."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from aircraftverse.pipeline import DESIGN_FILES, Dataset, build
from aircraftverse.pipeline.build import BuildSpec

pytestmark = pytest.mark.slow  # builds datasets (pool, Dask, interrupted runs) (left out by make test-fast)

N = 20
SPEC = BuildSpec(n=N, seed=11, points=1000, turns=False)


def tree_hashes(root: Path) -> dict[str, str]:
    """sha256 of every file of every design folder (the dataset content)."""
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.glob("design_*/*"))}


@pytest.fixture(scope="module")
def local_build(tmp_path_factory):
    root = tmp_path_factory.mktemp("local")
    result = build(SPEC, root, workers=2, scheduler="local", quiet=True)
    return root, result


def test_local_build_writes_the_eight_files(local_build):
    root, result = local_build
    assert result.built + result.failed == N and result.built >= N - 2
    ds = Dataset(root)
    df = ds.index
    assert len(df) == N and set(df["split"]) <= {"train", "val", "test"}
    ok = df[df.status != "failed"]
    for folder in ok.folder.dropna():
        names = sorted(p.name for p in (root / folder).iterdir())
        assert names == sorted(DESIGN_FILES), folder
        files = ds[folder]
        assert files.trims.shape == (51, 12) and files.trims.dtype == np.float64
        assert files.point_cloud.shape == (1000, 3) and files.point_cloud.dtype == np.float32
        assert set(files.output) == set(df.columns) & set(files.output)
        assert files.output["Mass"] == pytest.approx(df.set_index("folder").loc[folder, "Mass"])
    for name in ("index.parquet", "splits.json", "DATACARD.md", "croissant.json", "figures/summary.png", "build.json"):
        assert (root / name).exists(), name
    splits = json.loads((root / "splits.json").read_text())
    assert sorted(splits["train"] + splits["val"] + splits["test"]) == sorted(ok.id)
    assert f"{N}" in (root / "DATACARD.md").read_text()
    assert not list(root.glob(".design_*"))


def test_croissant_metadata_loads(local_build):
    mlc = pytest.importorskip("mlcroissant")
    root, _ = local_build
    ds = mlc.Dataset(jsonld=str(root / "croissant.json"))
    records = list(ds.records(record_set="designs"))
    assert len(records) == N


def test_dask_local_cluster_gives_identical_files(local_build, tmp_path):
    pytest.importorskip("dask.distributed")
    root, _ = local_build
    other = tmp_path / "dask"
    result = build(SPEC, other, workers=2, scheduler="processes", quiet=True)
    assert result.built + result.failed == N
    assert tree_hashes(other) == tree_hashes(root)
    cols = [c for c in pd.read_parquet(root / "index.parquet").columns if not c.startswith("time_")]
    pd.testing.assert_frame_equal(pd.read_parquet(other / "index.parquet")[cols],
                                  pd.read_parquet(root / "index.parquet")[cols])


def test_existing_dask_scheduler_address(local_build, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    root, _ = local_build
    spec = BuildSpec(n=4, seed=SPEC.seed, points=SPEC.points, turns=SPEC.turns)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        result = build(spec, tmp_path / "tcp", scheduler=cluster.scheduler_address, quiet=True)
    assert cluster.scheduler_address.startswith("tcp://") and result.built + result.failed == 4
    ours = tree_hashes(tmp_path / "tcp")
    first_four = {f"design_{i}" for i in range(1, 5)}
    assert ours and ours == {k: v for k, v in tree_hashes(root).items() if k.split("/")[0] in first_four}


def test_unreachable_scheduler_is_a_clear_error(tmp_path):
    from aircraftverse.errors import AircraftVerseError

    with pytest.raises(AircraftVerseError, match="cannot reach the Dask scheduler"):
        build(BuildSpec(n=1, seed=1), tmp_path / "x", scheduler="tcp://127.0.0.1:9", quiet=True)


def test_sigkill_then_resume_gives_the_same_dataset(local_build, tmp_path):
    root, _ = local_build
    killed = tmp_path / "killed"
    cmd = [sys.executable, "-m", "aircraftverse", "build", "--n", str(N), "--seed", str(SPEC.seed), "--points", "1000",
           "--no-turns", "--workers", "2", "--out", str(killed), "-q"]
    paused = tmp_path / "paused"  # the workers stop for good once 4 designs are stored (pipeline.pause)
    env = {**os.environ, "AIRCRAFTVERSE_PAUSE_AFTER": "4", "AIRCRAFTVERSE_PAUSE_FILE": str(paused)}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                            env=env)
    deadline = time.time() + 180
    while time.time() < deadline and not paused.exists() and proc.poll() is None:
        time.sleep(0.05)
    assert paused.exists(), "the build did not reach its pause point"
    os.killpg(proc.pid, signal.SIGKILL)  # the whole process group, workers included
    proc.wait()
    done_before = len(list((killed / "records").glob("*.json")))
    assert 4 <= done_before < 4 + 2  # each of the two workers stops after its next stored design at most
    # no partial design folders: every design folder present has all its files
    for folder in killed.glob("design_*"):
        assert len(list(folder.iterdir())) in (0, len(DESIGN_FILES)) or folder.name.startswith(".")
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "skipped" in r.stdout
    assert tree_hashes(killed) == tree_hashes(root)


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _cmdline(pid: int) -> str:
    """A process's command line ("" once it has exited: a process listed a moment ago may be gone)."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_text()
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the process table from /proc")
@pytest.mark.parametrize("presses", [1, 2])
def test_ctrl_c_stops_the_build_and_its_workers(local_build, tmp_path, presses):
    """Ctrl-C (once, or twice back to back) ends a pooled build at once, leaves no worker behind and only whole
    designs; ``--resume`` then finishes the same dataset."""
    root, _ = local_build
    out = tmp_path / "interrupted"
    cmd = [sys.executable, "-m", "aircraftverse", "build", "--n", str(N), "--seed", str(SPEC.seed), "--points", "1000",
           "--no-turns", "--workers", "2", "--out", str(out), "-q"]
    # as from a terminal: a shell starts background jobs with SIGINT ignored, and a test run started that way
    # would hand the build an ignored Ctrl-C; the build gets the default disposition back before it starts
    interactive = [sys.executable, "-c", "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
                   "os.execv(sys.executable, [sys.executable, *sys.argv[1:]])", *cmd[1:]]
    paused = tmp_path / "paused"  # the pool's workers stop once 3 designs are stored (pipeline.pause)
    env = {**os.environ, "AIRCRAFTVERSE_PAUSE_AFTER": "3", "AIRCRAFTVERSE_PAUSE_FILE": str(paused)}
    proc = subprocess.Popen(interactive, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=env)
    deadline = time.time() + 180
    # wait (on events, not a guessed delay) until the pool runs: its workers exist and have reached the pause
    while time.time() < deadline and proc.poll() is None:
        workers = [k for k in _children(proc.pid) if "spawn_main" in _cmdline(k)]
        if len(workers) >= 2 and paused.exists():
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the build ended before it could be interrupted"
    helpers = _children(proc.pid)
    for _ in range(presses):
        os.killpg(proc.pid, signal.SIGINT)  # what the terminal sends: the whole foreground group gets it
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        state = {k: Path(f"/proc/{k}/stat").read_text().split()[2] for k in [proc.pid, *helpers] if _alive(k)}
        masks = {who: [ln for ln in Path(f"/proc/{pid}/status").read_text().splitlines()
                       if ln.startswith(("SigBlk", "SigIgn", "SigCgt"))] for who, pid in (("build", proc.pid),
                                                                                       ("pytest", os.getpid()))}
        state = f"{state}, signal masks {masks}"
        os.killpg(proc.pid, signal.SIGKILL)
        _, err = proc.communicate()
        pytest.fail(f"the build did not end within 60 s of Ctrl-C (process states {state}); stderr: {err[-2000:]}")
    assert proc.returncode in (130, -signal.SIGINT), err
    assert "Traceback" not in err
    deadline = time.time() + 20
    while time.time() < deadline and any(_alive(k) for k in helpers):
        time.sleep(0.05)
    assert not [k for k in helpers if _alive(k)], "a worker outlived the build"
    stored = len(list(out.glob("records/*.json")))
    assert 0 < stored < N
    for folder in out.glob("design_*"):
        assert sorted(p.name for p in folder.iterdir()) in ([], sorted(DESIGN_FILES)), folder
    r = subprocess.run(cmd + ["--resume"], capture_output=True, text=True)  # no pause: the real run
    assert r.returncode == 0, r.stderr
    assert tree_hashes(out) == tree_hashes(root)


def test_resume_rebuilds_damaged_designs(local_build, tmp_path, capsys):
    """A finished design whose files no longer match its record (truncated, emptied, pickled, one file gone, an
    extra file; or, for a record without the file list, unreadable) is built again by ``--resume``."""
    import shutil

    from aircraftverse.pipeline.store import FILES_KEY, finished_designs

    root, _ = local_build
    copy = tmp_path / "copy"
    shutil.copytree(root, copy)
    ok = sorted(finished_designs(copy))
    assert len(ok) >= 6
    a, b, c, d, e, f = (copy / f"design_{k}" for k in ok[:6])
    (a / "output.json").write_bytes((a / "output.json").read_bytes()[:40])
    (b / "trims.npy").write_bytes(b"")
    np.save(c / "pointCloud.npy", np.array([{"x": 1}], dtype=object), allow_pickle=True)
    (d / "cadfile.stl").unlink()
    (e / "notes.txt").write_text("mine")
    record = copy / "records" / f"{f.name}.json"  # an older build's record: no file list, checked by reading
    meta = json.loads(record.read_text())
    del meta[FILES_KEY]
    record.write_text(json.dumps(meta))
    (f / "trims.npy").write_bytes(b"\x93NUMPY garbage")
    damaged = []
    finished_designs(copy, on_damaged=lambda k, what: damaged.append((k, what)))
    assert sorted(k for k, _ in damaged) == ok[:6]
    result = build(SPEC, copy, workers=1, resume=True)
    assert result.built == 6 and result.skipped == N - 6
    assert "6 finished designs are damaged and are built again" in capsys.readouterr().err
    assert tree_hashes(copy) == tree_hashes(root)


def test_refuses_to_overwrite_without_resume(local_build):
    from aircraftverse.errors import AircraftVerseError

    root, _ = local_build
    with pytest.raises(AircraftVerseError, match="--resume"):
        build(SPEC, root, workers=1, quiet=True, finalize=False)


def test_a_failing_design_is_recorded_and_the_rest_completes(tmp_path, monkeypatch):
    import importlib

    ev = importlib.import_module("aircraftverse.pipeline.evaluate")  # the module, not the function

    original = ev.STAGES

    def boom(ctx, rec, catalog, options):
        if ctx.k == 3:
            raise RuntimeError("simulated geometry failure")

    monkeypatch.setattr(ev, "STAGES", (original[0], ("geometry", boom)))
    spec = BuildSpec(n=5, seed=3, points=1000, physics=False)
    result = build(spec, tmp_path / "ds", workers=1, quiet=True)
    assert result.failed == 1 and result.built == 4
    df = pd.read_parquet(tmp_path / "ds" / "index.parquet").set_index("k")
    assert df.loc[3, "status"] == "failed:geometry" and "simulated geometry failure" in df.loc[3, "error"]
    assert not (tmp_path / "ds" / "design_3").exists() and (tmp_path / "ds" / "design_4").is_dir()
    r = build(spec, tmp_path / "ds", workers=1, quiet=True, resume=True)
    assert r.skipped == 4 and r.failed == 1  # resume redoes only the failed design
