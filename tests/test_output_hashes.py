"""Byte-identity of the pipeline's outputs: sha256 of every file, against hashes recorded earlier.

This is the proof that a refactoring changed no output (issue #12, "Typed seams"). Three groups:

* ``generated``: generated designs ``Generator().design(seed=0, k)``, k = 1…50, evaluated as a
  dataset build does (:func:`aircraftverse.pipeline.evaluate.evaluate`, all eight files,
  1000 points, the two turning passes on) — every file hashed, ``Geom.stp`` included (its bytes
  are canonical already: :func:`aircraftverse.pipeline.stages.step_bytes` fixes the header time
  stamp and renumbers the assembly usages, so they are the same run to run and process to
  process);
* ``generated_flight``: 40 more generated designs of seed 0 (k in 56…226, those that trim at
  least one speed: most generated designs do not fly, so the first group trims only 7) with
  only the two physics files, ``trims.npy`` and ``output.json`` (turns on);
* ``reference``: the seven AircraftVerse reference designs of ``../shared`` (their
  ``design_tree.json``) evaluated the same way (skipped when ``../shared`` is absent);
* ``fly``: the ``aircraftverse fly`` path on those reference folders
  (:func:`aircraftverse.pipeline.reference.design_model`, the reference ``Mass`` and interferences;
  once with the geometry stage's drag model and once with the drag areas fitted to the reference
  ``trims.npy``, as ``benchmarks/bench_fdm.py`` does) and on the SwRI example namelist: the
  hashes of ``trims.npy``, ``output.json`` and the flight record (``flight.json`` without its
  ``timings_s``, which are wall-clock times). Skipped when ``../shared`` is absent.

Regenerate the recorded hashes (only when an output is *meant* to change) with
``AIRCRAFTVERSE_WRITE_HASHES=1 python -m pytest tests/test_output_hashes.py``.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import pytest

from aircraftverse._io import npy_bytes
from refdata import REFERENCE, REFERENCE_DESIGNS, SHARED, require_shared

pytestmark = pytest.mark.slow  # evaluates about 100 designs (left out by make test-fast)

pytest.importorskip("build123d")  # the geometry stage (STEP, STL) needs the cad extra
pytest.importorskip("numba")      # every machine takes the compiled path (the two paths agree only to rounding)

HASHES = Path(__file__).resolve().parent / "data" / "output_hashes.json"
WRITE = bool(os.environ.get("AIRCRAFTVERSE_WRITE_HASHES"))
SEED = 0
GENERATED_K = tuple(range(1, 51))
#: generated designs of seed 0 beyond k = 50 that trim (found once by a scan of k = 51…300)
FLIGHT_K = (56, 57, 62, 64, 71, 79, 81, 82, 83, 86, 90, 104, 109, 119, 123, 125, 126, 129, 133, 135, 142, 145, 155,
            162, 163, 169, 170, 173, 175, 177, 180, 185, 186, 192, 196, 197, 199, 207, 212, 214)
POINTS = 1000
SWRI_INP = SHARED / "reference" / "swri_fdm_example" / "fdm_input_8prop.inp"


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@pytest.fixture(scope="module")
def catalog():
    from aircraftverse.catalog import Catalog

    return Catalog.load()


def _options():
    from aircraftverse.pipeline import EvaluateOptions
    from aircraftverse.pipeline.record import DESIGN_FILES

    return EvaluateOptions(points=POINTS, turns=True, artifacts=DESIGN_FILES)


def _file_hashes(rec) -> dict:
    return {"status": str(rec.status), **{name: _sha(data) for name, data in sorted(rec.files.items())}}


def _report_hashes(report) -> dict:
    record = report.record()
    record.pop("timings_s")
    return {
        "trims.npy": _sha(npy_bytes(report.trims_array())),
        "output.json": _sha(json.dumps(report.output_json(), indent=1).encode()),
        "flight.json": _sha(json.dumps(record, indent=1, allow_nan=False).encode()),
    }


def _check(group: str, current: dict) -> None:
    """Compare (or, with AIRCRAFTVERSE_WRITE_HASHES, record) one group of hashes."""
    stored = json.loads(HASHES.read_text()) if HASHES.is_file() else {}
    if WRITE:
        stored[group] = current
        HASHES.parent.mkdir(parents=True, exist_ok=True)
        HASHES.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
        return
    assert group in stored, f"{HASHES} has no {group!r} hashes; record them with AIRCRAFTVERSE_WRITE_HASHES=1"
    expected = stored[group]
    assert sorted(current) == sorted(expected), f"{group}: other cases than recorded"
    bad = [f"{case}/{name}: {current[case].get(name)} != recorded {h}"
           for case in sorted(expected) for name, h in sorted(expected[case].items()) if current[case].get(name) != h]
    bad += [f"{case}/{name}: not recorded" for case in sorted(current) for name in current[case]
            if name not in expected[case]]
    assert not bad, f"{group}: {len(bad)} output(s) differ from the recorded bytes:\n" + "\n".join(bad)


def _generated_hashes(catalog, ks, options) -> dict:
    """The file hashes of the generated designs ``ks`` of SEED evaluated with ``options``."""
    from aircraftverse.design import Generator
    from aircraftverse.pipeline import evaluate

    gen = Generator(catalog=catalog)
    return {f"seed{SEED}_k{k}": _file_hashes(evaluate(gen.design(SEED, k), catalog, options, k=k, seed=SEED))
            for k in ks}


def test_generated_designs_give_the_recorded_files(catalog):
    _check("generated", _generated_hashes(catalog, GENERATED_K, _options()))


def test_generated_flights_give_the_recorded_files(catalog):
    from aircraftverse.pipeline import EvaluateOptions

    options = EvaluateOptions(points=POINTS, turns=True, artifacts=("trims.npy", "output.json"))
    _check("generated_flight", _generated_hashes(catalog, FLIGHT_K, options))


def test_reference_designs_give_the_recorded_files(catalog):
    from aircraftverse.design.load import read_tree
    from aircraftverse.pipeline import evaluate

    require_shared(REFERENCE)
    options = _options()
    current = {}
    for k, name in enumerate(REFERENCE_DESIGNS, start=1):
        tree = read_tree(require_shared(REFERENCE / name / "design_tree.json"))
        current[name] = _file_hashes(evaluate(tree, catalog, options, k=k, seed=SEED))
    _check("reference", current)


def test_fly_path_gives_the_recorded_flight_files(catalog):
    from aircraftverse.physics import model_from_namelist_file, sweep
    from aircraftverse.pipeline.reference import design_model

    require_shared(REFERENCE)
    current = {}
    for name in REFERENCE_DESIGNS:
        folder = require_shared(REFERENCE / name)
        for fit in (False, True):
            dm = design_model(folder, catalog=catalog, count_interferences=True, fit_reference_drag=fit)
            report = sweep(dm.model, turns=True, interferences=int(dm.interferences or 0))
            current[f"{name}{'_fitted_drag' if fit else ''}"] = _report_hashes(report)
    model = model_from_namelist_file(require_shared(SWRI_INP))
    current["swri_8prop"] = _report_hashes(sweep(model, turns=True))
    _check("fly", current)
