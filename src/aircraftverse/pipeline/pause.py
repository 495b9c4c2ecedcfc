"""A deterministic interruption point for the tests of interrupted runs (never set in normal use).

With ``AIRCRAFTVERSE_PAUSE_AFTER=N`` in the environment, a worker that has just stored a design record stops
once the output folder holds at least N records: it creates the file ``AIRCRAFTVERSE_PAUSE_FILE`` (if given)
and waits until it is killed. A test then kills the run at a known point (at least N, fewer than N + workers
designs stored) instead of polling and racing the run to its end.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from .store import RECORDS_DIR


def pause_point(root) -> None:
    """Stop here for good when the pause is asked for and reached (see the module docstring); else return."""
    after = os.environ.get("AIRCRAFTVERSE_PAUSE_AFTER")
    if not after:
        return
    if sum(1 for _ in (Path(root) / RECORDS_DIR).glob("design_*.json")) < int(after):
        return
    marker = os.environ.get("AIRCRAFTVERSE_PAUSE_FILE")
    if marker:
        Path(marker).touch()
    while True:  # until the test kills the process
        time.sleep(3600)
