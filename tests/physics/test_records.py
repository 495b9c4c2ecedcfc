"""The typed seams of the physics package: one record per result, the kernel's record layout,
the file boundary of the flight record, and the deprecated names kept for callers outside physics."""

from __future__ import annotations

import ast
import inspect
import textwrap
from pathlib import Path

import numpy as np
import pytest

from aircraftverse.physics import _kernels
from aircraftverse.physics.dynamics import Accelerations, FlightState, Linearisation, ModelArrays, dynamics_of
from aircraftverse.physics.sweep import RECORD_POINT_KEYS, TrimPoint

from physref import DESIGNS, SHARED, need


def _unpacks(func, source_name: str) -> list:
    """Target names of every ``(a, b, ...) = source_name`` in the body of a kernel function."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(getattr(func, "py_func", func))))
    out = []
    for node in ast.walk(tree):
        if (isinstance(node, ast.Assign) and isinstance(node.value, ast.Name) and node.value.id == source_name
                and isinstance(node.targets[0], ast.Tuple)):
            out.append(tuple(e.id for e in node.targets[0].elts))
    return out


def test_kernels_unpack_the_records_in_field_order():
    """The kernels unpack ModelArrays and TrimArrays positionally (faster than attribute access in
    numba): every unpacking must list the record's fields in order, each local named as its field."""
    assert _unpacks(_kernels._eval_row, "M") == [ModelArrays._fields]
    for func in (_kernels._fill_z, _kernels._resjac_row, _kernels._lm_kernel):
        assert _unpacks(func, "P") == [_kernels.TrimArrays._fields], func.__name__


def test_one_record_per_result(swri_model):
    dyn = dynamics_of(swri_model)
    b = 3
    args = (np.full((b, dyn.n_controls), 0.5), np.zeros(b), np.zeros(b), np.linspace(0.0, 10.0, b), np.zeros(b))
    acc, lin, state = dyn.accelerations(*args), dyn.linearisation(*args), dyn.state(*args)
    assert isinstance(acc, Accelerations) and isinstance(lin, Linearisation) and isinstance(state, FlightState)
    assert lin.dacc_duc.shape == (b, 6, dyn.n_controls) and lin.dcurrent_duc.shape == (b, dyn.rotors.n, dyn.n_controls)
    assert np.array_equal(acc.acc, lin.acc) and np.array_equal(acc.motor_current_A, lin.motor_current_A)
    assert state.acc == pytest.approx(acc.acc, abs=1e-12)
    assert state.wing_load_N.shape == (b, len(swri_model.wings))
    with pytest.raises(AttributeError, match="NumpyTrimProblem"):
        dyn.use_kernel = False


def test_flight_record_keys_are_the_schema_keys():
    """TrimPoint fields carry their unit; flight.json (aircraftverse.flight/1) keeps its keys."""
    fields = list(TrimPoint.__dataclass_fields__)
    keys = [RECORD_POINT_KEYS.get(f, f) for f in fields]
    assert keys == [
        "speed_m_s", "roll_deg", "pitch_deg", "controls", "acc", "converged", "warnings", "cautions", "omega_rad_s",
        "thrust_n", "motor_current_a", "motor_power_w", "battery_current_a", "wing_load_n", "thrust", "lift", "drag",
        "current", "total_power", "flight_time", "distance", "max_uc", "frac_amp", "frac_pow", "frac_current",
    ]


def test_model_imports_nothing_of_namelist():
    from aircraftverse.physics import model

    tree = ast.parse(inspect.getsource(model))
    modules = {n.module or n.names[0].name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    # _linalg, _libm: the package's fixed-order arithmetic and C-library functions, below every stage
    # (tests/test_layers.py)
    assert modules <= {"__future__", "dataclasses", "typing", "constants", "_linalg", "_libm"}, modules


def test_per3_search_knows_no_shared_folder(monkeypatch, tmp_path):
    from aircraftverse.physics.namelist import find_per3_file

    monkeypatch.delenv("AIRCRAFTVERSE_PER3_DIR", raising=False)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "PER3_X.dat").write_text("x")
    assert find_per3_file("a/b/PER3_X.dat") is None
    assert find_per3_file("a/b/PER3_X.dat", search_dirs=[tmp_path / "tables"]) == tmp_path / "tables" / "PER3_X.dat"
    monkeypatch.setenv("AIRCRAFTVERSE_PER3_DIR", str(tmp_path / "tables"))
    assert find_per3_file("PER3_X.dat") == tmp_path / "tables" / "PER3_X.dat"
    if (SHARED / "data" / "apc_per3" / "PER3_10x10.dat").is_file():
        # from the repository root, ../shared/data/apc_per3 has it: library code does not look there
        monkeypatch.delenv("AIRCRAFTVERSE_PER3_DIR")
        monkeypatch.chdir(Path(__file__).resolve().parents[2])
        assert find_per3_file("PER3_10x10.dat") is None


def test_design_model_takes_read_reference_values():
    """design_model (the file-reading edge, pipeline.reference) = read the files + model_from_netlist on the
    values read."""
    from aircraftverse.catalog import Catalog
    from aircraftverse.design.load import read_netlist
    from aircraftverse.physics import model_from_netlist
    from aircraftverse.pipeline.reference import design_model, read_reference

    folder = need(DESIGNS / "design_1")
    cat = Catalog.load()
    ref = read_reference(folder)
    assert ref.mass_kg == pytest.approx(3.4330805367769828) and ref.interferences == 2 and ref.trims.shape == (51, 12)
    a = design_model(folder, catalog=cat, fit_reference_drag=True)
    b = model_from_netlist(read_netlist(folder), cat, reference=ref, fit_reference_drag=True, source=str(folder))
    assert a.interferences == b.interferences == 2
    assert np.array_equal(a.model.drag_areas_m2, b.model.drag_areas_m2) and a.model.mass_kg == ref.mass_kg
    plain = model_from_netlist(read_netlist(folder), cat)
    assert plain.interferences is None and plain.model.mass_kg != ref.mass_kg


@pytest.mark.slow  # left out of make test-fast (under 2 minutes); make test runs it
def test_the_sweep_function_survives_an_import_of_its_submodule():
    """``from aircraftverse.physics import sweep`` runs the sweep even when the submodule was imported first
    (the import system then binds the module under that name; the physics stage failed on every design)."""
    import subprocess
    import sys

    code = ("import aircraftverse.physics.sweep as m\nfrom aircraftverse.physics.sweep import TrimPoint\n"
            "from aircraftverse.physics import sweep\n"
            "assert callable(sweep) and callable(m.sweep)\n"
            "from aircraftverse.catalog import Catalog\nfrom aircraftverse.design import Generator\n"
            "from aircraftverse.pipeline import EvaluateOptions, evaluate\n"
            "cat = Catalog.load()\n"
            "rec = evaluate(Generator(catalog=cat).design(7, 4), cat, EvaluateOptions(points=100, turns=False,"
            " artifacts=('output.json',)), k=4, seed=7)\n"
            "assert rec.is_ok, rec.error\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
