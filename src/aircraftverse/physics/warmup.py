"""Compile the flight-dynamics kernels before the first design: two processes at once, once per machine.

numba compiles a kernel on its first call and keeps the machine code on disk (``cache=True``); with an
empty cache a build's first design waits for all of it (about 50 s here). :func:`compile_kernels` does
that work ahead, split in two halves that compile at the same time in two processes (the solver's
Levenberg–Marquardt side; the canonical chain, the projection and the screen's LPs and roots), then
records a stamp so that later builds know without compiling anything. Both halves call the kernels
through the same wrappers that production code calls, with arrays of the same types, so what they
compile is what a design's physics loads (tests/physics/test_warmup.py checks that evaluating designs
afterwards compiles nothing).

``make setup`` runs it (``aircraftverse compile``); :func:`aircraftverse.pipeline.build.build` runs it
before its first design when the stamp is missing or stale.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from pathlib import Path

from . import _kernels

__all__ = ["compile_kernels", "kernels_compiled", "stamp_path"]

#: the generator draws (seed, k) the solver half sweeps: a hovering 4-rotor design with turns, a winged one,
#: a design that does not trim (its rounds run their longest)
_SWEPT_DRAWS = ((0, 175), (0, 56), (0, 1))
#: the generator seed whose draws the canonical half screens (until one solves for trim roots)
_SCREEN_SEED = 3
_KERNEL_SOURCES = ("_kernels.py", "_canonical.py", "lp.py", "roots.py")
_STAMP_NAME = "aircraftverse-kernels.json"


def _fingerprint() -> dict:
    """What the compiled code depends on: numba and the CPU, and the kernels' sources as numba sees them."""
    import llvmlite.binding as llvm
    import numba

    here = Path(__file__).resolve().parent
    sources = {}
    for name in _KERNEL_SOURCES:
        st = (here / name).stat()
        # numba re-uses its cache while a source file's mtime and size are unchanged; so does the stamp
        sources[name] = [st.st_mtime_ns, st.st_size]
    return {"numba": numba.__version__, "cpu": llvm.get_host_cpu_name(),
            "features": hashlib.sha256(llvm.get_host_cpu_features().flatten().encode()).hexdigest()[:16],
            "cache_dir": os.environ.get("NUMBA_CACHE_DIR", ""), "sources": sources}


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK)


def stamp_path() -> Path | None:
    """Where the stamp of compiled kernels lives: next to numba's cache of the kernels (``NUMBA_CACHE_DIR``,
    else the package's ``__pycache__``); for a package installed read-only, where numba caches in the user's
    folder, under this project's cache folder. None when ``NUMBA_CACHE_DIR`` cannot be written (numba cannot
    cache there either: every process compiles, as without the stamp)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if base:
        return Path(base) / _STAMP_NAME if _writable(Path(base)) else None
    here = Path(__file__).resolve().parent
    if _writable(here / "__pycache__"):
        return here / "__pycache__" / _STAMP_NAME
    from .._cache import cache_folder

    folder = cache_folder() / "kernels"
    digest = hashlib.sha256(str(here).encode()).hexdigest()[:16]
    return folder / f"{digest}-{_STAMP_NAME}" if _writable(folder) else None


def kernels_compiled() -> bool:
    """Whether :func:`compile_kernels` ran on this machine for these kernel sources (False without numba)."""
    if not _kernels.AVAILABLE:
        return False
    path = stamp_path()
    if path is None or not path.is_file():
        return False
    try:
        return json.loads(path.read_text(encoding="utf-8")) == _fingerprint()
    except (OSError, ValueError):
        return False


def _models(draws):
    """The estimated models (:func:`.screen.estimated_model`) of generator draws ``(seed, k)``, those that fly."""
    from ..catalog import Catalog
    from ..design.compile import compile_netlist
    from ..design.generator import DEFAULT_CONFIG, Generator
    from ..geometry.placement import place
    from .screen import estimated_model

    catalog = Catalog.load()
    gen = Generator(DEFAULT_CONFIG, catalog)
    for seed, k in draws:
        netlist = compile_netlist(gen.design(seed, k), catalog)
        model = estimated_model(place(netlist, catalog), netlist, catalog)
        if model is not None:
            yield model


def _solver_half() -> None:
    """Sweep a few built-in designs with turns, as the physics stage does: compiles the solver's kernels."""
    from .sweep import sweep

    for model in _models(_SWEPT_DRAWS):
        sweep(model, turns=True)


