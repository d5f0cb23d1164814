"""Tests of the plain-numpy references: face/vertex validation, file readers and
the topology report, on synthetic meshes and on the shared test meshes
(whose known properties, from shared/data/README.md, are tabulated below)."""

from __future__ import annotations

import collections
import dataclasses
import json
import struct
import time
from pathlib import Path

import numpy as np
import pytest

from shapekit._faces import as_csr, as_vertices
from shapekit.reference.io import read_mesh, read_obj, read_off, read_ply, read_stl
from shapekit.reference.topology import count_inconsistent_edges, topology
from shapekit.topology import Topology, topology_differences

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
MESH_EXTENSIONS = (".obj", ".off", ".ply", ".stl")


# ============================================================================ README table

# Properties from shared/data/README.md ("good for" column).  The README lists
# components, boundary loops, non-manifold edges/vertices, inconsistent edges and
# unreferenced vertices only when there are any, so the defaults are 1 / 0.
# genus: stated in the README ("closed manifold, genus g", "disk", "sphere with
# holes"); None where the README lists non-manifold edges or vertices (genus is
# only defined for manifold meshes); _UNSTATED otherwise (not checked).
_UNSTATED = object()


def _row(V, F, *, comps=1, loops=0, nm_edges=0, nm_verts=0, inconsistent=0, unref=0, genus=_UNSTATED, volume=None):
    if (nm_edges or nm_verts) and genus is _UNSTATED:
        genus = None
    return dict(
        V=V,
        F=F,
        comps=comps,
        loops=loops,
        nm_edges=nm_edges,
        nm_verts=nm_verts,
        inconsistent=inconsistent,
        unref=unref,
        genus=genus,
        closed=loops == 0,
        volume=volume,
    )


def _closed(V, F, genus=0, **kw):
    return _row(V, F, genus=genus, **kw)


README = {
    # meshes/
    "meshes/armadillo.obj": _closed(43243, 86482),
    "meshes/beast.obj": _closed(32311, 32364),
    "meshes/beetle.obj": _row(1148, 2053, comps=2, loops=23, nm_edges=47),
    "meshes/bunny.off": _closed(3485, 6966),
    "meshes/camelhead.off": _row(11381, 22704, loops=1, genus=0),
    # cow: closed, edge-manifold, one pinch vertex, chi = 1
    "meshes/cow.obj": _row(2903, 5804, nm_verts=1),
    "meshes/cube-minimal.obj": _closed(8, 12),
    "meshes/cube-minimal.ply": _closed(8, 6, volume=-8.0),
    "meshes/cube.off": _closed(8, 6, volume=4.0),
    "meshes/cube1.off": _closed(7526, 15048),
    # as an STL soup; the README's counts are after exact welding (see test)
    "meshes/cube1Binary.stl": _closed(7526, 15048),
    "meshes/decimated-knight.off": _closed(502, 1000),
    "meshes/fandisk.obj": _closed(6475, 12946),
    "meshes/fertility.off": _closed(4494, 9000, genus=4),
    "meshes/halftunnel.off": _row(831, 784, loops=3, genus=0),
    "meshes/homer.obj": _closed(6002, 12000),
    "meshes/horse_quad.obj": _closed(2400, 2398),
    "meshes/planexy.off": _row(25, 32, loops=1, genus=0),
    "meshes/rocker-arm.obj": _closed(10044, 20088, genus=1),
    "meshes/spot_control_mesh.obj": _closed(188, 180),
    "meshes/spot_quadrangulated.obj": _closed(2930, 2928),
    "meshes/spot_triangulated.obj": _closed(2930, 5856),
    "meshes/square_material.obj": _row(4, 1, loops=1, genus=0),
    "meshes/stanford-bunny.obj": _row(35947, 69451, loops=5, unref=1113, genus=0),
    "meshes/suzanne.obj": _row(507, 500, comps=3, loops=4),
    "meshes/teapot.obj": _row(3644, 6320, comps=4, loops=10, nm_verts=38),
    "meshes/truck.obj": _row(2956, 4770, comps=50, loops=144, nm_edges=54, nm_verts=55, inconsistent=64),
    "meshes/woody.obj": _row(694, 1267, loops=1, genus=0),
    # osd-shapes/
    "osd-shapes/bilinear_cube.obj": _closed(8, 6),
    "osd-shapes/bilinear_nonquads1.obj": _row(20, 11, loops=1),
    "osd-shapes/catmark_bishop.obj": _row(917, 968, comps=2, loops=1),
    "osd-shapes/catmark_cube.obj": _closed(8, 6),
    "osd-shapes/catmark_cube_corner0.obj": _closed(8, 6),
    "osd-shapes/catmark_cube_creases1.obj": _closed(8, 6),
    "osd-shapes/catmark_edgecorner.obj": _row(52, 28, comps=4, loops=4),
    "osd-shapes/catmark_fan.obj": _row(22, 13, loops=1, nm_edges=4),
    "osd-shapes/catmark_flap.obj": _row(8, 3, loops=1),
    "osd-shapes/catmark_helmet.obj": _row(72, 58, loops=1),
    "osd-shapes/catmark_hole_test2.obj": _row(25, 16, loops=1),
    "osd-shapes/catmark_nonman_edges.obj": _row(142, 85, comps=9, loops=11, nm_edges=9, nm_verts=1, inconsistent=6),
    "osd-shapes/catmark_nonquads.obj": _row(33, 17, comps=4, loops=4),
    "osd-shapes/catmark_pole64.obj": _row(129, 128, loops=1),
    "osd-shapes/catmark_pyramid_creases0.obj": _closed(5, 5),
    "osd-shapes/catmark_quadstrips.obj": _row(126, 52, comps=11, loops=11),
    "osd-shapes/catmark_torus.obj": _closed(32, 32, genus=1),
    "osd-shapes/catmark_torus_creases0.obj": _closed(32, 32, genus=1),
    "osd-shapes/loop_cube.obj": _closed(14, 24),
    "osd-shapes/loop_cube_creases1.obj": _closed(8, 12),
    "osd-shapes/loop_icosahedron.obj": _closed(12, 20),
    "osd-shapes/loop_triangle_edgecorner.obj": _row(48, 49, comps=4, loops=4),
}


