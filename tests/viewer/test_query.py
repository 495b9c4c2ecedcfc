"""The designs-list query on a synthetic index: parsing (400 messages), filters, search, sort, paging."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from aircraftverse.viewer.columns import COLUMNS, ROW_FIELDS
from aircraftverse.viewer.query import QueryError, neighbours, parse_query, run_query
from aircraftverse.viewer.table import DesignTable


def _index(n: int = 30) -> pd.DataFrame:
    rows = []
    for k in range(1, n + 1):
        failed = k % 10 == 0
        rows.append({"id": f"design_{k}_{k:032x}", "k": k, "folder": None if failed else f"design_{k}",
                     "status": "failed:geometry" if failed else ("ok" if k % 3 else "no_trim"),
                     "hub_type": f"ConnectedHub{2 + k % 3}_Sym", "n_propellers": 2 + k % 5, "n_wings": 2 * (k % 2),
                     "n_batteries": 1 + k % 2, "Mass": math.nan if failed else 1.0 + k / 10,
                     "Hover_Time": 0.0 if k % 3 == 0 else float(k), "Max_Distance": 10.0 * k, "Max_Speed": float(k % 7),
                     "Interferences": float(k % 4), "split": ("train", "val", "test")[k % 3],
                     "motor": None if failed else [f"motor_{k % 3}", f"motor_{k % 5}"],
                     "arm_min_mm": None if failed else 100.0 + k, "arm_max_mm": None if failed else 200.0 + k})
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def table() -> DesignTable:
    return DesignTable.from_index(_index())


def _q(**params):
    items = []
    for key, value in params.items():
        for v in value if isinstance(value, list) else [value]:
            items.append((key, str(v)))
    return parse_query(items)


def test_every_listed_column_is_a_row_field():
    assert {c.key for c in COLUMNS if c.listed} <= set(ROW_FIELDS)
    assert not {c.key for c in COLUMNS if c.kind == "parts"} & set(ROW_FIELDS)  # component filters only


def test_default_is_dataset_order_first_page(table):
    page = run_query(table, parse_query([]))
    assert page.total == 30 and len(page.rows) == 30
    assert [r.k for r in page.rows] == list(range(1, 31))


def test_sort_every_column_both_ways_missing_last(table):
    for col in (c for c in COLUMNS if c.listed):
        for order in ("asc", "desc"):
            rows = run_query(table, _q(sort=col.key, order=order, limit=1000)).rows
            values = [getattr(r, col.key) for r in rows]
            present = [v for v in values if v is not None]
            assert values[:len(present)] == present, (col.key, order)  # missing values at the end
            if col.key == "name":
                ks = [int(v.split("_")[1]) for v in present]  # natural order: design_2 before design_10
                assert ks == sorted(ks, reverse=order == "desc")
            else:
                assert present == sorted(present, reverse=order == "desc"), (col.key, order)


def test_ties_keep_dataset_order(table):
    rows = run_query(table, _q(sort="split", limit=1000)).rows
    for split in ("test", "train", "val"):
        ks = [r.k for r in rows if r.split == split]
        assert ks == sorted(ks)


def test_range_choice_and_search_filters(table):
    page = run_query(table, _q(Mass_min=2, Mass_max="2.5", limit=1000))
    assert page.rows and all(2 <= r.Mass <= 2.5 for r in page.rows)
    assert page.total == len([k for k in range(1, 31) if k % 10 and 2 <= 1 + k / 10 <= 2.5])
    page = run_query(table, _q(hub_type=["ConnectedHub2_Sym", "ConnectedHub3_Sym"], limit=1000))
    assert page.total == 20 and {r.hub_type for r in page.rows} == {"ConnectedHub2_Sym", "ConnectedHub3_Sym"}
    page = run_query(table, _q(n_propellers=[2, 6], status="ok", limit=1000))
    assert page.rows and all(r.n_propellers in (2, 6) and r.status == "ok" for r in page.rows)
    page = run_query(table, _q(q="DESIGN_2", limit=1000))  # case-insensitive substring of the name
    assert {r.k for r in page.rows} == {2, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29}
    assert run_query(table, _q(q="design_3 0000001a")).total == 0  # every term must match
    assert run_query(table, _q(q="design_2 0000001a")).total == 1
    assert run_query(table, _q(Mass_min="")).total == 30  # an empty form field is no bound


def test_paging(table):
    page = run_query(table, _q(sort="Max_Distance", order="desc", limit=7, offset=7))
    assert page.total == 30 and [r.k for r in page.rows] == list(range(23, 16, -1))
    past = run_query(table, _q(offset=100, limit=7))  # past the end: the last page, saying where it starts
    assert past.offset == 28 and [r.k for r in past.rows] == [29, 30] and past.total == 30
    assert run_query(table, _q(offset=100, split="nothing")).rows == []


def test_search_finds_folder_names(table):
    assert [r.folder for r in run_query(table, _q(q="design_7")).rows] == ["design_7"]


def test_neighbours_follow_the_list(table):
    q = _q(sort="Max_Distance", order="desc", split="train")
    order = [r.name for r in run_query(table, _q(sort="Max_Distance", order="desc", split="train", limit=1000)).rows]
    middle = neighbours(table, q, table.find(order[1]))
    assert (middle.position, middle.prev, middle.next, middle.total) == (1, order[0], order[2], len(order))
    first = neighbours(table, q, table.find(order[0]))
    assert first.prev is None and first.next == order[1]
    assert neighbours(table, q, table.find("design_2")).position is None  # design_2 is in val: filtered out


@pytest.mark.parametrize("params, words", [
    ([("sort", "nope")], "sort: unknown column 'nope'"),
    ([("order", "up")], "order: expected asc or desc"),
    ([("limit", "0")], "limit: expected an integer in 1..1000"),
    ([("limit", "ten")], "limit: expected an integer"),
    ([("offset", "-1")], "offset: expected an integer in 0.."),
    ([("Mass_min", "heavy")], "Mass_min: expected a finite number"),
    ([("Mass_max", "inf")], "Mass_max: expected a finite number"),
    ([("Mass_min", "3"), ("Mass_max", "2")], "Mass_min (3) is above Mass_max (2)"),
    ([("n_propellers", "four")], "n_propellers: expected a finite number"),
    ([("sort", "Mass"), ("sort", "k")], "sort: given more than once"),
    ([("Mass", "3")], "unknown parameter 'Mass'"),
    ([("name_min", "3")], "unknown parameter 'name_min'"),
    ([("x" * 300, "1")], "unknown parameter"),
    ([("q", "x" * 201)], "longer than 200"),
])
def test_bad_parameters_name_the_problem(params, words):
    with pytest.raises(QueryError, match=None) as err:
        parse_query(params)
    assert words in str(err.value)


def test_duplicate_ids_fall_back_to_the_folder():
    df = _index(4)
    df.loc[:, "id"] = "same"
    table = DesignTable.from_index(df)
    assert [table.row(r).name for r in range(4)] == ["design_1", "design_2", "design_3", "design_4"]
    assert table.find("design_3") == 2


def test_ids_that_are_no_url_segment_fall_back_to_the_folder():
    df = _index(3)
    df.loc[0, "id"] = "a/../b"
    df.loc[1, "id"] = ".."
    table = DesignTable.from_index(df)
    assert [table.row(r).name for r in range(3)] == ["design_1", "design_2", df.loc[2, "id"]]


def test_index_folder_must_be_a_design_folder_name():
    df = _index(3)
    df.loc[0, "folder"] = "../../etc"
    df.loc[1, "folder"] = "design_2/../../x"
    table = DesignTable.from_index(df)
    assert table.row(0).folder is None and table.row(1).folder is None and table.row(2).folder == "design_3"


def test_component_filters(table):
    """``motor=NAME`` keeps the designs having one of the names; arm lengths are ranges; neither is a column."""
    assert table.choices("motor") == [f"motor_{i}" for i in range(5)]
    with_4 = {r.k for r in run_query(table, _q(motor="motor_4", limit=1000)).rows}
    assert with_4 == {k for k in range(1, 31) if k % 10 and k % 5 == 4}
    either = {r.k for r in run_query(table, _q(motor=["motor_4", "motor_2"], limit=1000)).rows}
    assert either == {k for k in range(1, 31) if k % 10 and (k % 5 in (2, 4) or k % 3 == 2)}
    arms = {r.k for r in run_query(table, _q(arm_min_mm_min=110, arm_max_mm_max=220, limit=1000)).rows}
    assert arms == {k for k in range(10, 21) if k % 10}
    with pytest.raises(QueryError, match="sort: unknown column 'motor'"):
        _q(sort="motor")


def test_lasso_keeps_the_points_inside_its_polygon(table):
    # Mass = 1 + k/10, Max_Distance = 10 k (Mass missing where k % 10 == 0): a triangle whose hypotenuse
    # y = 160 (x - 1) = 16 k passes above every point, cut at x = 3.45 (k = 24.5)
    q = _q(lasso="Mass,Max_Distance,1.0,0,3.45,0,3.45,392", limit=1000)
    got = {r.k for r in run_query(table, q).rows}
    assert got == {k for k in range(1, 25) if k % 10}
    below = _q(lasso="Mass,Max_Distance,1.0,0,3.45,0,3.45,40", limit=1000)  # hypotenuse y = 16.3 (x-1): below all
    assert run_query(table, below).total == 0
    for bad in ("Mass,Max_Distance,1,2", "name,Mass,0,0,1,0,1,1", "Mass,Hover_Time,0,0,1,0,nan,1",
                "Mass,Hover_Time," + ",".join(["1"] * 402)):
        with pytest.raises(QueryError, match="lasso"):
            _q(lasso=bad)
