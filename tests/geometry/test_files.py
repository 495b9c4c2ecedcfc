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
    """One product per part named as its instance; placements equal the Creo frames; re-importable."""
    build123d = pytest.importorskip("build123d")
    from aircraftverse.geometry.brep import solid_volume_mm3, to_brep, write_step

    asm = ref_assemblies["design_11"]  # wings, bends, servos
    solids = to_brep(asm)
    assert all(s.is_valid for s in solids.values())
    path = tmp_path / "Geom.stp"
    write_step(asm, path, solids)
    mine = read_placements(path)
    creo = read_placements(REFERENCE / "design_11" / "Geom.stp")
    assert set(mine) == set(solids)
    for name, (o, z, x) in mine.items():
        if name.upper() in creo and asm[name].kind != "servo":
            co, cz, cx = creo[name.upper()]
            assert np.linalg.norm(o - co) < 0.01 and np.allclose(z, cz, atol=1e-6) and np.allclose(x, cx, atol=1e-6), name
    back = build123d.import_step(str(path))
    labels = {c.label for c in back.children}
    assert labels == set(solids)
    wing = next(c for c in back.children if c.label.startswith("Wing_"))
    assert solid_volume_mm3(wing) == pytest.approx(solid_volume_mm3(solids[wing.label]), rel=1e-6)


@needs_shared
def test_brep_solid_cache_keeps_parts_distinct(ref_assemblies):
    """Cached local solids are reused across calls; each part still gets its own shape and placement."""
    from aircraftverse.geometry import brep

    pytest.importorskip("build123d")
    asm = ref_assemblies["design_1"]
    brep.clear_solid_cache()
    first = brep.to_brep(asm)
    n_cached = len(brep._SOLID_CACHE)
    second = brep.to_brep(asm)
    assert len(brep._SOLID_CACHE) == n_cached  # nothing rebuilt
    assert list(first) == list(second)
    motors = [second[n].wrapped for n in ("Motor_1", "Motor_2", "Motor_3", "Motor_4")]
    for i in range(4):  # one TShape per part, else XCAF merges them into one STEP product
        assert not any(motors[i].IsPartner(motors[j]) for j in range(i + 1, 4))
    for name in first:
        assert brep.solid_volume_mm3(second[name]) == pytest.approx(brep.solid_volume_mm3(first[name]), rel=1e-9)