def _require_data():
    if not DATA.is_dir():
        pytest.skip(f"shared test data not found at {DATA}")


def _load(rel):
    _require_data()
    path = DATA / rel
    if not path.exists():
        pytest.skip(f"{path} is missing")
    return read_mesh(path)


def _faces(d):
    return d["offsets"], d["indices"]


def _weld_exact(d):
    """Merge vertices with bitwise-equal positions (for the STL soup)."""
    uniq, inverse = np.unique(d["vertices"], axis=0, return_inverse=True)
    return uniq, (d["offsets"], inverse.reshape(-1)[d["indices"]])


def _edge_counts(offsets, indices):
    """Pure-Python undirected edge face-counts (independent of the reference)."""
    counts = collections.Counter()
    for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist()):
        f = indices[a:b].tolist()
        for i, u in enumerate(f):
            v = f[(i + 1) % len(f)]
            if u != v:
                counts[(min(u, v), max(u, v))] += 1
    return counts


def _check_loops(t, offsets, indices):
    """Every boundary edge lies on exactly one loop; where all boundary vertices
    have even boundary degree, each loop is a closed walk of boundary edges."""
    counts = _edge_counts(offsets, indices)
    bnd = {e for e, c in counts.items() if c == 1}
    assert len(bnd) == t.n_boundary_edges
    assert len(t.boundary_loops) == t.n_boundary_loops
    degree = collections.Counter(v for e in bnd for v in e)
    steps = collections.Counter()
    for loop in t.boundary_loops:
        loop = loop.tolist()
        for i, u in enumerate(loop):
            v = loop[(i + 1) % len(loop)]
            steps[(min(u, v), max(u, v))] += 1
    assert bnd <= set(steps)
    if all(d % 2 == 0 for d in degree.values()):
        assert steps == collections.Counter(dict.fromkeys(bnd, 1))


def _mesh_files():
    if not DATA.is_dir():
        return []
    return sorted(
        f"{p.parent.name}/{p.name}"
        for sub in ("meshes", "osd-shapes")
        for p in (DATA / sub).glob("*")
        if p.suffix.lower() in MESH_EXTENSIONS
    )


def test_readme_table_covers_every_shared_mesh():
    _require_data()
    files = _mesh_files()
    assert sorted(README) == files


