"""Objective and constraint texts: parsing, canonical labels, scoring, structural limits, one-line errors."""

from __future__ import annotations

import math

import pytest

from aircraftverse.errors import AircraftVerseError
from aircraftverse.optimize.metrics import METRICS, DesignMetrics, find_metric
from aircraftverse.optimize.objectives import (
    FAILED_VIOLATION,
    SearchProblem,
    parse_constraint,
    parse_objective,
)
from aircraftverse.pipeline.index import OUTPUT_KEYS


def _metrics(**values) -> DesignMetrics:
    out = {k: 0.0 for k in OUTPUT_KEYS}
    out.update({k: v for k, v in values.items() if k in OUTPUT_KEYS})
    extra = {k: v for k, v in values.items() if k not in OUTPUT_KEYS}
    base = dict(status="ok", output=tuple(out[k] for k in OUTPUT_KEYS), n_propellers=4, n_wings=0,
                hub_type="ConnectedHub4_Sym", battery="TurnigyGraphene6000mAh4S75C", length_m=1.0, span_m=1.2,
                height_m=0.3, trimmed_speeds=10, speed_range_m_s=9.0)
    base.update(extra)
    return DesignMetrics(**base)


@pytest.mark.parametrize("text, label", [
    ("hover_time", "hover_time:max"),
    ("Hover_Time", "hover_time:max"),
    ("mass:min", "mass:min"),
    ("mass", "mass:min"),
    ("max_distance:max", "max_distance:max"),
    ("hover_time + 0.01*max_distance", "hover_time+0.01*max_distance:max"),
    ("2*hover_time-10*mass:max", "2*hover_time-10*mass:max"),
    ("speed", "max_speed:max"),
])
def test_objective_labels(text, label):
    assert parse_objective(text).label == label


def test_objective_values_and_losses():
    m = _metrics(Hover_Time=250.0, Mass=5.0, Max_Distance=1000.0)
    assert parse_objective("hover_time").value(m) == 250.0
    assert parse_objective("hover_time").loss(m) == -250.0
    assert parse_objective("mass:min").loss(m) == 5.0
    assert parse_objective("hover_time+0.01*max_distance").value(m) == pytest.approx(260.0)
    assert parse_objective("hover_time - 10*mass").value(m) == pytest.approx(200.0)


@pytest.mark.parametrize("text, message", [
    ("hovr_time", "unknown metric 'hovr_time'; did you mean hover_time"),
    ("", "empty objective"),
    ("hover_time:maxi", "must be max or min"),
    ("2*hover_time+*mass", "malformed expression"),
    ("hub", "is a category"),
    ("hover_time hover_time", "malformed expression"),
])
def test_bad_objectives_are_one_line_errors(text, message):
    with pytest.raises(AircraftVerseError, match=message) as info:
        parse_objective(text)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("text, labels", [
    ("mass<=8", ["mass<=8"]),
    ("interferences==0", ["interferences==0"]),
    ("interferences=0", ["interferences==0"]),
    ("4<=props<=8", ["n_propellers>=4", "n_propellers<=8"]),
    ("wings == 0", ["n_wings==0"]),
    ("hub in 4_Sym,6_Sym", ["hub in 4_Sym,6_Sym"]),
    ("hub not in 2_Sym_Wide", ["hub not in 2_Sym_Wide"]),
    ("hub==ConnectedHub4_Sym", ["hub == 4_Sym"]),
    ("hover", ["hover_time>0"]),
    ("span<=1.5", ["span<=1.5"]),
    ("speed_range>=10", ["speed_range>=10"]),
])
def test_constraint_labels(text, labels):
    assert [c.label for c in parse_constraint(text)] == labels


def test_constraint_violations():
    m = _metrics(Mass=10.0, Interferences=2.0, Hover_Time=0.0)
    (mass,) = parse_constraint("mass<=8")
    assert mass.violation(m) == pytest.approx(2.0 / 8.0)
    assert parse_constraint("mass<=12")[0].is_met(m)
    assert parse_constraint("interferences==0")[0].violation(m) == 2.0
    assert not parse_constraint("hover")[0].is_met(m)
    assert parse_constraint("hover")[0].is_met(_metrics(Hover_Time=1.0))
    assert parse_constraint("hub in 4_Sym")[0].is_met(m)
    assert not parse_constraint("hub in 6_Sym")[0].is_met(m)
    assert parse_constraint("span<=1.2")[0].is_met(m) and not parse_constraint("span<1.2")[0].is_met(m)


