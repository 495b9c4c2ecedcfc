"""The typed status and summary of an evaluated design, and their text/row forms in records and the index."""

import pytest

from aircraftverse.pipeline.record import (DesignRecord, DesignSummary, Status, StatusKind, failed_mask, is_failed,
                                           status_kinds)


@pytest.mark.parametrize("text", ["ok", "no_trim", "missing_output", "failed:geometry", "failed:generate"])
def test_status_text_round_trips(text):
    status = Status.parse(text)
    assert str(status) == text
    assert status.is_ok == (not text.startswith("failed")) == (not is_failed(text)) == (not is_failed(status))


def test_failed_status_names_its_stage():
    status = Status.failed("physics")
    assert status.kind is StatusKind.FAILED and status.stage == "physics" and str(status) == "failed:physics"
    rec = DesignRecord(name="d", status=status)
    assert not rec.is_ok and rec.failed_stage == "physics"
    assert DesignRecord(name="d").is_ok and DesignRecord(name="d").failed_stage is None


def test_unknown_status_text_is_an_error():
    with pytest.raises(ValueError, match="unknown design status 'flying'"):
        Status.parse("flying")


def test_status_columns():
    column = ["ok", "failed:geometry", "no_trim", "failed:physics: ValueError: x"]
    assert failed_mask(column).tolist() == [False, True, False, True]
    assert status_kinds(column) == ["ok", "failed", "no_trim", "failed"]


def test_summary_row_round_trip_and_index_facts():
    s = DesignSummary(hub_type="Hub4", n_propellers=4, mass_kg=2.5, geometry_times_s={"mesh": 0.25},
                      output={"Mass": 2.5}, trimmed_speed_count=3, traceback="tb", extra={"span_m": 1.5, "hash": "ab"})
    row = s.to_row()
    assert "traceback" not in row and "n_wings" not in row  # unset facts and the traceback stay out
    assert row["time_geometry_mesh_s"] == 0.25 and row["span_m"] == 1.5 and row["output"] == {"Mass": 2.5}
    back = DesignSummary.from_row({**row, "k": 3, "name": "d", "status": "ok", "timings_s": {}, "traceback": "tb"})
    assert back == s
    facts = s.index_facts()
    assert facts == {"n_propellers": 4, "mass_kg": 2.5, "trimmed_speed_count": 3, "time_geometry_mesh_s": 0.25,
                     "span_m": 1.5}
