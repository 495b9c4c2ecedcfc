"""Geom.stp (names, placements, re-import), cadfile.stl (binary/ASCII, watertight parts), pointCloud.npy."""

from __future__ import annotations

import numpy as np
import pytest

from georef import REFERENCE, needs_shared, read_placements


@pytest.fixture(scope="module")
def geo_1(ref_assemblies):
    from aircraftverse.geometry.stage import build_geometry

    return build_geometry(ref_assemblies["design_1"], n_points=1000, seed=3)


@needs_shared
def test_meshes_watertight_and_positive(geo_1):
    import trimesh

    for m in geo_1.meshes:
        t = trimesh.Trimesh(m.vertices, m.faces, process=False)
        assert t.is_watertight, m.name
        assert t.volume > 0, m.name


@needs_shared
@pytest.mark.parametrize("ascii", [False, True])
def test_stl_roundtrip(geo_1, tmp_path, ascii):
    import trimesh

    from aircraftverse.geometry.files import write_stl

    path = tmp_path / "cadfile.stl"
    write_stl(geo_1.meshes, path, ascii=ascii)
    head = path.read_bytes()[:5]
    assert (head == b"solid") == ascii
    mesh = trimesh.load(path, process=False)
    assert len(mesh.faces) == sum(len(m.faces) for m in geo_1.meshes)


@needs_shared
def test_point_cloud(geo_1, ref_assemblies):
    from aircraftverse.geometry.files import sample_points

    pts = geo_1.points
    assert pts.dtype == np.float32 and pts.shape == (1000, 3)
    assert np.array_equal(pts, sample_points(geo_1.meshes, 1000, seed=3))
    assert not np.array_equal(pts, sample_points(geo_1.meshes, 1000, seed=4))
    assert sample_points(geo_1.meshes).shape == (10_000, 3)
    # every point lies on some part surface
    tri = np.concatenate([m.vertices[m.faces] for m in geo_1.meshes])
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    for p in pts[:100].astype(float):
        d = np.abs(np.einsum("ij,ij->i", p - a, n))
        cand = np.nonzero(d < 1e-3)[0]
        inside = [np.all([np.dot(np.cross(tri[k, (e + 1) % 3] - tri[k, e], p - tri[k, e]), n[k]) >= -1e-6
                          for e in range(3)]) for k in cand]
        assert any(inside), p
    # extent comparable with the Creo point cloud
    ref = np.load(REFERENCE / "design_1" / "pointCloud.npy")
    assert np.allclose(pts.max(axis=0), ref.max(axis=0), atol=15.0)


@needs_shared
def test_step_names_and_placements(ref_assemblies, tmp_path):
    """One named usage per part at its Creo frame; each distinct shape written once; re-imports as the solids."""
    pytest.importorskip("build123d")
    from aircraftverse.geometry.brep import solid_volume_mm3, to_brep
    from aircraftverse.geometry.step import read_step, write_step

    asm = ref_assemblies["design_11"]  # wings, bends, servos
    solids = to_brep(asm)
    assert all(s.is_valid for s in solids.values())
    path = tmp_path / "Geom.stp"
    write_step(asm, path)
    mine = read_placements(path)
    creo = read_placements(REFERENCE / "design_11" / "Geom.stp")
    assert set(mine) == set(solids)
    for name, (o, z, x) in mine.items():
        if name.upper() in creo and asm[name].kind != "servo":
            co, cz, cx = creo[name.upper()]
            assert np.linalg.norm(o - co) < 0.01, name
            assert np.allclose(z, cz, atol=1e-6) and np.allclose(x, cx, atol=1e-6), name
    text = path.read_text()
    assert text.count("NEXT_ASSEMBLY_USAGE_OCCURRENCE(") == len(solids)
    assert text.count("PRODUCT(") - 1 < len(solids)  # the assembly + one product per distinct shape
    back = read_step(path)
    assert set(back) == set(solids)
    for name, solid in solids.items():  # mass properties of the re-imported solids agree to 1e-6
        (v1, c1, i1), (v0, c0, i0) = _volume_props(back[name]), _volume_props(solid)
        size = v0 ** (1 / 3)
        assert v1 == pytest.approx(v0, rel=1e-6), name
        assert np.abs(c1 - c0).max() <= 1e-6 * size, name
        assert np.abs(i1 - i0).max() <= 1e-6 * np.abs(i0).max(), name
    wing = next(n for n in back if n.startswith("Wing_"))
    assert solid_volume_mm3(back[wing]) == pytest.approx(solid_volume_mm3(solids[wing]), rel=1e-6)


