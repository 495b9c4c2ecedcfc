"""The kernels' warm-up (``aircraftverse compile``): it compiles what designs need, and its stamp says when it ran."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from aircraftverse.physics import _kernels, warmup

needs_numba = pytest.mark.skipif(not _kernels.AVAILABLE, reason="numba not installed (or AIRCRAFTVERSE_NO_NUMBA set)")

# evaluates designs after the warm-up in a fresh numba cache and lists what numba compiled meanwhile
_AFTER_WARMUP = textwrap.dedent("""
    import json, sys, tempfile
    from aircraftverse.physics.warmup import compile_kernels, kernels_compiled
    if __name__ == "__main__":
        before = kernels_compiled()
        compile_kernels(processes=2)
        from numba.core import event
        compiled = []
        class Listener(event.Listener):
            def on_start(self, e):
                pass
            def on_end(self, e):
                f = e.data["dispatcher"].py_func
                compiled.append(f.__module__ + "." + f.__qualname__)
        event.register("numba:compile", Listener())
        from aircraftverse.catalog import Catalog
        from aircraftverse.design import compile_netlist
        from aircraftverse.design.generator import DEFAULT_CONFIG, Generator
        from aircraftverse.geometry.placement import place
        from aircraftverse.physics.screen import estimated_model, screen
        from aircraftverse.pipeline.build import BuildSpec, run_batch
        rows = run_batch(BuildSpec(n=24, seed=0), list(range(1, 25)), tempfile.mkdtemp())
        catalog = Catalog.load()
        gen = Generator(DEFAULT_CONFIG, catalog)
        for k in range(1, 41):
            netlist = compile_netlist(gen.design(7, k), catalog)
            screen(estimated_model(place(netlist, catalog), netlist, catalog))
        ours = sorted({name for name in compiled if name.startswith("aircraftverse.")})
        print(json.dumps({"before": before, "after": kernels_compiled(), "compiled": ours,
                          "statuses": sorted({status.split(":")[0] for _, status in rows})}))
""")


@needs_numba
@pytest.mark.slow
def test_after_the_warm_up_designs_compile_nothing(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    done = subprocess.run([sys.executable, "-c", _AFTER_WARMUP], env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["before"] is False and out["after"] is True
    assert "ok" in out["statuses"]  # some of the designs trim: the solver's every round ran
    assert out["compiled"] == []


@needs_numba
def test_the_stamp_says_whether_the_kernels_were_compiled_here(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    assert warmup.stamp_path() == tmp_path / "numba" / "aircraftverse-kernels.json"
    assert not warmup.kernels_compiled()
    stamp = warmup._fingerprint()
    warmup.stamp_path().write_text(json.dumps(stamp), encoding="utf-8")
    assert warmup.kernels_compiled()
    for change in ({"numba": "0.0"}, {"cpu": "another"}, {"sources": {**stamp["sources"], "_kernels.py": [0, 1]}}):
        warmup.stamp_path().write_text(json.dumps({**stamp, **change}), encoding="utf-8")
        assert not warmup.kernels_compiled(), change
    warmup.stamp_path().write_text("{not json", encoding="utf-8")
    assert not warmup.kernels_compiled()


def test_an_unwritable_cache_folder_gives_no_stamp(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(blocker / "numba"))
    assert warmup.stamp_path() is None
    assert not warmup.kernels_compiled()


def test_a_build_compiles_the_kernels_first_only_when_they_are_not(tmp_path, monkeypatch):
    from aircraftverse.pipeline.build import BuildSpec, build

    calls = []
    monkeypatch.setattr(warmup, "compile_kernels", lambda **kw: calls.append(kw) or 0.0)
    for compiled, n in ((True, 1), (False, 2)):
        monkeypatch.setattr(warmup, "kernels_compiled", lambda c=compiled: c)
        build(BuildSpec(n=n, seed=0, geometry=False), tmp_path / "d", workers=1, quiet=True, resume=True,
              finalize=False)
    assert calls == [{"processes": 2, "quiet": True}]


def test_a_compile_that_fails_only_costs_the_build_time(tmp_path, monkeypatch, capsys):
    from aircraftverse.pipeline.build import BuildSpec, build

    def broken(**kw):
        raise RuntimeError("no processes here")

    monkeypatch.setattr(warmup, "kernels_compiled", lambda: False)
    monkeypatch.setattr(warmup, "compile_kernels", broken)
    result = build(BuildSpec(n=1, seed=0, geometry=False), tmp_path / "d", workers=1, finalize=False)
    assert result.built == 1 and result.failed == 0
    assert "not compiled ahead (RuntimeError: no processes here)" in capsys.readouterr().err


def test_a_read_only_package_keeps_its_stamp_in_the_users_cache(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("AIRCRAFTVERSE_CACHE", str(tmp_path / "cache"))
    real = warmup._writable
    monkeypatch.setattr(warmup, "_writable", lambda folder: folder.name != "__pycache__" and real(folder))
    path = warmup.stamp_path()
    assert path.parent == tmp_path / "cache" / "kernels" and path.name.endswith("aircraftverse-kernels.json")


def test_the_compile_command_says_when_there_is_nothing_to_do(monkeypatch, capsys):
    from aircraftverse.cli import main

    monkeypatch.setattr(warmup, "kernels_compiled", lambda: True)
    monkeypatch.setattr(warmup, "compile_kernels", lambda **kw: pytest.fail("compiled again"))
    assert main(["compile"]) == 0
    assert "compiled already" in capsys.readouterr().err or not _kernels.AVAILABLE