@pytest.mark.parametrize("rel", sorted(README))
def test_shared_mesh_matches_readme(rel):
    d = _load(rel)
    exp = README[rel]
    if rel.endswith(".stl"):
        soup = topology(d["vertices"], _faces(d))
        n_tri = d["offsets"].size - 1
        assert soup.n_vertices == 3 * n_tri and soup.n_components == n_tri
        assert soup.n_boundary_loops == n_tri and not soup.is_closed
        vertices, faces = _weld_exact(d)
    else:
        vertices, faces = d["vertices"], _faces(d)
    t = topology(vertices, faces)
    got = dict(
        V=t.n_vertices,
        F=t.n_faces,
        comps=t.n_components,
        loops=t.n_boundary_loops,
        nm_edges=len(t.nonmanifold_edges),
        nm_verts=len(t.nonmanifold_vertices),
        inconsistent=count_inconsistent_edges(faces, t.n_vertices),
        unref=t.n_unreferenced_vertices,
        closed=t.is_closed,
    )
    want = {k: exp[k] for k in got}
    assert got == want
    if exp["genus"] is not _UNSTATED:
        assert t.genus == exp["genus"]
    assert t.is_consistently_oriented == (exp["inconsistent"] == 0)
    assert t.is_edge_manifold == (exp["nm_edges"] == 0)
    assert t.is_vertex_manifold == (exp["nm_verts"] == 0)
    if t.is_closed:
        if exp["volume"] is not None:
            assert t.signed_volume == pytest.approx(exp["volume"], rel=1e-6)
        else:  # the README flags only cube-minimal.ply as wound inward
            assert t.signed_volume > 0
    else:
        assert t.signed_volume is None
    assert t.area > 0
    v = np.asarray(vertices)
    np.testing.assert_array_equal(t.bbox, np.stack([v.min(0), v.max(0)]))
    _check_loops(t, *faces)
    # internal consistency of the report
    assert t.euler_characteristic == (t.n_vertices - t.n_unreferenced_vertices) - t.n_edges + t.n_faces
    assert t.n_boundary_edges == sum(1 for c in _edge_counts(*faces).values() if c == 1)
    assert not topology_differences(t, t)


def test_cow_pinch_vertex_and_euler():
    t = topology(*(lambda d: (d["vertices"], _faces(d)))(_load("meshes/cow.obj")))
    assert t.is_closed and t.is_edge_manifold and not t.is_vertex_manifold
    assert t.euler_characteristic == 1 and t.genus is None


def test_truck_orientable_but_inconsistent():
    d = _load("meshes/truck.obj")
    t = topology(d["vertices"], _faces(d))
    assert t.is_orientable and not t.is_consistently_oriented


def test_camelhead_loop_follows_face_winding():
    d = _load("meshes/camelhead.off")
    t = topology(d["vertices"], _faces(d))
    (loop,) = t.boundary_loops
    off, idx = _faces(d)
    half = set()
    for a, b in zip(off[:-1], off[1:]):
        f = idx[a:b].tolist()
        half.update((f[i], f[(i + 1) % len(f)]) for i in range(len(f)))
    loop = loop.tolist()
    assert all((loop[i], loop[(i + 1) % len(loop)]) in half for i in range(len(loop)))


@pytest.mark.serial  # timed: run alone
def test_armadillo_speed():
    d = _load("meshes/armadillo.obj")
    topology(d["vertices"], _faces(d))  # warm up
    start = time.perf_counter()
    t = topology(d["vertices"], _faces(d))
    assert time.perf_counter() - start < 2.0
    assert t.genus == 0 and t.is_closed


@pytest.mark.parametrize("rel", [r for r in sorted(README) if r.endswith((".off", ".ply"))])
def test_against_trimesh(rel):
    trimesh = pytest.importorskip("trimesh")
    d = _load(rel)
    t = topology(d["vertices"], _faces(d))
    m = trimesh.load(DATA / rel, process=False, force="mesh")
    assert len(m.vertices) == t.n_vertices
    assert m.euler_number == t.euler_characteristic  # triangulating quads keeps V - E + F
    assert m.area == pytest.approx(t.area, rel=1e-9)
    assert m.is_watertight == (t.is_closed and t.is_edge_manifold)
    if t.is_closed:
        with np.errstate(all="ignore"):
            assert m.volume == pytest.approx(t.signed_volume, rel=1e-9)


# ============================================================================ synthetic meshes


def _cube(origin=(0.0, 0.0, 0.0), base=0):
    o = np.asarray(origin, dtype=float)
    v = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=float) + o
    # vertex index = x + 2y + 4z; outward quads
    q = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    return v, np.asarray(q) + base


