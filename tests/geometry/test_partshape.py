"""One description per part kind (geometry.partshape), read by the mesh and the B-rep back ends; catalog → mm."""

from __future__ import annotations

import numpy as np
import pytest

from aircraftverse.geometry import partshape as ps

KINDS = ("tube", "hub", "side_flange", "axial_flange", "motor", "propeller", "wing", "fuselage", "battery", "sensor",
         "servo", "cargo_case", "cargo")


@pytest.fixture(scope="module")
def assembly(catalog):
    """A generated design with every one of the 13 drawn part kinds."""
    from aircraftverse.design.compile import compile_netlist
    from aircraftverse.design.generator import Generator
    from aircraftverse.geometry import place

    gen = Generator()
    for k in range(1, 200):
        asm = place(compile_netlist(gen.design(3, k), catalog), catalog)
        kinds = {p.kind for p in asm}
        if kinds >= set(KINDS):
            return asm
    pytest.skip("no generated design with all 13 part kinds")


def _one_per_kind(asm):
    out = {}
    for p in asm:
        out.setdefault(p.kind, p)
    return out


def test_every_drawn_kind_is_described_once(assembly):
    parts = _one_per_kind(assembly)
    for kind in KINDS:
        assert ps.describe(parts[kind]) is not None, kind
    for kind in set(parts) - set(KINDS):  # orient, battery controller: no geometry
        assert ps.describe(parts[kind]) is None, kind
    hub = ps.describe(parts["hub"])
    assert isinstance(hub, ps.Cut) and hub.mesh_only  # the sockets: bored in the meshes only


def test_rounded_description_follows_the_cache_key(assembly):
    """Parts with equal B-rep keys (ndigits=9) get equal descriptions, so a cached solid is a fresh one."""
    first = {}
    for p in assembly:
        if p.kind in ("wing", "orient", "battery_controller"):  # wings: loops from the exact dims (arrays)
            continue
        key = ps.shape_key(p, ndigits=9)
        shape = ps.describe(p, ndigits=9)
        assert first.setdefault(key, shape) == shape, p.name
    assert len(first) < sum(p.kind not in ("wing", "orient", "battery_controller") for p in assembly)  # some shared


def test_mesh_and_brep_of_one_description_agree(assembly):
    """Both interpreters of each kind's description give the same volume (to the mesh's faceting)."""
    pytest.importorskip("build123d")
    from aircraftverse.geometry.brep import _b3d, solid_volume_mm3, to_solid
    from aircraftverse.geometry.massprops import mesh_mass_properties
    from aircraftverse.geometry.shapes import manifold_arrays, to_manifold

    bd = _b3d()
    for kind, part in _one_per_kind(assembly).items():
        shape = ps.describe(part, ndigits=9)
        if shape is None:
            continue
        brep_shape = shape.base if isinstance(shape, ps.Cut) and shape.mesh_only else shape  # what the B-rep builds
        mesh_vol = mesh_mass_properties(*manifold_arrays(to_manifold(brep_shape)))[0]
        brep_vol = solid_volume_mm3(to_solid(bd, shape))
        assert mesh_vol == pytest.approx(brep_vol, rel=0.03), kind


def test_mm_gives_back_the_corpus_figures(catalog):
    """The catalog stores corpus mm / 1000; placement.mm is its exact inverse on every record."""
    from aircraftverse.geometry.placement import mm

    fields = {"motors": ("length", "can_diameter", "can_length", "total_length", "shaft_diameter"),
              "propellers": ("diameter", "hub_thickness"), "batteries": ("length", "width", "thickness")}
    n = 0
    for table, names in fields.items():
        for rec in getattr(catalog, table).values():
            for name in names:
                assert mm(getattr(rec, name + "_m")) == rec.raw[name.upper()], (rec.name, name)
                n += 1
            assert rec.mass_kg == rec.raw["WEIGHT"]
    assert n == 5 * len(catalog.motors) + 2 * len(catalog.propellers) + 3 * len(catalog.batteries)
    sizes = {s.name: (mm(s.length_m), mm(s.width_m), mm(s.height_m)) for s in catalog.sensors.values()}
    assert sizes["Current"] == (31.1, 18.3, 6.0) and sizes["GPS"] == (60.0, 60.0, 15.8)
    assert (mm(catalog.tube.od_m), mm(catalog.tube.id_m), mm(catalog.flange.box_m)) == (10.0076, 7.3152, 40.64)


def test_unknown_component_surfaces(catalog):
    """A choice the catalog does not know raises the catalog's own error (no default, no guess)."""
    import dataclasses

    from aircraftverse.catalog import UnknownComponentError
    from aircraftverse.design.compile import compile_netlist
    from aircraftverse.design.generator import Generator
    from aircraftverse.geometry import place

    nl = compile_netlist(Generator().design(3, 1), catalog)
    comps = tuple(c._replace(choice="no_such_motor") if c.type == "Motor" else c for c in nl.components)
    with pytest.raises(UnknownComponentError, match="no_such_motor"):
        place(dataclasses.replace(nl, components=comps), catalog)


def test_fuselage_centroid_reads_the_description():
    d = {"length": 210.0, "vert_diameter": 139.5, "horz_diameter": 384.9, "floor_height": 23.2, "wall": 3.0}
    shell = ps.fuselage(d)
    v_out, m_out = ps.capsule_below(shell.outer)
    v_in, m_in = ps.capsule_below(shell.inner)
    assert np.allclose(ps.fuselage_centroid_mm(d), [0.0, 0.0, (m_out - m_in) / (v_out - v_in)])
