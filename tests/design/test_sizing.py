"""Battery-driven fuselage sizing: exact on the 7 reference designs, consistent rules on every battery."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from aircraftverse.catalog import Catalog
from aircraftverse.design import nodes as n
from aircraftverse.design.sizing import SIZING_RULES, battery_dimensions_mm, size_fuselage, size_tree, sized_name
from aircraftverse.design.tree_io import load_tree
from refdata import require_shared

REPO_ROOT = Path(__file__).resolve().parents[2]
REFERENCE = REPO_ROOT.parent / "shared" / "reference" / "aircraftverse"
REFERENCE_DESIGNS = ("design_1", "design_2", "design_3", "design_10", "design_11", "design_12", "design_14")


@pytest.fixture(scope="module")
def catalog():
    return Catalog.load()


def _reference_tree(name: str):
    path = REFERENCE / name / "design_tree.json"
    if not path.is_file():
        require_shared(path)
    return load_tree(path)


def _scramble(fwc):
    """The same fuselage group with every fuselage field replaced by a wrong value."""
    fus = fwc.fuselage
    wrong = type(fus)(**{f.name: 12345.678 for f in fus.FIELDS})
    return dataclasses.replace(fwc, fuselage=wrong)


@pytest.mark.parametrize("design", REFERENCE_DESIGNS)
def test_sizing_reproduces_reference_fuselage_exactly(design, catalog):
    tree = _reference_tree(design)
    scrambled = dataclasses.replace(tree, fuselageWithComponents=_scramble(tree.fuselageWithComponents))
    sized = size_tree(scrambled, catalog)
    want, got = tree.fuselageWithComponents.fuselage, sized.fuselageWithComponents.fuselage
    diffs = {f.name: (getattr(want, f.name), getattr(got, f.name))
             for f in want.FIELDS if getattr(want, f.name) != getattr(got, f.name)}
    assert not diffs, f"{design}: fuselage fields differ (reference, sized): {diffs}"
    assert sized.fuselageWithComponents.battery == tree.fuselageWithComponents.battery


@pytest.mark.parametrize("design", REFERENCE_DESIGNS)
def test_sized_name_suffix_matches_reference(design, catalog):
    tree = _reference_tree(design)
    base = tree.name.rsplit("_", 1)[0]
    assert sized_name(base, tree.fuselageWithComponents) == tree.name
    assert size_tree(dataclasses.replace(tree, name=base), catalog, mark_name=True).name == tree.name


@pytest.mark.parametrize("group", [n.SingleBatteryFuselageWithComponents, n.DualBatteryFuselageWithComponents])
def test_rules_hold_for_every_battery(group, catalog):
    fus_cls = n.SingleBatteryFuselage if group is n.SingleBatteryFuselageWithComponents else n.DualBatteryFuselage
    for name, battery in catalog.batteries.items():
        L, W, T = battery_dimensions_mm(battery)
        fwc = group(n.Battery(name), fus_cls(**{f.name: 0.0 for f in fus_cls.FIELDS}))
        f = size_fuselage(fwc, L, W, T).fuselage
        assert f.length == max(L, 84.0) and f.length >= L, name
        assert f.vertDiameter == pytest.approx(1.5 * W) and f.floorHeight <= f.vertDiameter / 2, name
        # the closed form 30 + 3|rpmY| (reordered for bit-exactness with the data)
        assert f.horzDiameter == pytest.approx(30 + 3 * abs(f.rpmY), abs=1e-9), name
        assert f.autoPilotY - T / 2 > 0 > f.gpsY + T / 2, f"{name}: sensors overlap the battery"
        if group is n.DualBatteryFuselageWithComponents:
            assert f.battery2Y - f.battery1Y == pytest.approx(T + 2.0), name  # 2 mm gap
            assert (f.battery1Y + f.battery2Y) / 2 == pytest.approx(6.5), name
        xs = {getattr(f, fld.name) for fld in f.FIELDS if fld.name.endswith("X")}
        assert xs == {(L - f.length) / 2}, name


def test_battery_dimensions_use_corpus_millimetres(catalog):
    dims = battery_dimensions_mm(catalog.batteries["TurnigyGraphene5000mAh6S75C"])
    assert dims == (145.0, 51.0, 61.0)

    class SIOnly:  # a record without the raw corpus values falls back to SI fields
        length_m, width_m, thickness_m = 0.145, 0.051, 0.061

    assert battery_dimensions_mm(SIOnly()) == (145.0, 51.0, 61.0)


def test_sizing_rejects_non_fuselage():
    with pytest.raises(TypeError, match="fuselage-with-components"):
        size_fuselage(n.Battery("x"), 100.0, 50.0, 30.0)


def test_rules_are_named_constants():
    assert SIZING_RULES.min_length == 84.0 and SIZING_RULES.horz_per_rpm == 3.0
