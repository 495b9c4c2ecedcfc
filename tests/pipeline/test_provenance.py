"""Provenance (issue #25): build.json and the data card say which software and machine computed a dataset;
a resume elsewhere says so in one line; a Dask build over workers with other BLAS kernels gives the same bytes."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from aircraftverse.pipeline import build
from aircraftverse.pipeline.build import BuildSpec
from aircraftverse.pipeline.provenance import Environment, resume_note

SPEC = BuildSpec(n=3, seed=0, points=1000, turns=False)


def _hashes(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.glob("design_*/*"))}


def test_the_environment_names_versions_and_machine():
    env = Environment.current()
    assert env.packages["numpy"] == np.__version__
    assert env.python.count(".") == 2 and env.machine and env.cpu
    assert env.blas.startswith("openblas ") or env.blas in ("unknown", "none")
    again = Environment.from_dict(json.loads(json.dumps(env.to_dict())))
    assert again == env and again.differences(env) == []
    assert Environment.from_dict({"python": "3.11"}) is None and Environment.from_dict(None) is None


def test_the_resume_note_says_what_differs():
    env = Environment.current()
    older = Environment.from_dict({**env.to_dict(), "packages": {**env.packages, "numpy": "1.0.0"}})
    note = resume_note(older, env)
    assert note.startswith("note: this dataset was built in another environment") and "\n" not in note
    assert f"numpy 1.0.0 -> {np.__version__}" in note and "may differ" in note
    cpu_only = Environment.from_dict({**env.to_dict(), "cpu": "Another CPU", "blas": "openblas Sandybridge"})
    assert "do not depend on the BLAS kernel" in resume_note(cpu_only, env)
    assert resume_note(env, env) is None and resume_note(None, env) is None


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
def test_build_records_the_environment_and_resume_elsewhere_says_so(tmp_path, capsys):
    root = tmp_path / "ds"
    build(SPEC, root, workers=1, quiet=True)
    info = json.loads((root / "build.json").read_text())
    assert info["environment"] == Environment.current().to_dict()
    card = (root / "DATACARD.md").read_text()
    assert f"numpy {np.__version__}" in card and "BLAS openblas" in card
    # the same dataset resumed "elsewhere": another numpy recorded
    info["environment"]["packages"]["numpy"] = "1.0.0"
    (root / "build.json").write_text(json.dumps(info))
    capsys.readouterr()
    build(BuildSpec(n=4, seed=SPEC.seed, points=SPEC.points, turns=SPEC.turns), root, workers=1, resume=True)
    notes = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("note: this dataset")]
    assert len(notes) == 1 and "numpy 1.0.0 ->" in notes[0]
    info = json.loads((root / "build.json").read_text())
    assert info["environment"] == Environment.current().to_dict()
    assert info["earlier_environments"][-1]["packages"]["numpy"] == "1.0.0"
    assert "Earlier runs of this build" in (root / "DATACARD.md").read_text()


def test_an_interrupted_first_run_leaves_its_environment(tmp_path, monkeypatch):
    import sys

    build_module = sys.modules["aircraftverse.pipeline.build"]

    def stop(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(build_module, "run_batch", stop)
    with pytest.raises(KeyboardInterrupt):
        build(SPEC, tmp_path / "cut", workers=1, quiet=True)
    info = json.loads((tmp_path / "cut" / "build.json").read_text())
    assert info["spec"] == SPEC.to_dict() and info["environment"]["packages"]["numpy"] == np.__version__


@pytest.mark.slow  # a Dask cluster of two workers with other kernels
def test_dask_workers_with_other_blas_kernels_give_the_local_bytes(tmp_path):
    """Two ``dask worker`` processes, one under Sandybridge and one under Prescott kernels: the local bytes."""
    import os
    import subprocess
    import sys

    distributed = pytest.importorskip("dask.distributed")
    spec = BuildSpec(n=6, seed=0, points=1000, turns=True)
    local = tmp_path / "local"
    build(spec, local, workers=1, quiet=True)
    procs = []
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        try:
            for kernel in ("Sandybridge", "Prescott"):
                env = {**os.environ, "OPENBLAS_CORETYPE": kernel}
                procs.append(subprocess.Popen(
                    [sys.executable, "-m", "distributed.cli.dask_worker", cluster.scheduler_address, "--nthreads", "1",
                     "--no-nanny", "--host", "127.0.0.1", "--no-dashboard", "--name", kernel],
                    env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            client.wait_for_workers(2, timeout=120)

            def kernel_in_use():
                import numpy  # noqa: F401
                import threadpoolctl

                return [i.get("architecture") for i in threadpoolctl.threadpool_info() if i.get("user_api") == "blas"]

            seen = client.run(kernel_in_use)
            assert len({tuple(v) for v in seen.values()}) == 2, seen  # the two workers really run other kernels
            other = tmp_path / "dask"
            build(spec, other, scheduler=cluster.scheduler_address, quiet=True)
        finally:
            for p in procs:
                p.terminate()
            for p in procs:
                p.wait(timeout=60)
    ours = _hashes(other)
    assert ours and ours == _hashes(local)
