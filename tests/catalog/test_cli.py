"""Tests of ``aircraftverse catalog`` (``aircraftverse.cli.catalog``)."""

from __future__ import annotations

import pytest

from aircraftverse.cli import main


@pytest.mark.parametrize(
    "kind, header",
    [
        ("motors", "KV [rpm/V]"),
        ("batteries", "capacity [mAh]"),
        ("propellers", "diameter [mm]"),
        ("airfoils", "CL max [-]"),
        ("servos", "mass [kg]"),
        ("sensors", "L x W x H [mm]"),
    ],
)
def test_lists_each_kind(capsys, kind, header):
    assert main(["catalog", kind, "--limit", "3"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert header in out[0]
    assert set(out[1]) <= {"-", " "}
    assert len(out) == 2 + 3 + 1
    assert out[-1].startswith("(3 of ")


def test_query_filters_case_insensitively(capsys):
    assert main(["catalog", "propellers", "--query", "18X8"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()[2:-1]
    assert [line.split()[0] for line in lines] == [
        "apc_propellers_18x8", "apc_propellers_18x8W", "apc_propellers_18x8E"]
    assert "457.2" in out and "PER3_18x8.dat" in out


def test_columns_are_aligned(capsys):
    main(["catalog", "motors", "-q", "t_motor_AT35"])
    lines = capsys.readouterr().out.splitlines()[:-1]
    ends = {len(line) for line in lines[1:]}
    assert len(ends) == 1  # right-aligned last column: all rows equally long


def test_no_match_exits_zero(capsys):
    assert main(["catalog", "airfoils", "-q", "zzz"]) == 0
    assert "no airfoils matching 'zzz'" in capsys.readouterr().out


def test_bad_kind_is_usage_error(capsys):
    assert main(["catalog", "wings"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "invalid choice: 'wings'" in err
