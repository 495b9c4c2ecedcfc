"""The import-layer contract: a stage imports only the stages below it (and never the CLI).

catalog < design < geometry < physics < pipeline < learn < optimize, viewer < cli; the shared
helpers ``errors``, ``_io`` and ``_cache`` sit below everything. Checked on the source (every ``import`` and
``from ... import`` statement, also those inside functions), so a lazy import counts too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "aircraftverse"
LAYERS = {"errors": 0, "_io": 0, "_cache": 0, "_progress": 0, "_linalg": 0, "catalog": 1, "design": 2, "geometry": 3,
          "physics": 4, "pipeline": 5, "learn": 6, "optimize": 7, "viewer": 7, "cli": 8}
TOP = {"__init__", "__main__"}


def _package(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "aircraftverse":
        return None
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path, src: Path):
    own = ".".join(("aircraftverse", *path.relative_to(src).with_suffix("").parts))
    if path.name == "__init__.py":
        own = own.rsplit(".", 1)[0]
    base = own.split(".")
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base[: len(base) - node.level + (1 if path.name == "__init__.py" else 0)]
                module = ".".join(anchor + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            yield node.lineno, module


def _violations(src: Path = SRC):
    out = []
    for path in sorted(src.rglob("*.py")):
        rel = path.relative_to(src)
        pkg = rel.parts[0].removesuffix(".py") if len(rel.parts) > 1 or rel.stem not in TOP else rel.stem
        if pkg in TOP or pkg not in LAYERS:
            continue
        for line, module in _imports(path, src):
            target = _package(module)
            if target is None or target in TOP or target == pkg or target not in LAYERS:
                continue
            if LAYERS[target] > LAYERS[pkg] or (target == "cli" and pkg != "cli"):
                out.append(f"{rel}:{line}: {pkg} imports {module}")
    return out


def test_no_stage_imports_a_higher_one():
    assert _violations() == []


def test_every_package_has_a_layer():
    packages = {p.name for p in SRC.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
    assert packages <= set(LAYERS), packages - set(LAYERS)


@pytest.mark.parametrize("pkg", ["design", "geometry", "physics"])
def test_the_contract_would_catch_an_upward_import(pkg, tmp_path):
    import shutil

    copy = tmp_path / "aircraftverse"
    shutil.copytree(SRC, copy, ignore=shutil.ignore_patterns("__pycache__", "data", "predictors"))
    (copy / pkg / "_probe.py").write_text("def f():\n    from ..cli import main\n", encoding="utf-8")
    assert any("_probe" in v for v in _violations(copy))


#: private modules imported across packages (the LP and trim-root kernels that reached into physics' numba kernels
#: from learn moved into physics with the screen, issue #28); nothing may be added to this list
KNOWN_PRIVATE_IMPORTS: dict = {}
#: the flight-dynamics modules that solve something (a trim, a motor operating point, a wing load, an LP): only
#: physics itself imports them; the other packages use the analyses (sweep, screen, family) and the records
PHYSICS_SOLVERS = ("aero", "dynamics", "lp", "propulsion", "roots", "rotor_tables", "trim", "oracle")


def _private_imports(src: Path = SRC):
    """``path: module`` for each import of another package's private module (a ``_name`` below its top)."""
    out = []
    for path in sorted(src.rglob("*.py")):
        rel = path.relative_to(src)
        pkg = rel.parts[0].removesuffix(".py") if len(rel.parts) > 1 or rel.stem not in TOP else rel.stem
        for _line, module in _imports(path, src):
            parts = module.split(".")
            if parts[0] != "aircraftverse" or len(parts) < 3 or parts[1] == pkg:
                continue
            if any(p.startswith("_") for p in parts[2:]) and KNOWN_PRIVATE_IMPORTS.get(rel.as_posix()) != module:
                out.append(f"{rel.as_posix()}: {module}")
    return out


def test_no_private_module_is_imported_across_packages(tmp_path):
    assert _private_imports() == []
    import shutil

    copy = tmp_path / "aircraftverse"
    shutil.copytree(SRC, copy, ignore=shutil.ignore_patterns("__pycache__", "data", "predictors"))
    (copy / "viewer" / "probe.py").write_text("from ..pipeline.build import _state\nfrom ..pipeline._x import y\n",
                                              encoding="utf-8")
    assert _private_imports(copy) == ["viewer/probe.py: aircraftverse.pipeline._x"]


def _solver_imports(src: Path = SRC):
    """``path: module`` for each import of a physics solver module from outside physics."""
    out = []
    for path in sorted(src.rglob("*.py")):
        rel = path.relative_to(src)
        if rel.parts[0] == "physics":
            continue
        for _line, module in _imports(path, src):
            parts = module.split(".")
            if parts[:2] == ["aircraftverse", "physics"] and len(parts) > 2 and parts[2] in PHYSICS_SOLVERS:
                out.append(f"{rel.as_posix()}: {module}")
    return out


def test_only_physics_solves_flight_dynamics():
    """No module outside physics imports the trim, motor, wing-load or LP solvers (the features read the physics
    screen's results instead of solving again)."""
    assert _solver_imports() == []


def test_the_solver_rule_would_catch_a_copy(tmp_path):
    import shutil

    copy = tmp_path / "aircraftverse"
    shutil.copytree(SRC, copy, ignore=shutil.ignore_patterns("__pycache__", "data", "predictors"))
    (copy / "learn" / "_probe.py").write_text("def f():\n    from ..physics.lp import margin_lp\n", encoding="utf-8")
    assert any("_probe" in v for v in _solver_imports(copy))
