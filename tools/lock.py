"""The lock of exact package versions (``requirements.lock``) that ``make setup`` installs with.

The output hashes (``tests/data/output_hashes.json``) hold for one set of versions: numpy, scipy, numba, OpenCascade
and manifold3d all shape the bytes. ``make setup`` installs with ``-c requirements.lock`` so that a fresh clone
gets those versions; on another Python minor version than the lock was made with, it installs without the lock
and says so (the pinned wheels may not exist there).

Usage::

    python tools/lock.py constraints     # prints "-c requirements.lock" (or nothing, with a note on stderr)
    python tools/lock.py write           # writes requirements.lock from this environment's `pip freeze`

Upgrading (docs/pipeline.md, "Upgrading the lock"): ``make lock`` resolves the newest versions in a scratch
environment and writes the lock; then ``make test``; if the recorded hashes fail, the new versions changed
output bytes: re-record them (``AIRCRAFTVERSE_WRITE_HASHES=1``) in the same commit and say so.
"""

from __future__ import annotations

import platform
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"
HEADER = "# python "
_LINE = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([A-Za-z0-9.+!_-]+)$")


def lock_text(freeze: str, python: str) -> str:
    """The lock file's text from ``pip freeze --exclude-editable`` output (sorted, torch without its local tag)."""
    pins = {}
    for raw in freeze.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        m = _LINE.match(line)
        if not m:
            raise ValueError(f"pip freeze gave a line that is not NAME==VERSION: {line!r}")
        name, version = m.groups()
        if name.lower() == "aircraftverse":
            continue
        if name.lower() == "torch":
            version = version.split("+", 1)[0]  # the CPU wheel's +cpu: ==2.13.0 matches it
        pins[name.lower()] = f"{name}=={version}"
    body = "\n".join(pins[k] for k in sorted(pins))
    note = "# exact versions for `make setup` (pip -c); regenerate with `make lock`, see tools/lock.py"
    return f"{HEADER}{python}\n{note}\n{body}\n"


def read_lock(path: Path = LOCK) -> tuple[str, dict[str, str]]:
    """(python major.minor, {normalised name: version}) of a lock file."""
    python, pins = "", {}
    for n, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        line = raw.strip()
        if line.startswith(HEADER):
            python = line[len(HEADER):].strip()
        elif line and not line.startswith("#"):
            m = _LINE.match(line)
            if not m:
                raise ValueError(f"{path}:{n}: expected NAME==VERSION, got {line!r}")
            pins[re.sub(r"[-_.]+", "-", m.group(1).lower())] = m.group(2)
    if not python:
        raise ValueError(f"{path}: no '{HEADER}X.Y' line")
    return python, pins


def constraint_args(python: str | None = None, path: Path = LOCK) -> str:
    """``-c LOCK`` when this Python is the lock's minor version, else "" (with a note on stderr)."""
    python = python or ".".join(platform.python_version_tuple()[:2])
    if not path.is_file():
        print(f"note: {path.name} is missing; installing the newest versions", file=sys.stderr)
        return ""
    locked, _ = read_lock(path)
    if locked != python:
        print(f"note: {path.name} was made for Python {locked}, this is {python}: installing without it "
              "(the output hashes may then differ)", file=sys.stderr)
        return ""
    return f"-c {path}"


def main(argv: list[str]) -> int:
    if argv == ["constraints"]:
        print(constraint_args())
        return 0
    if argv == ["write"]:
        freeze = subprocess.run([sys.executable, "-m", "pip", "freeze", "--exclude-editable"], check=True,
                                capture_output=True, text=True).stdout
        LOCK.write_text(lock_text(freeze, ".".join(platform.python_version_tuple()[:2])), encoding="utf-8")
        print(f"wrote {LOCK.name}: {len(read_lock()[1])} packages")
        return 0
    print("usage: python tools/lock.py constraints|write", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