@pytest.mark.parametrize("text, message", [
    ("mass<<8", "malformed expression"),
    ("mass<=", "malformed expression"),
    ("masss<=8", "unknown metric 'masss'"),
    ("hub in 7_Sym", "unknown hub type '7_Sym'"),
    ("battery in NoSuchBattery", "unknown battery"),
    ("", "empty constraint"),
    ("8", "malformed expression"),
    ("mass<=1e999", "finite"),
])
def test_bad_constraints_are_one_line_errors(text, message):
    with pytest.raises(AircraftVerseError, match=message) as info:
        parse_constraint(text)
    assert "\n" not in str(info.value)


def test_structural_limits():
    p = SearchProblem.parse(["hover_time"], ["4<=props<=8", "wings==0", "hub in 4_Sym,6_Sym,4_2_2",
                                             "hub not in 4_2_2", "props<8"])
    lim = p.limits()
    assert (lim.min_props, lim.max_props, lim.min_wings, lim.max_wings) == (4, 7, 0, 0)
    assert lim.hubs == ("ConnectedHub4_Sym", "ConnectedHub6_Sym")
    assert SearchProblem.parse(["hover_time"]).limits().hubs == ()  # every generated hub


@pytest.mark.parametrize("constraints, message", [
    (["props>=17"], "no number of propellers"),
    (["wings>12"], "no number of wings"),
    (["hub in 4_Sym", "hub not in 4_Sym"], "no hub type"),
    (["props==2.5"], "integer"),
])
def test_impossible_structural_constraints(constraints, message):
    with pytest.raises(AircraftVerseError, match=message):
        SearchProblem.parse(["hover_time"], constraints)


def test_problem_scores_failed_designs_as_infeasible():
    p = SearchProblem.parse(["hover_time", "mass:min"], ["interferences==0"])
    failed = _metrics(status="failed:geometry")
    assert p.violation(failed) >= FAILED_VIOLATION
    assert all(math.isinf(x) for x in p.losses(failed))
    ok = _metrics(Hover_Time=100.0, Mass=3.0)
    assert p.violation(ok) == 0.0 and list(p.losses(ok)) == [-100.0, 3.0]
    assert p.is_multi


def test_problem_errors():
    with pytest.raises(AircraftVerseError, match="at least one"):
        SearchProblem.parse([])
    with pytest.raises(AircraftVerseError, match="twice"):
        SearchProblem.parse(["hover_time", "Hover_Time:max"])
    with pytest.raises(AircraftVerseError, match="at most"):
        SearchProblem.parse(["hover_time", "mass:min", "max_speed", "max_distance"])


def test_every_metric_is_found_by_name_and_output_keys_are_metrics():
    for name, metric in METRICS.items():
        assert find_metric(name) is metric
    for key in OUTPUT_KEYS:
        assert find_metric(key) is not None
    m = _metrics(Hover_Time=5.0)
    for metric in METRICS.values():
        metric.value(m)  # every extractor works on a record


@pytest.mark.parametrize("constraints", [["5<=mass<=1"], ["mass<=-1"], ["mass<0"], ["interferences==0.5"],
                                         ["mass>=5", "mass<=1"], ["hover_time>10", "hover_time<10"]])
def test_constraints_no_design_can_meet_are_refused_before_any_work(constraints):
    """Issue #26: these used to spend the whole budget before 'no feasible design'."""
    with pytest.raises(AircraftVerseError, match="no design can meet"):
        SearchProblem.parse(["hover_time"], constraints)


@pytest.mark.parametrize("constraints", [["mass<=8"], ["interferences==0"], ["mass>0"], ["4<=mass<=4"],
                                         ["interferences<1"], ["hover"]])
def test_constraints_some_design_can_meet_are_accepted(constraints):
    SearchProblem.parse(["hover_time"], constraints)


def test_progress_says_none_feasible_before_the_first_feasible_design():
    """Issue #26: the progress line printed 'best so far: hover_time nan' before any feasible design."""
    from aircraftverse.optimize.history import History
    from aircraftverse.optimize.search import Progress

    problem = SearchProblem.parse(["hover_time"])
    progress = Progress(10, problem, quiet=True)
    text = progress.best_text(History(problem))
    progress.close()
    assert text == "none feasible yet" and "nan" not in text