def _volume_props(solid):
    """Volume [mm³], centroid [mm] and inertia per volume about the centroid [mm²] of a solid (adaptive integration)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(solid.wrapped, props, 1e-7, False, False)
    c, m, v = props.CentreOfMass(), props.MatrixOfInertia(), props.Mass()
    return v, np.array([c.X(), c.Y(), c.Z()]), np.array([[m.Value(i, j) / v for j in (1, 2, 3)] for i in (1, 2, 3)])


def test_creo_style_step_reads_by_product_name(tmp_path):
    """read_step also reads Creo's layout (one product per instance; usages named 'Next assembly relationship')."""
    pytest.importorskip("build123d")
    from aircraftverse.geometry.step import read_step

    path = REFERENCE / "design_1" / "Geom.stp"
    if not path.is_file():
        pytest.skip(f"{path} not found (../shared)")
    names = set(read_step(path))
    assert set(read_placements(path)) <= names and "MOTOR_1" in names


@needs_shared
def test_brep_solid_cache_shares_shapes_and_keeps_placements(ref_assemblies):
    """Cached local solids are reused across calls; equal parts share one shape, each at its own placement."""
    from aircraftverse.geometry import brep

    pytest.importorskip("build123d")
    asm = ref_assemblies["design_1"]
    brep.clear_solid_cache()
    first = brep.to_brep(asm)
    n_cached = len(brep._SOLID_CACHE)
    second = brep.to_brep(asm)
    assert len(brep._SOLID_CACHE) == n_cached  # nothing rebuilt
    assert list(first) == list(second)
    motors = [second[n] for n in ("Motor_1", "Motor_2", "Motor_3", "Motor_4")]
    assert all(motors[0].wrapped.IsPartner(m.wrapped) for m in motors)  # one shape, written once in Geom.stp
    centers = [np.array(tuple(m.center())) for m in motors]
    assert min(np.linalg.norm(a - b) for i, a in enumerate(centers) for b in centers[i + 1:]) > 10.0
    for name in first:
        assert brep.solid_volume_mm3(second[name]) == pytest.approx(brep.solid_volume_mm3(first[name]), rel=1e-9)


def _check_step_roundtrip(asm, tmp_path) -> None:
    from aircraftverse.geometry.brep import to_brep
    from aircraftverse.geometry.step import read_step, step_bytes

    solids = to_brep(asm)  # the placed solids the former one-product-per-part file held
    path = tmp_path / f"{asm.name}.stp"
    path.write_bytes(step_bytes(asm))
    back = read_step(path)
    assert set(back) == set(solids), asm.name
    for name, solid in solids.items():
        (v1, c1, i1), (v0, c0, i0) = _volume_props(back[name]), _volume_props(solid)
        assert v1 == pytest.approx(v0, rel=1e-6), name
        assert np.abs(c1 - c0).max() <= 1e-6 * v0 ** (1 / 3), name
        assert np.abs(i1 - i0).max() <= 1e-6 * np.abs(i0).max(), name
    import build123d

    assert len(build123d.import_step(str(path)).children) == len(solids)  # plain build123d reads it too


@needs_shared
@pytest.mark.slow  # STEP write and read of seven designs
def test_step_roundtrip_reference_designs(ref_assemblies, tmp_path):
    """The seven reference designs' Geom.stp re-import as the same named, placed solids."""
    pytest.importorskip("build123d")
    for asm in ref_assemblies.values():
        _check_step_roundtrip(asm, tmp_path)


@pytest.mark.slow  # STEP write and read of generated designs
def test_step_roundtrip_generated_designs(tmp_path):
    """Generated designs (every hub type among them) re-import as the same named, placed solids."""
    pytest.importorskip("build123d")
    from aircraftverse.catalog import Catalog
    from aircraftverse.design import Generator, compile_netlist
    from aircraftverse.geometry import place

    cat = Catalog.load()
    gen = Generator(catalog=cat)
    for k in (1, 2, 3, 5, 8):
        _check_step_roundtrip(place(compile_netlist(gen.design(7, k), cat), cat), tmp_path)
