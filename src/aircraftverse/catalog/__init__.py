"""The component catalog: motors, batteries, propellers (with PER3 tables), airfoils, structural parts."""

from __future__ import annotations

from .propeller_table import PropellerTable, read_per3

__all__ = ["PropellerTable", "read_per3"]
