"""Read an AircraftVerse design folder into a flight model: the file-reading edge of ``physics.designs``.

:func:`read_reference` reads a folder's reference ``output.json`` / ``trims.npy`` into
:class:`~aircraftverse.physics.designs.ReferenceValues`; :func:`design_model` reads the netlist as
well and calls :func:`~aircraftverse.physics.designs.model_from_netlist`, which takes only values.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import PhysicsError
from ..physics.constants import DEFAULT_SETTINGS
from ..physics.designs import DesignModel, ReferenceValues, model_from_netlist

def read_reference(folder) -> ReferenceValues:
    """Read the reference ``output.json`` and ``trims.npy`` of an AircraftVerse design folder (either may be absent)."""
    from .._io import read_json

    folder = Path(folder)
    out, trims = folder / "output.json", folder / "trims.npy"
    return ReferenceValues(output=read_json(out) if out.is_file() else None,
                           trims=np.load(trims) if trims.is_file() else None)


def design_model(path, *, catalog=None, use_reference_mass: bool = True, fit_reference_drag: bool = False,
                 count_interferences: bool = False, settings=DEFAULT_SETTINGS, checked: bool = False) -> DesignModel:
    """Model of a design given as a folder (``design_low_level.json`` or ``design_tree.json``) or a file.

    The file-reading wrapper of :func:`model_from_netlist`: reads the netlist
    (:func:`aircraftverse.design.load.read_netlist`) and the folder's reference values
    (:func:`read_reference`; the folder of a file is its parent); the parameters are those of
    :func:`model_from_netlist`. ``checked`` validates the design first
    (:func:`aircraftverse.design.load.read_checked_netlist`), as the command line does.

    Raises
    ------
    PhysicsError
        The path holds no design.
    """
    from ..catalog import Catalog
    from ..design.load import read_checked_netlist, read_netlist

    path = Path(path)
    if not path.exists():
        raise PhysicsError("no such file or folder", file=str(path))
    cat = catalog or Catalog.load()
    netlist = read_checked_netlist(path, cat) if checked else read_netlist(path)
    return model_from_netlist(netlist, cat, reference=read_reference(path if path.is_dir() else path.parent),
                              use_reference_mass=use_reference_mass, fit_reference_drag=fit_reference_drag,
                              count_interferences=count_interferences, settings=settings, source=str(path))