def _canonical_half() -> None:
    """The canonical chain, the projection and the screen's LPs and roots, called as production calls
    them (compiled while the other half compiles the solver's kernels)."""
    import numpy as np

    from . import _canonical
    from .screen import screen
    from .roots import _solve_rows
    from .trim import TrimProblem

    model = next(_models(_SWEPT_DRAWS))
    for radius in (None, 300.0):
        p = TrimProblem(model, radius_m=radius)
        speeds = np.array([0.0, 5.0])
        y0 = p.start(2, 0.5, p.theta_hover_rad)
        p.project(y0, speeds)
        conv = np.ones(2, dtype=bool)
        root = p.start(1, 0.5, p.theta_hover_rad)[0]
        _canonical.canonical_chain(p.dyn.kernel_arrays, p.arrays, p.solver, y0, conv, conv, None, root, speeds,
                                   p.yaw_rate(speeds))
    # the screen solves for trim roots only near a trim: screen designs until one of them did
    for model in _models((_SCREEN_SEED, k) for k in range(1, 61)):
        screen(model)
        if _solve_rows.signatures:
            break


def _serialise_cache_saves(lock_path: str) -> None:
    """Make numba's cache saves in this process take an exclusive lock on ``lock_path`` first.

    numba saves an entry by reading the function's index, adding the new signature and writing the index
    before the data, without a lock: two processes saving two signatures of one function at once (``_solve``
    has two) could both pick data file 1, and the index would then name the other signature's code."""
    import fcntl

    from numba.core import caching

    save = caching.IndexDataCacheFile.save
    if getattr(save, "_aircraftverse_locked", False):
        return

    def locked_save(self, key, data):
        with open(lock_path, "a") as handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            try:
                return save(self, key, data)
            finally:
                fcntl.flock(handle, fcntl.LOCK_UN)

    locked_save._aircraftverse_locked = True
    caching.IndexDataCacheFile.save = locked_save


#: the two halves of the work, compiled at the same time
_HALVES = (_solver_half, _canonical_half)


def _run_half(half, lock_path: str) -> None:
    _serialise_cache_saves(lock_path)
    half()


def compile_kernels(*, processes: int = 2, quiet: bool = True) -> float:
    """Compile (or load) every flight-dynamics kernel a design needs and write the stamp; returns seconds.

    ``processes`` 2 compiles the two halves at the same time in two spawned processes (1: here, one after
    the other). Unless ``quiet``, one progress line on stderr (a bar on a terminal).
    """
    if not _kernels.AVAILABLE:
        return 0.0
    from .._progress import ProgressBar

    desc = "compiling the flight-dynamics kernels (once per machine)"
    if not quiet and not sys.stderr.isatty():
        print(f"{desc} ...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    with ProgressBar(len(_HALVES), "half", quiet=quiet, desc=desc) as bar:
        if processes > 1:
            import multiprocessing as mp
            import tempfile
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with tempfile.TemporaryDirectory(prefix="aircraftverse-compile-") as tmp, \
                    ProcessPoolExecutor(len(_HALVES), mp_context=mp.get_context("spawn")) as pool:
                lock = os.path.join(tmp, "numba-cache.lock")  # the two halves save to numba's cache in turn
                futures = [pool.submit(_run_half, half, lock) for half in _HALVES]
                for fut in as_completed(futures):
                    fut.result()
                    bar.update(1)
        else:
            for half in _HALVES:
                half()
                bar.update(1)
    path = stamp_path()
    if path is not None:
        from .._io import write_atomic

        write_atomic(path, json.dumps(_fingerprint(), indent=1))
    return time.perf_counter() - t0
