"""The per-machine shape cache (``aircraftverse._cache``): same ``Geom.stp`` bytes with it cold, warm, off or broken."""

from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor

import pytest

pytest.importorskip("build123d")
pytest.importorskip("diskcache")

from aircraftverse import _cache  # noqa: E402
from aircraftverse.geometry import brep, step  # noqa: E402

DRAWS = [(0, k) for k in range(1, 7)]


def _assemblies(draws=DRAWS):
    from aircraftverse.catalog import Catalog
    from aircraftverse.design import compile_netlist
    from aircraftverse.design.generator import DEFAULT_CONFIG, Generator
    from aircraftverse.geometry.placement import place

    catalog = Catalog.load()
    gen = Generator(DEFAULT_CONFIG, catalog)
    return [place(compile_netlist(gen.design(seed, k), catalog), catalog) for seed, k in draws]


def _fresh_process_caches():
    step.clear_block_cache()
    brep.clear_solid_cache()


def _step_files(assemblies):
    _fresh_process_caches()
    return [step.step_bytes(a) for a in assemblies]


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("AIRCRAFTVERSE_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv(_cache.NO_CACHE_ENV, raising=False)
    monkeypatch.setattr(_cache, "_OPEN", {})
    yield tmp_path / "cache"
    for c in _cache._OPEN.values():
        if c is not None:
            c.close()
    _fresh_process_caches()


@pytest.fixture(scope="module")
def assemblies():
    return _assemblies()


@pytest.fixture(scope="module")
def uncached(assemblies):
    mp_env = pytest.MonkeyPatch()
    mp_env.setenv(_cache.NO_CACHE_ENV, "1")
    try:
        return _step_files(assemblies)
    finally:
        mp_env.undo()
        _fresh_process_caches()


def test_same_bytes_with_the_cache_cold_and_warm_and_nothing_built_when_warm(cache_dir, assemblies, uncached,
                                                                             monkeypatch):
    assert _step_files(assemblies) == uncached  # cold: computed, and stored
    assert len(_cache.shape_cache()) > 0 and (cache_dir / "shapes").is_dir()
    built = []
    real = brep.local_solid

    def counting(part, *args, **kw):
        built.append(part.kind)
        return real(part, *args, **kw)

    monkeypatch.setattr(step, "local_solid", counting)
    assert _step_files(assemblies) == uncached  # warm: read back
    from aircraftverse.geometry.partshape import PER_DESIGN_KINDS

    assert set(built) <= PER_DESIGN_KINDS  # only the kinds kept per design were built again


def test_off_means_off(cache_dir, assemblies, uncached, monkeypatch):
    monkeypatch.setenv(_cache.NO_CACHE_ENV, "1")
    assert _cache.shape_cache() is None
    assert _step_files(assemblies[:2]) == uncached[:2]
    assert not (cache_dir / "shapes").exists()


def test_damaged_or_foreign_entries_are_misses(cache_dir, assemblies, uncached):
    _step_files(assemblies)
    cache = _cache.shape_cache()
    damaged = [("text only",), 42, ("text", 42), ("text", "12"), ("text", (1.5,)), ("text", [1, 2])]
    for n, key in enumerate(list(cache.iterkeys())):
        cache.set(key, damaged[n % len(damaged)])
    assert _step_files(assemblies) == uncached


def test_an_entry_of_other_code_is_never_read(cache_dir, assemblies, uncached, monkeypatch):
    _step_files(assemblies[:2])
    monkeypatch.setattr(step, "code_tag", lambda: "other-code")
    hubs = [(step._key(p, False), p) for p in assemblies[0].parts if p.kind == "hub"]
    assert hubs and step._from_disk(hubs) == hubs  # every one a miss


def test_an_unusable_cache_folder_only_turns_the_cache_off(tmp_path, monkeypatch, assemblies, uncached):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("AIRCRAFTVERSE_CACHE", str(blocker / "cache"))
    monkeypatch.delenv(_cache.NO_CACHE_ENV, raising=False)
    monkeypatch.setattr(_cache, "_OPEN", {})
    assert _cache.shape_cache() is None
    assert _step_files(assemblies[:2]) == uncached[:2]


def test_the_cache_is_bounded(cache_dir):
    assert _cache.shape_cache().size_limit == _cache.SHAPE_CACHE_BYTES


def _worker_step_files(folder: str) -> list[bytes]:
    import os

    os.environ["AIRCRAFTVERSE_CACHE"] = folder
    return [step.step_bytes(a) for a in _assemblies()]


@pytest.mark.slow
def test_processes_writing_at_once_get_the_uncached_bytes(tmp_path, uncached):
    with ProcessPoolExecutor(3, mp_context=mp.get_context("spawn")) as pool:
        results = list(pool.map(_worker_step_files, [str(tmp_path / "shared")] * 3))
    assert all(r == uncached for r in results)
    assert results == [uncached] * 3


def test_build_no_cache_leaves_the_cache_alone(cache_dir, tmp_path, monkeypatch):
    from aircraftverse.cli import main

    monkeypatch.setenv(_cache.NO_CACHE_ENV, "")  # on; and monkeypatch puts back what was there after --no-cache

    assert main(["build", "--n", "2", "--workers", "1", "--out", str(tmp_path / "d"), "--no-cache", "-q",
                 "--artifacts", "tree,step"]) == 0
    assert (tmp_path / "d" / "design_1" / "Geom.stp").is_file()
    assert not (cache_dir / "shapes").exists()


def test_the_code_tag_knows_the_versions_of_opencascade_and_friends():
    versions = _cache.shape_package_versions()
    ocp = [v for v in versions if v.startswith("OCP:")]
    assert ocp and all(not v.endswith("=-") for v in ocp), versions  # OCP ships as cadquery-ocp-novtk & co
    assert any(v.startswith("build123d:build123d=") and not v.endswith("=-") for v in versions)