def test_single_triangle():
    t = topology([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    assert (t.n_vertices, t.n_edges, t.n_faces) == (3, 3, 1)
    assert t.euler_characteristic == 1 and t.genus == 0
    assert t.n_boundary_edges == 3 and t.n_boundary_loops == 1
    assert [l.tolist() for l in t.boundary_loops] == [[0, 1, 2]]
    assert not t.is_closed and t.signed_volume is None
    assert t.area == pytest.approx(0.5)
    np.testing.assert_array_equal(t.bbox, [[0, 0, 0], [1, 1, 0]])


def test_tetrahedron_outward():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    f = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    t = topology(v, f)
    assert t.is_closed and t.genus == 0 and t.euler_characteristic == 2
    assert t.is_orientable and t.is_consistently_oriented
    assert t.signed_volume == pytest.approx(1 / 6)
    assert t.area == pytest.approx(1.5 + np.sqrt(3) / 2)
    flipped = topology(v, [r[::-1] for r in f])
    assert flipped.signed_volume == pytest.approx(-1 / 6)
    one_flipped = topology(v, [f[0][::-1]] + f[1:])
    assert one_flipped.is_orientable and not one_flipped.is_consistently_oriented
    assert count_inconsistent_edges([f[0][::-1]] + f[1:]) == 3


def test_torus_4x4():
    n = 4
    R, r = 2.0, 1.0
    a = 2 * np.pi * np.arange(n) / n
    v = np.array(
        [[(R + r * np.cos(q)) * np.cos(p), (R + r * np.cos(q)) * np.sin(p), r * np.sin(q)] for p in a for q in a]
    )
    f = [
        [i * n + j, ((i + 1) % n) * n + j, ((i + 1) % n) * n + (j + 1) % n, i * n + (j + 1) % n]
        for i in range(n)
        for j in range(n)
    ]
    t = topology(v, f)
    assert (t.n_vertices, t.n_edges, t.n_faces) == (16, 32, 16)
    assert t.is_closed and t.euler_characteristic == 0 and t.genus == 1
    assert t.is_orientable and t.is_consistently_oriented and t.n_components == 1


def test_moebius_strip():
    n = 5
    top = list(range(n))
    bot = list(range(n, 2 * n))
    f = [[top[i], top[i + 1], bot[i + 1], bot[i]] for i in range(n - 1)]
    f.append([top[n - 1], bot[0], top[0], bot[n - 1]])  # the half twist
    ang = np.pi * np.arange(n) / n
    v = np.concatenate(
        [
            np.c_[np.cos(2 * ang), np.sin(2 * ang), 0.3 * np.cos(ang)],
            np.c_[np.cos(2 * ang), np.sin(2 * ang), -0.3 * np.cos(ang)],
        ]
    )
    t = topology(v, f)
    assert not t.is_orientable and not t.is_consistently_oriented
    assert t.genus is None
    assert t.euler_characteristic == 0
    assert t.n_boundary_loops == 1 and len(t.boundary_loops[0]) == 2 * n
    assert t.is_edge_manifold and t.is_vertex_manifold


def test_two_cubes_sharing_a_vertex():
    va, fa = _cube()
    vb, fb = _cube(origin=(1, 1, 1), base=8)
    # merge cube B's corner 0 (at (1,1,1)) with cube A's vertex 7
    v = np.concatenate([va, vb[1:]])
    fb = np.where(fb == 8, 7, fb - 1)
    t = topology(v, np.concatenate([fa, fb]))
    assert t.nonmanifold_vertices.tolist() == [7]
    assert not t.is_vertex_manifold and t.is_edge_manifold and t.is_closed
    assert t.n_components == 1  # faces sharing a vertex are connected
    assert t.genus is None and t.euler_characteristic == 3
    assert t.signed_volume == pytest.approx(2.0)


def test_bow_tie():
    v = [[0, 0, 0], [1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0]]
    t = topology(v, [[0, 1, 2], [0, 3, 4]])
    assert t.nonmanifold_vertices.tolist() == [0]
    assert t.n_components == 1 and t.n_boundary_edges == 6 and t.n_boundary_loops == 1
    # fans paired first, then the second triangle's cycle spliced in at the pinch
    assert [l.tolist() for l in t.boundary_loops] == [[0, 3, 4, 0, 1, 2]]
    assert t.genus is None and t.euler_characteristic == 1


def test_edge_shared_by_three_triangles():
    v = [[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1]]
    t = topology(v, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    assert t.nonmanifold_edges.tolist() == [[0, 1]]
    assert not t.is_edge_manifold and t.is_vertex_manifold
    assert t.is_orientable and t.is_consistently_oriented  # face-count-3 edges are not judged
    assert t.genus is None and t.n_edges == 7 and t.euler_characteristic == 1
    # 6 boundary edges, vertices 0 and 1 have 3 each: one component, walked as an open trail
    assert t.n_boundary_edges == 6 and t.n_boundary_loops == 1
    assert len(t.boundary_loops[0]) == 7


def test_degenerate_faces_and_unreferenced_vertex():
    v = np.zeros((6, 3))
    v[:4, :2] = [[0, 0], [1, 0], [1, 1], [0, 1]]
    v[5] = [9, 9, 9]
    # a quad with a repeated corner [0, 1, 2, 2] and a fully degenerate face
    t = topology(v, [[0, 1, 2, 2], [0, 2, 3], [4, 4, 4]])
    assert t.n_edges == 5 and t.n_unreferenced_vertices == 1
    assert t.is_vertex_manifold  # corners 2, 2 of the first face are one fan
    assert t.n_components == 2 and t.n_boundary_loops == 1
    np.testing.assert_array_equal(t.bbox, [[0, 0, 0], [9, 9, 9]])


def test_empty_mesh():
    t = topology(np.zeros((0, 3)), [])
    assert (t.n_vertices, t.n_faces, t.n_edges, t.n_components) == (0, 0, 0, 0)
    assert not t.is_closed and t.genus == 0 and t.area == 0.0
    np.testing.assert_array_equal(t.bbox, np.zeros((2, 3)))
    t = topology([[1, 2, 3]], [])
    assert t.n_unreferenced_vertices == 1 and t.euler_characteristic == 0


def test_mixed_polygons_and_csr_input_agree():
    v, q = _cube()
    tris = [[r[0], r[1], r[2]] for r in q[:3]] + [[r[0], r[2], r[3]] for r in q[:3]]
    polys = [list(r) for r in q[3:]] + tris
    off = np.cumsum([0] + [len(p) for p in polys])
    a = topology(v, polys)
    b = topology(v, (off, np.concatenate(polys)))
    assert a == b and not topology_differences(a, b)
    assert a.is_closed and a.genus == 0 and a.signed_volume == pytest.approx(1.0)


# ============================================================================ Topology class


def _report(vertices, faces) -> Topology:
    """The reference's report as a :class:`Topology` (the class the facade returns)."""
    return Topology(**vars(topology(vertices, faces)))


def test_topology_fields_and_output():
    names = [f.name for f in dataclasses.fields(Topology)]
    assert names == [
        "n_vertices",
        "n_edges",
        "n_faces",
        "n_unreferenced_vertices",
        "n_boundary_edges",
        "n_boundary_loops",
        "boundary_loops",
        "n_components",
        "euler_characteristic",
        "genus",
        "is_closed",
        "is_edge_manifold",
        "is_vertex_manifold",
        "nonmanifold_edges",
        "nonmanifold_vertices",
        "is_orientable",
        "is_consistently_oriented",
        "signed_volume",
        "area",
        "bbox",
    ]
    assert [f.name for f in dataclasses.fields(topology([], []))] == names
    t = _report([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 2], [1, 0, 3], [0, 1, 3]])
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.n_edges = 3
    with pytest.raises(ValueError):
        t.bbox[0, 0] = 5.0  # arrays are read-only
    d = t.to_dict()
    assert list(d) == names
    assert json.loads(json.dumps(d)) == d
    assert d["nonmanifold_edges"] == [[0, 1]]
    text = t.table()
    assert str(t) == text
    for name in names:
        assert name in text
    assert "(0, 1)" in text


def test_topology_differences():
    base = _report([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])
    assert base.boundary_loops[0].tolist() == [0, 1, 2, 3]
    same = dataclasses.replace(base, boundary_loops=[np.array([2, 1, 0, 3])], area=base.area * (1 + 1e-12))
    assert topology_differences(base, same) == []
    assert base != same  # == is exact for floats
    other = dataclasses.replace(
        base,
        boundary_loops=[np.array([0, 2, 1, 3])],
        n_edges=5,
        area=2.0,
        genus=None,
        nonmanifold_vertices=np.array([3]),
    )
    diffs = topology_differences(base, other, labels=("core", "reference"))
    text = "\n".join(diffs)
    assert len(diffs) == 5
    assert "n_edges: core 4 != reference 5" in text
    assert "boundary_loops" in text and "area" in text and "genus" in text
    assert "only in reference: 1 [3]" in text
    bbox = base.bbox.copy()
    bbox[1, 2] += 1e-3
    assert any(d.startswith("bbox") for d in topology_differences(base, dataclasses.replace(base, bbox=bbox)))


# ============================================================================ _faces validation


def test_as_csr_forms():
    off, idx = as_csr(np.array([[0, 1, 2], [2, 1, 3]], dtype=np.int32))
    assert off.dtype == np.int64 and idx.dtype == np.int64
    assert off.tolist() == [0, 3, 6] and idx.tolist() == [0, 1, 2, 2, 1, 3]
    off, idx = as_csr([[0, 1, 2], np.array([0, 2, 3, 4])])
    assert off.tolist() == [0, 3, 7] and idx.tolist() == [0, 1, 2, 0, 2, 3, 4]
    off, idx = as_csr((np.array([0, 3]), np.array([4, 5, 6], dtype=np.uint16)), n_vertices=7)
    assert off.tolist() == [0, 3] and idx.tolist() == [4, 5, 6]
    off, idx = as_csr([])
    assert off.tolist() == [0] and idx.size == 0


@pytest.mark.parametrize(
    "faces, n, message",
    [
        (np.array([[0.0, 1.0, 2.0]]), None, r"integer dtype, got float64 \(float arrays are rejected"),
        ([[0, 1, 2], [0, 1.5, 2]], None, r"face 1 must have an integer dtype"),
        ([[0, 1, 2], [0, 1, 905]], 900, r"^face 1 refers to vertex 905 but there are only 900 vertices$"),
        ([[0, 1, 2], [3, 4, 5], [0, -1, 2]], None, r"^face 2 refers to vertex -1 \(negative"),
        ([[0, 1, 2], [0, 1, 2], [0, 1, 2], [0, 1]], None, r"^face 3 has 2 corners"),
        (np.array([[0, 1]]), None, r"^face 0 has 2 corners"),
        (np.array([0, 1, 2]), None, r"2-D \(m, k\) array.*shape \(3,\)"),
        (np.zeros((1, 3, 1), dtype=int), None, r"shape \(1, 3, 1\)"),
        ((np.array([1, 4]), np.arange(3)), None, r"offsets must start at 0, got offsets\[0\] = 1"),
        ((np.array([0, 3, 2, 6]), np.arange(6)), None, r"offsets\[2\] = 2 < offsets\[1\] = 3"),
        ((np.array([0, 3]), np.arange(4)), None, r"offsets\[-1\] = 3 must equal len\(indices\) = 4"),
        ((np.array([[0, 3]]), np.arange(3)), None, r"offsets must be 1-D"),
        ((np.array([0, 3]), np.arange(3.0)), None, r"indices must have an integer dtype"),
        ((np.array([0, 3, 5, 8]), np.arange(8)), None, r"^face 1 has 2 corners"),
        (
            (np.array([0, 3, 6]), np.array([0, 1, 2, 0, 1, 12])),
            10,
            r"^face 1 refers to vertex 12 but there are only 10",
        ),
    ],
)
def test_as_csr_errors(faces, n, message):
    with pytest.raises(ValueError, match=message):
        as_csr(faces, n)


def test_as_vertices():
    v = as_vertices([[0, 1, 2], [3, 4, 5]])
    assert v.dtype == np.float64 and v.flags.c_contiguous and v.shape == (2, 3)
    assert as_vertices(np.asfortranarray(np.ones((4, 3), np.float32))).flags.c_contiguous
    assert as_vertices([]).shape == (0, 3)
    with pytest.raises(ValueError, match=r"^vertices must have shape \(n, 3\), got \(5, 2\)$"):
        as_vertices(np.zeros((5, 2)))
    bad = np.zeros((6, 3))
    bad[4, 1] = np.nan
    bad[5, 0] = np.inf
    with pytest.raises(ValueError, match=r"^vertex 4 has a non-finite coordinate: \[0.0, nan, 0.0\]$"):
        as_vertices(bad)
    with pytest.raises(ValueError, match=r"real numeric"):
        as_vertices(np.zeros((2, 3), dtype=complex))


def test_topology_validates_input():
    with pytest.raises(ValueError, match="face 0 refers to vertex 3 but there are only 3 vertices"):
        topology(np.zeros((3, 3)), [[0, 1, 3]])


# ============================================================================ readers


def test_read_obj(tmp_path):
    p = tmp_path / "a.obj"
    p.write_text(
        "# comment\n"
        "mtllib x.mtl\no thing\ng group\ns 1\nusemtl m\n"
        "v 0 0 0\nv 1 0 0  # trailing comment\nv 1 1 0\n"
        "v 0 1 \\\n 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1 0.5\n"
        "vn 0 0 1\n"
        "f 1/1/1 2/2/1 3/3/1\n"
        "f -4//-1 -2//1 -1//1\n"
        "f 1 3 \\\n 4\n"
        "t crease 2/1/0 0 1 4.0\n"
        "l 1 2\n"
    )
    d = read_obj(p)
    np.testing.assert_array_equal(d["vertices"], [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    assert d["offsets"].tolist() == [0, 3, 6, 9]
    assert d["indices"].tolist() == [0, 1, 2, 0, 2, 3, 0, 2, 3]
    assert d["texcoords"].shape == (3, 3) and d["texcoords"][2].tolist() == [1, 1, 0.5]
    assert d["corner_texcoords"].tolist() == [0, 1, 2, -1, -1, -1, -1, -1, -1]
    assert d["corner_normals"].tolist() == [0, 0, 0, 0, 0, 0, -1, -1, -1]
    assert d["normals"].tolist() == [[0, 0, 1]]
    assert d["tags"] == ["t crease 2/1/0 0 1 4.0"]
    assert "vertex_colors" not in d


def test_read_obj_colors_and_errors(tmp_path):
    p = tmp_path / "c.obj"
    p.write_text("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nf 1 2 3\n")
    assert read_obj(p)["vertex_colors"].tolist() == [[255, 0, 0], [0, 255, 0], [0, 0, 128]]
    for body, line, what in [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", 4, "bad vertex index 'x'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "vertex index 4 out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", 4, "index 0 is invalid"),
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", 3, "face has 2 corners"),
        ("v 0 0\n", 1, "'v' needs 3, 4 or 6 numbers"),
        ("v 0 0 a\n", 1, "bad number"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/4 2 3\n", 4, "texcoord index 4 out of range"),
    ]:
        p.write_text(body)
        with pytest.raises(ValueError, match=rf"c\.obj:{line}: .*{what}"):
            read_obj(p)


def test_read_off(tmp_path):
    p = tmp_path / "a.off"
    p.write_text("OFF\r\n# comment\r\n4 2 0\r\n0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n3 0 1 2\r\n3 0 2 3 255 0 0\r\n")
    d = read_off(p)
    assert d["vertices"].shape == (4, 3) and d["indices"].tolist() == [0, 1, 2, 0, 2, 3]
    p.write_text("COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n4 0 1 2 2\n")
    d = read_off(p)
    assert d["vertex_colors"].tolist() == [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255]]
    assert d["offsets"].tolist() == [0, 4]
    p.write_text("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 5\n")
    with pytest.raises(ValueError, match=r"a\.off:6: face 0 refers to vertex 5 but there are only 3"):
        read_off(p)
    p.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(ValueError, match="expected 3 vertices"):
        read_off(p)


_PLY_V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]])
_PLY_F = [[0, 3, 2, 1], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]


