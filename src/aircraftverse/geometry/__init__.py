"""Everything spatial: placement, solids, meshes, files, mass properties, interferences, drag.

Read in this order: :mod:`.frames` (rotations, part frames), :mod:`.placement` (``place`` → ``Assembly``),
:mod:`.partshape` (what each part kind looks like, described once), :mod:`.shapes` (its closed triangle
meshes), :mod:`.massprops`, :mod:`.interference`, :mod:`.drag`,
:mod:`.brep` (OpenCascade solids and STEP), :mod:`.files` (STL, point clouds), :mod:`.render`.
All coordinates are in the AircraftVerse CAD frame (mm, z down); results are SI unless named ``_mm``.
"""

from __future__ import annotations

from .assembly import Assembly, Part, Propulsor, WingInfo
from .frames import Frame
from .placement import place

__all__ = ["Assembly", "Frame", "Part", "Propulsor", "WingInfo", "place"]
