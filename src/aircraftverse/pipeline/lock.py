"""One writer per output folder: an exclusive lock that a second ``build`` or ``optimize`` is refused by."""

from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from pathlib import Path

from ..errors import AircraftVerseError


@contextmanager
def writer_lock(root: Path, command: str):
    """Hold an exclusive lock on the folder ``root`` (created if missing) while the block runs.

    The lock is the kernel's ``flock`` on the folder itself: it ends with the process that holds it
    (Ctrl-C, ``kill -9``, a crash), so no lock is ever stale, and nothing is written into the folder
    for it. A second writer is refused at once with an :class:`~aircraftverse.errors.AircraftVerseError`.
    A folder this call created is removed again if the block fails before writing anything into it.
    """
    root = Path(root)
    created = not root.exists()
    root.mkdir(parents=True, exist_ok=True)
    fd = os.open(root, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise AircraftVerseError(f"another aircraftverse run is writing to this folder; wait for it to end or give "
                                 f"{command} another --out", file=str(root)) from None
    try:
        yield root
    except BaseException:
        if created and not any(root.iterdir()):
            root.rmdir()
        raise
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)