def _write_ply(path, fmt, list_name="vertex_indices", ct="uchar", it="int", faces=_PLY_F):
    header = (
        f"ply\nformat {fmt} 1.0\ncomment test\nelement vertex {len(_PLY_V)}\n"
        "property double x\nproperty double y\nproperty double z\n"
        "property float nx\nproperty float ny\nproperty float nz\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
        f"element face {len(faces)}\nproperty list {ct} {it} {list_name}\n"
        "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
    )
    colors = (np.arange(len(_PLY_V) * 4).reshape(-1, 4) * 10) % 256
    codes = {"uchar": "B", "int": "i", "uint": "I", "ushort": "H", "short": "h"}
    if fmt == "ascii":
        body = "".join(" ".join(map(str, list(v) + [0, 0, 1] + list(c))) + "\n" for v, c in zip(_PLY_V, colors))
        body += "".join(f"{len(f)} {' '.join(map(str, f))}\n" for f in faces) + "0 1\n"
        path.write_bytes(header.encode() + body.encode())
    else:
        bo = "<" if fmt == "binary_little_endian" else ">"
        body = b"".join(struct.pack(bo + "dddfffBBBB", *v, 0, 0, 1, *c) for v, c in zip(_PLY_V, colors))
        body += b"".join(struct.pack(bo + codes[ct] + codes[it] * len(f), len(f), *f) for f in faces)
        body += struct.pack(bo + "ii", 0, 1)
        path.write_bytes(header.encode() + body)
    return colors


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
@pytest.mark.parametrize("list_name, ct, it", [("vertex_indices", "uchar", "int"), ("vertex_index", "ushort", "uint")])
def test_read_ply(tmp_path, fmt, list_name, ct, it):
    p = tmp_path / "a.ply"
    colors = _write_ply(p, fmt, list_name, ct, it)
    d = read_ply(p)
    np.testing.assert_array_equal(d["vertices"], _PLY_V)
    assert d["vertex_normals"].tolist() == [[0, 0, 1]] * 5
    assert d["vertex_colors"].dtype == np.uint8 and d["vertex_colors"].tolist() == colors.tolist()
    assert d["offsets"].tolist() == [0, 4, 7, 10, 13, 16]
    assert d["indices"].tolist() == [i for face in _PLY_F for i in face]
    t = topology(d["vertices"], _faces(d))
    assert t.is_closed and t.genus == 0 and t.signed_volume == pytest.approx(1 / 3)


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian"])
def test_read_ply_fixed_size_faces_and_errors(tmp_path, fmt):
    p = tmp_path / "t.ply"
    tris = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [0, 2, 1], [0, 3, 2]]
    _write_ply(p, fmt, faces=tris)
    d = read_ply(p)
    assert d["offsets"].tolist() == list(range(0, 19, 3)) and d["indices"].tolist() == [
        i for face in tris for i in face
    ]
    _write_ply(p, fmt, faces=[[0, 1, 9]])
    with pytest.raises(ValueError, match="face 0 refers to vertex 9 but there are only 5 vertices"):
        read_ply(p)
    p.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n")
    with pytest.raises(ValueError, match=r"t\.ply:4: unknown PLY property type 'quad'"):
        read_ply(p)


