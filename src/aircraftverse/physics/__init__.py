"""Flight dynamics: an open re-implementation of the SwRI FDM used for the AircraftVerse labels.

Units are SI inside (m, kg, s, N, W, A, V, rad, rad/s); the SwRI namelist (mm, kg·mm², degrees) and
the CAD frame (mm, z down) are converted at the boundary. Read in this order:

* :mod:`.constants` — g = 9.80, ρ, table scales, ESC efficiency, tolerances (:class:`FDMSettings`);
* :mod:`.model` — :class:`AircraftModel` and its parts (frozen data);
* :mod:`.namelist` — SwRI ``&aircraft_data`` input files → model;
* :mod:`.designs` — AircraftVerse designs (geometry + catalog) → model;
* :mod:`.propulsion`, :mod:`.aero`, :mod:`.dynamics` — the physics (vectorised; accelerations,
  linearisation and full state, each its own function and record);
* :mod:`._kernels` — the compiled (numba) kernels of the dynamics and of the fast solver's inner loop;
* :mod:`.trim` — the trim solvers (fast Levenberg–Marquardt with its rounds, reference Nelder–Mead);
* :mod:`.oracle` — numpy counterparts of the compiled kernels (the tests' oracle; not used in production);
* :mod:`.family` — the range of a quantity over all valid trims at one speed (over-actuated designs);
* :mod:`.screen` — the low-fidelity trim screen over the same model (static hover, balance and trim LPs, trim
  roots; a few ms), on :mod:`.lp` (its small simplex), :mod:`.rotor_tables` (each rotor's thrust and current
  over inflow and throttle) and :mod:`.roots` (trims with the tabulated torque); the surrogates' features;
* :mod:`.sweep` — speed sweeps → ``trims.npy``, ``output.json``, the JSON record;
* :mod:`.outputs` — the ``output.json`` keys and ``trims.npy`` columns with their units (described once);
* :mod:`.swri_output` — reader of the original program's printed output (validation).

Example
-------
>>> from aircraftverse.physics import model_from_namelist_file, sweep   # doctest: +SKIP
>>> model = model_from_namelist_file("fdm_input_8prop.inp")            # doctest: +SKIP
>>> report = sweep(model, turns=True)                               # doctest: +SKIP
>>> report.output_json()["Hover_Time"]                              # doctest: +SKIP
731.93...
"""

import importlib

#: where each public name lives; the submodules load on first use, so that reading a small one (the
#: ``output.json`` description in :mod:`.outputs`, the constants) does not load the compiled kernels
_EXPORTS = {
    "constants": ("DEFAULT_SETTINGS", "FAST_SOLVER", "FastSolverSettings", "FDMSettings"),
    "designs": ("DesignModel", "ReferenceValues", "fit_drag_areas", "model_from_assembly", "model_from_netlist"),
    "dynamics": ("Accelerations", "Dynamics", "FlightState", "Linearisation", "dynamics_of"),
    "family": ("TrimRange", "trim_range", "trim_ranges"),
    "model": ("AircraftModel", "Battery", "Motor", "Propeller", "Wing", "inertia_tensor", "wing_induced_drag_factor"),
    "namelist": ("model_from_namelist", "model_from_namelist_file", "parse_namelist"),
    "outputs": ("OUTPUT_KEYS", "OUTPUT_UNITS", "TRIMS_COLUMNS", "TRIMS_UNITS"),
    "screen": ("Screen", "estimated_model", "screen"),
    "sweep": ("FlightReport", "TrimPass", "TrimPoint", "sweep"),
    "swri_output": ("read_fdm_output",),
    "trim": ("TrimProblem", "TrimSolution", "fast_pass", "solve_pass"),
}
_HOME = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_HOME)


def __getattr__(name: str):
    if name in _HOME:
        value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_HOME))
