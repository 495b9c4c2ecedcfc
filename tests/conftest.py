"""Shared test fixtures: the reference designs of ``../shared`` (tests skip when it is absent)."""

from __future__ import annotations

import os
import tempfile

import pytest
from refdata import REFERENCE, REFERENCE_DESIGNS, require_shared

# the scans of original-layout folders are cached in the user's cache folder: the tests keep theirs apart
os.environ.setdefault("AIRCRAFTVERSE_CACHE", tempfile.mkdtemp(prefix="aircraftverse-test-cache-"))


@pytest.fixture(params=REFERENCE_DESIGNS)
def reference_design(request):
    """Folder of one reference AircraftVerse design (parametrised over all seven)."""
    return require_shared(REFERENCE / request.param)


def pytest_terminal_summary(terminalreporter):
    """One line per skip reason (with its count) instead of one line per skipped test."""
    from collections import Counter

    reasons = Counter()
    for rep in terminalreporter.stats.get("skipped", []):
        longrepr = rep.longrepr
        reason = longrepr[2] if isinstance(longrepr, tuple) else str(longrepr)
        reasons[reason.removeprefix("Skipped: ")] += 1
    if reasons:
        terminalreporter.section("skipped, by reason")
        for reason, count in reasons.most_common():
            terminalreporter.write_line(f"{count:5d}  {reason}")
