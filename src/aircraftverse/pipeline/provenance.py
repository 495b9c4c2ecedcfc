"""Where a dataset was computed: the code version, the exact versions of the packages that shape its bytes, the machine.

Recorded in ``build.json`` (``environment``) and the data card. The chain's arithmetic no longer depends on the
BLAS kernel the CPU selects (issue #25), so the machine is recorded to be able to say so, not because it must
match; the package versions are what a rebuild must match byte for byte (``requirements.lock``).
"""

from __future__ import annotations

import platform
import subprocess
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path

from .. import __version__

#: the distributions whose versions can change the output bytes (the chain's numerics, CAD, meshes, tables)
PACKAGES = ("numpy", "scipy", "numba", "llvmlite", "build123d", "cadquery-ocp-novtk", "cadquery-ocp", "manifold3d",
            "pandas", "pyarrow")


def _git_commit() -> str | None:
    """The commit of the source tree when it is a git checkout with git on PATH (None otherwise)."""
    src = Path(__file__).resolve().parents[3]
    if not (src / ".git").exists():
        return None
    try:
        out = subprocess.run(["git", "-C", str(src), "describe", "--always", "--dirty", "--abbrev=12"],
                             capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _blas() -> str:
    try:
        import threadpoolctl
    except ImportError:
        return "unknown"
    import numpy  # noqa: F401  (loads numpy's OpenBLAS so that threadpoolctl sees it)

    found = sorted({f"{i.get('internal_api')} {i.get('architecture')}" for i in threadpoolctl.threadpool_info()
                    if i.get("user_api") == "blas"})
    return ", ".join(found) or "none"


@dataclass(frozen=True)
class Environment:
    """The software and machine one build ran on."""

    aircraftverse: str
    commit: str | None
    python: str
    packages: dict[str, str] = field(default_factory=dict)  #: distribution → version (those installed)
    machine: str = ""                                       #: ``platform.machine()``, e.g. x86_64
    cpu: str = ""                                           #: the CPU's model name
    blas: str = ""                                          #: BLAS library and kernel, e.g. openblas Haswell

    @classmethod
    def current(cls) -> "Environment":
        """This process's environment."""
        packages = {}
        for name in PACKAGES:
            try:
                packages[name] = metadata.version(name)
            except metadata.PackageNotFoundError:
                continue
        return cls(__version__, _git_commit(), platform.python_version(), packages, platform.machine(), _cpu_model(),
                   _blas())

    def to_dict(self) -> dict:
        """The record as plain JSON data (``build.json``'s ``environment``)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data) -> "Environment | None":
        """The record of ``build.json``; None when it is missing or not of this form (an older build)."""
        if not isinstance(data, dict):
            return None
        try:
            packages = {str(k): str(v) for k, v in dict(data.get("packages") or {}).items()}
            return cls(str(data["aircraftverse"]), None if data.get("commit") is None else str(data["commit"]),
                       str(data["python"]), packages, str(data.get("machine", "")), str(data.get("cpu", "")),
                       str(data.get("blas", "")))
        except (KeyError, TypeError, ValueError):
            return None

    def differences(self, other: "Environment") -> list[str]:
        """What differs from ``other``, one short phrase each (``numpy 2.4.5 -> 2.4.6``, ``cpu A -> B``)."""
        out = []
        for key in ("aircraftverse", "commit", "python"):
            a, b = getattr(other, key), getattr(self, key)
            if a != b:
                out.append(f"{key} {a} -> {b}")
        for name in sorted(set(self.packages) | set(other.packages)):
            a, b = other.packages.get(name, "absent"), self.packages.get(name, "absent")
            if a != b:
                out.append(f"{name} {a} -> {b}")
        for key in ("machine", "cpu", "blas"):
            a, b = getattr(other, key), getattr(self, key)
            if a != b:
                out.append(f"{key} {a!r} -> {b!r}")
        return out

    def summary(self) -> str:
        """One Markdown paragraph for the data card."""
        pk = ", ".join(f"{k} {v}" for k, v in sorted(self.packages.items()))
        commit = f" (commit {self.commit})" if self.commit else ""
        return (f"aircraftverse {self.aircraftverse}{commit}, Python {self.python}; {pk}. Machine: {self.machine}, "
                f"{self.cpu}, BLAS {self.blas}.")


def resume_note(old: Environment | None, new: Environment) -> str | None:
    """The one line a resumed build prints when the dataset's earlier runs had another environment (else None)."""
    if old is None:
        return None
    diff = new.differences(old)
    if not diff:
        return None
    software = [d for d in diff if not d.startswith(("machine ", "cpu ", "blas "))]
    effect = ("designs built before may differ in their bytes from those built now (re-run with the same "
              "versions: requirements.lock)" if software else
              "the results do not depend on the BLAS kernel, so earlier and new designs agree")
    return f"note: this dataset was built in another environment ({'; '.join(diff)}); {effect}"
