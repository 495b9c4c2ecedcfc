"""Flight dynamics: an open re-implementation of the SwRI FDM used for the AircraftVerse labels.

Units are SI inside (m, kg, s, N, W, A, V, rad, rad/s); the SwRI namelist (mm, kg·mm², degrees) and
the CAD frame (mm, z down) are converted at the boundary. Read in this order:

* :mod:`.constants` — g = 9.80, ρ, table scales, ESC efficiency, tolerances (:class:`FDMSettings`);
* :mod:`.model` — :class:`AircraftModel` and its parts (frozen data);
* :mod:`.namelist` — SwRI ``&aircraft_data`` input files → model;
* :mod:`.designs` — AircraftVerse designs (geometry + catalog) → model;
* :mod:`.propulsion`, :mod:`.aero`, :mod:`.dynamics` — the physics (vectorised);
* :mod:`.trim` — the trim solvers (fast batched Levenberg–Marquardt, reference Nelder–Mead);
* :mod:`.family` — the range of a quantity over all valid trims at one speed (over-actuated designs);
* :mod:`.sweep` — speed sweeps → ``trims.npy``, ``output.json``, the JSON record;
* :mod:`.swri_output` — reader of the original program's printed output (validation).

Example
-------
>>> from aircraftverse.physics import AircraftModel, sweep          # doctest: +SKIP
>>> model = AircraftModel.from_namelist("fdm_input_8prop.inp")      # doctest: +SKIP
>>> report = sweep(model, turns=True)                               # doctest: +SKIP
>>> report.output_json()["Hover_Time"]                              # doctest: +SKIP
731.93...
"""

from .constants import DEFAULT_SETTINGS, FDMSettings
from .designs import fit_drag_areas, model_from_assembly, model_from_design
from .dynamics import Dynamics, dynamics_of
from .family import TrimRange, trim_range, trim_ranges
from .model import AircraftModel, Battery, Motor, Propeller, Wing, inertia_tensor, wing_induced_drag_factor
from .namelist import model_from_namelist, model_from_namelist_file, parse_namelist
from .sweep import OUTPUT_KEYS, TRIMS_COLUMNS, FlightReport, TrimPass, TrimPoint, sweep
from .swri_output import read_fdm_output
from .trim import TrimProblem, TrimSolution, solve_pass

__all__ = [
    "AircraftModel", "Battery", "DEFAULT_SETTINGS", "Dynamics", "FDMSettings", "FlightReport", "Motor",
    "OUTPUT_KEYS", "Propeller", "TRIMS_COLUMNS", "TrimPass", "TrimPoint", "TrimProblem", "TrimRange", "TrimSolution", "Wing",
    "dynamics_of", "fit_drag_areas", "inertia_tensor", "model_from_assembly",
    "model_from_design", "model_from_namelist", "model_from_namelist_file", "parse_namelist",
    "read_fdm_output", "solve_pass", "sweep", "trim_range", "trim_ranges", "wing_induced_drag_factor",
]
