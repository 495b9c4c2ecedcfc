"""The user's cache folder and the per-machine cache of part shapes that builds share (``diskcache``).

:func:`cache_folder` is where everything cached of this project lives: ``$AIRCRAFTVERSE_CACHE``, else
``$XDG_CACHE_HOME/aircraftverse``, else ``~/.cache/aircraftverse``; never inside a dataset folder.

:func:`shape_cache` is a :class:`diskcache.Cache` under it (``shapes/``): what a part's shape costs to make
(a solid's ``Geom.stp`` entities) kept across processes and builds, so that a small build does not pay for
every hub and fuselage again. It is safe with many workers and builds writing at once (SQLite
transactions), bounded (:data:`SHAPE_CACHE_BYTES`, the least recently stored entries go first), and off
with ``AIRCRAFTVERSE_NO_CACHE=1`` (``build --no-cache``). Keys carry :func:`code_tag`: the geometry code
and the versions of what computes a shape (OCP's distribution included), so that an entry is only ever
read by the code that wrote it, and a cached value is exactly the one computed now (the output bytes never
depend on the cache). A busy database (``timeout`` 2 s) is a miss.
"""

from __future__ import annotations

import hashlib
import logging
import os
from functools import lru_cache
from pathlib import Path

__all__ = ["NO_CACHE_ENV", "SHAPE_CACHE_BYTES", "cache_folder", "code_tag", "shape_cache", "shape_package_versions"]

logger = logging.getLogger(__name__)
logger.addHandler(logging.NullHandler())

#: the environment variable that turns the shape cache off (any value but "" and "0")
NO_CACHE_ENV = "AIRCRAFTVERSE_NO_CACHE"
#: the shape cache's bound on disk [bytes]; a full 27,714-design build stores ~100 MB
SHAPE_CACHE_BYTES = 512 * 2**20
#: the modules a cached shape depends on, and the distributions that may provide each (the first installed counts)
_SHAPE_MODULES = {"OCP": ("cadquery-ocp-novtk", "cadquery-ocp", "ocp"), "build123d": ("build123d",),
                  "numpy": ("numpy",), "manifold3d": ("manifold3d",)}


def cache_folder() -> Path:
    """The user's cache folder of this project: ``$AIRCRAFTVERSE_CACHE``, else ``$XDG_CACHE_HOME/aircraftverse``,
    else ``~/.cache/aircraftverse``. Caches of what is read from a dataset live here, never in the dataset
    folder itself (it may be read-only, and it is the user's)."""
    base = os.environ.get("AIRCRAFTVERSE_CACHE")
    if base:
        return Path(base)
    return Path(os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")) / "aircraftverse"


@lru_cache(maxsize=1)
def code_tag() -> str:
    """A digest of the geometry code and of the versions of the packages that compute shapes."""
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted([*(here / "geometry").glob("*.py"), here / "_libm.py", here / "_linalg.py"]):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    for entry in shape_package_versions():
        h.update(entry.encode() + b"\0")
    return h.hexdigest()[:16]


def shape_package_versions() -> list[str]:
    """``module:distribution=version`` of each module shapes are computed with (``-``: not installed)."""
    from importlib import metadata

    out = []
    for module, dists in _SHAPE_MODULES.items():
        for dist in dists:
            try:
                out.append(f"{module}:{dist}={metadata.version(dist)}")
                break
            except metadata.PackageNotFoundError:
                continue
        else:
            out.append(f"{module}:-=-")
    return out


_OPEN: dict = {}


def shape_cache():
    """The shape cache of this process (a :class:`diskcache.Cache`), or None when it is off or cannot be opened."""
    if os.environ.get(NO_CACHE_ENV, "") not in ("", "0"):
        return None
    folder = cache_folder() / "shapes"
    key = (str(folder), os.getpid())  # one connection per process (workers are spawned, never forked with it)
    if key not in _OPEN:
        try:
            import diskcache

            _OPEN[key] = diskcache.Cache(str(folder), size_limit=SHAPE_CACHE_BYTES, timeout=2)
        except Exception as err:  # noqa: BLE001 - no diskcache, an unwritable folder, a damaged database
            logger.warning("the shape cache under %s is not used: %s", folder, err)
            _OPEN[key] = None
    return _OPEN[key]