def test_read_stl_ascii_and_binary(tmp_path):
    tris = np.array([[[0, 0, 0], [0, 1, 0], [1, 0, 0]], [[0, 0, 0], [1, 0, 0], [0, 0, 1]]], dtype=np.float32)
    normals = np.array([[0, 0, -1], [0, -1, 0]], dtype=np.float32)
    text = (
        "solid t\n"
        + "".join(
            f"  facet normal {' '.join(map(str, n))}\n    outer loop\n"
            + "".join(f"      vertex {' '.join(map(str, v))}\n" for v in tri)
            + "    endloop\n  endfacet\n"
            for n, tri in zip(normals.tolist(), tris.tolist())
        )
        + "endsolid t\n"
    )
    (tmp_path / "a.stl").write_text(text)
    header = b"solid but actually binary".ljust(80, b" ")
    body = b"".join(n.tobytes() + t.tobytes() + b"\0\0" for n, t in zip(normals, tris))
    (tmp_path / "b.stl").write_bytes(header + struct.pack("<I", 2) + body)
    for name in ("a.stl", "b.stl"):
        d = read_mesh(tmp_path / name)
        np.testing.assert_array_equal(d["vertices"], tris.reshape(-1, 3))
        np.testing.assert_array_equal(d["facet_normals"], normals)
        assert d["offsets"].tolist() == [0, 3, 6] and d["indices"].tolist() == list(range(6))
    (tmp_path / "c.stl").write_text("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n")
    with pytest.raises(ValueError, match=r"c\.stl:4: bad vertex line"):
        read_stl(tmp_path / "c.stl")


def test_read_mesh_dispatch(tmp_path):
    (tmp_path / "x.OBJ").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert read_mesh(tmp_path / "x.OBJ")["indices"].tolist() == [0, 1, 2]
    with pytest.raises(ValueError, match=r"unsupported mesh file extension '.3ds'"):
        read_mesh(tmp_path / "x.3ds")


def test_shared_ply_and_stl_readers_agree_with_off():
    # cube1Binary.stl is the same surface as cube1.off
    off = _load("meshes/cube1.off")
    stl = _load("meshes/cube1Binary.stl")
    welded_v, (_, welded_i) = _weld_exact(stl)
    assert len(welded_v) == len(off["vertices"])
    a = topology(off["vertices"], _faces(off))
    b = topology(welded_v, (stl["offsets"], welded_i))
    assert a.area == pytest.approx(b.area, rel=1e-6)
    assert a.signed_volume == pytest.approx(b.signed_volume, rel=1e-6)
