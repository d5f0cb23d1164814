# Past 800 lines for a reason: one test file per area, and csg's sections (exact self-intersection
# tests, the Booleans, clean output, the CSG tree, Nef output) share the cube, volume and
# clean-solid helpers defined along the way.
"""shapekit.csg: exact self-intersection tests against constructions with known answers, the
Booleans against exact volumes and manifold3d, clean output, the CSG tree and the Nef engine."""

import numpy as np
import pytest

import shapekit
from conftest import grid, run_isolated, shared_path
from shapekit import _cgal, csg, primitives
from shapekit.reference.io import read_mesh


def test_cgal_is_debian_12s():
    assert csg.cgal_version().startswith("5.5")


def test_closed_scan_does_not_self_intersect():
    data = read_mesh(shared_path("meshes", "bunny.off"))
    mesh = shapekit.Mesh(data["vertices"], (data["offsets"], data["indices"]))
    assert csg.self_intersections(mesh).shape == (0, 2)


def test_two_crossing_triangles():
    # Triangle 1 pierces triangle 0 through its interior; they share no vertex.
    vertices = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0.5, 0.5, -1], [0.5, 0.5, 1], [1.5, 1.5, 0.0]], float)
    mesh = shapekit.Mesh(vertices, [[0, 1, 2], [3, 4, 5]])
    assert csg.self_intersections(mesh).tolist() == [[0, 1]]


def test_folded_grid_intersects_where_folded():
    vertices, faces = grid(2, 1)
    # Lift the far column of vertices back over the grid so its triangles cut the first column's.
    vertices[vertices[:, 0] == 2] = [[-0.5, 0, 0.5], [-0.5, 1, -0.5]]
    pairs = csg.self_intersections(shapekit.Mesh(vertices, faces))
    assert len(pairs) > 0 and (pairs[:, 0] < pairs[:, 1]).all()


@pytest.mark.parametrize(
    "fourth, meet",
    [
        ([0.5, 1.0, 0.0], True),  # shared edge (0, 1), the second triangle folded onto the first
        ([0.5, -1.0, 0.0], False),  # shared edge, flat: the two lie side by side in one plane
        ([0.5, 1.0, 1e-9], False),  # shared edge, folded but off the plane: they meet along the edge only
    ],
)
@pytest.mark.parametrize("scale", [1.0, 1e-160, 1e150])  # products that underflow or overflow: exact predicates
def test_triangles_sharing_an_edge(fourth, meet, scale):
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0.5, 2, 0], fourth], float) * scale
    pairs = csg.self_intersections(shapekit.Mesh(vertices, [[0, 1, 2], [1, 0, 3]]))
    assert pairs.tolist() == ([[0, 1]] if meet else [])


@pytest.mark.parametrize(
    "c, d, meet",
    [
        ([1, 0.2, 0], [1, 0.6, 0], True),  # shared corner, the second inside the first's plane and angle
        ([1, 0.2, -1], [1, 0.6, 1], True),  # shared corner, the second's far edge pierces the first
        ([1, 0.2, 0.5], [1, 0.6, 1], False),  # shared corner, the second above the first's plane
        ([-1, -0.2, 0], [-1, -0.6, 0], False),  # shared corner, coplanar, pointing away
    ],
)
@pytest.mark.parametrize("scale", [1.0, 1e-160, 1e150])
def test_triangles_sharing_a_corner(c, d, meet, scale):
    vertices = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], c, d], float) * scale
    pairs = csg.self_intersections(shapekit.Mesh(vertices, [[0, 1, 2], [0, 3, 4]]))
    assert pairs.tolist() == ([[0, 1]] if meet else [])


_FLAT_PAIRS = [
    ([[0, 0], [2, 0], [0, 2]], [[0.5, 0.5], [3, 0.5], [0.5, 3]], True),  # overlapping
    ([[0, 0], [2, 0], [0, 2]], [[3, 3], [5, 3], [3, 5]], False),  # apart
    ([[0, 0], [2, 0], [0, 2]], [[1, 1], [3, 1], [1, 3]], True),  # a corner on the other's edge
    ([[0, 0], [-1, 5], [-1, -5]], [[0.1, 0], [1.1, 5], [1.1, -5]], False),  # tip to tip, a gap between
    ([[0, 0], [-1, 5], [-1, -5]], [[0, 0], [1.1, 5], [1.1, -5]], True),  # tip to tip, touching
    ([[0, 0], [4, 0], [0, 4]], [[0.5, 0.5], [1, 0.5], [0.5, 1]], True),  # one inside the other
    ([[0, 0], [2, 0], [1, 1.8]], [[0, 1.2], [2, 1.2], [1, -0.6]], True),  # edges crossing, no corner inside
    ([[0, 0], [1, 0], [0, 1]], [[1, 1], [2, 1], [1, 2]], False),  # corner to corner, a gap along the diagonal
]


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("first, second, meet", _FLAT_PAIRS)
def test_coplanar_triangles_in_an_axis_plane(first, second, meet, axis):
    """Two triangles with no shared vertex in one plane x_axis = 0.3 (decided in that plane's
    two coordinates) meet as plane geometry says; the same pair with the second lifted off the
    plane by 1e-9 does not meet."""
    flat = np.array(first + second, float)
    vertices = np.insert(flat, axis, 0.3, axis=1)
    pairs = csg.self_intersections(shapekit.Mesh(vertices, [[0, 1, 2], [3, 4, 5]]))
    assert pairs.tolist() == ([[0, 1]] if meet else [])
    vertices[3:, axis] += 1e-9
    assert csg.self_intersections(shapekit.Mesh(vertices, [[0, 1, 2], [3, 4, 5]])).tolist() == []


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize(
    "c, d, meet",
    [
        ([1, 0.2], [1, 0.6], True),  # inside the first's angle at the shared corner
        ([-1, -0.2], [-1, -0.6], False),  # pointing away
        ([1, 0], [1, -1], True),  # along the first's edge from the shared corner
        ([-1, 0], [-1, -1], False),  # along that edge's line, the other way
        ([3, -1], [1, 3], True),  # the first inside the second's angle
    ],
)
def test_coplanar_triangles_sharing_a_corner_in_an_axis_plane(c, d, meet, axis):
    flat = np.array([[0, 0], [2, 0], [2, 1], c, d], float)
    vertices = np.insert(flat, axis, -1.7, axis=1)
    pairs = csg.self_intersections(shapekit.Mesh(vertices, [[0, 1, 2], [0, 3, 4]]))
    assert pairs.tolist() == ([[0, 1]] if meet else [])


def _orient2(p, q, r):
    return int(np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])))


def _on_or_inside(x, tri):
    turns = {_orient2(tri[i], tri[(i + 1) % 3], x) for i in range(3)} - {0}
    return len(turns) <= 1


def _segments_meet(p, q, r, s):
    o = [_orient2(p, q, r), _orient2(p, q, s), _orient2(r, s, p), _orient2(r, s, q)]
    if o[0] * o[1] < 0 and o[2] * o[3] < 0:
        return True

    def on(a, b, x):  # x on the closed segment ab, given collinear
        return min(a[0], b[0]) <= x[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= x[1] <= max(a[1], b[1])

    return any(
        o[k] == 0 and on(*seg, x) for k, (seg, x) in enumerate([((p, q), r), ((p, q), s), ((r, s), p), ((r, s), q)])
    )


def _flat_meet(t, u, shared_corner):
    """Plane geometry on integer corners: closed triangles t and u share a point (beyond their
    common corner t[0] == u[0] if ``shared_corner``): a corner of one (other than the common one)
    on or inside the other, or two edges (not both at the common corner) that meet."""
    corners = range(1, 3) if shared_corner else range(3)
    if any(_on_or_inside(t[i], u) for i in corners) or any(_on_or_inside(u[i], t) for i in corners):
        return True
    edges = [(0, 1), (1, 2), (2, 0)]
    return any(
        _segments_meet(t[a], t[b], u[c], u[d])
        for a, b in edges
        for c, d in edges
        if not (shared_corner and 0 in (a, b) and 0 in (c, d))
    )


@pytest.mark.parametrize("shared_corner", [False, True])
def test_random_flat_triangle_pairs_against_plane_geometry(shared_corner):
    """Random triangles with corners on a 5 x 5 integer grid (many collinear, touching and
    coincident cases) in the axis planes: csg.self_intersections finds exactly the pairs that
    integer plane geometry says meet."""
    rng = np.random.default_rng(11 + shared_corner)
    tried = 0
    while tried < 300:
        flat = rng.integers(0, 5, size=(6, 2))
        if shared_corner:
            flat[3] = flat[0]
        t, u = flat[:3].tolist(), flat[3:].tolist()
        if _orient2(*t) == 0 or _orient2(*u) == 0:
            continue
        tried += 1
        axis = tried % 3
        vertices = np.insert(flat * 0.25 - 0.375, axis, 0.625, axis=1)
        faces = [[0, 1, 2], [0, 4, 5]] if shared_corner else [[0, 1, 2], [3, 4, 5]]
        found = csg.self_intersections(shapekit.Mesh(vertices, faces)).tolist()
        assert found == ([[0, 1]] if _flat_meet(t, u, shared_corner) else []), (t, u, axis)


def test_box_faces_self_intersection_free_and_a_dent_found():
    """A 20k-face box (flat grids on six axis planes) has no self-intersections; pushing one
    vertex of a face's grid through the opposite face is found."""
    box = primitives.box(0.8, resolution=41)
    assert csg.self_intersections(box).shape == (0, 2)
    dented = box.vertices.copy()
    top = np.flatnonzero((dented[:, 2] == 0.4) & (np.abs(dented[:, 0]) < 0.3) & (np.abs(dented[:, 1]) < 0.3))[0]
    dented[top, 2] = -0.5  # through the bottom face
    assert len(csg.self_intersections(shapekit.Mesh(dented, box.faces))) > 0


def test_large_triangle_through_a_fine_grid():
    # One triangle far larger than the others (tested against all, outside the grid of boxes)
    # crosses a 40 x 40 grid of spacing 0.5 along the line x = 10.25: it meets the faces that
    # line cuts.
    vertices, faces = grid(40, 40)
    vertices = vertices * 0.5
    n = len(vertices)
    big = np.array([[10.25, -5, -1], [10.25, 50, -1], [10.25, 5, 30]], float)
    mesh = shapekit.Mesh(np.vstack([vertices, big]), np.vstack([faces, [[n, n + 1, n + 2]]]))
    pairs = csg.self_intersections(mesh)
    xs = vertices[faces][:, :, 0]
    expected = np.flatnonzero((xs.min(axis=1) < 10.25) & (xs.max(axis=1) > 10.25))
    assert len(expected) == 80  # the quad column x in [10, 10.5], two triangles per quad
    assert pairs.tolist() == [[f, len(faces)] for f in expected]


def test_tiny_and_large_triangles_together():
    # 3000 triangles of size 1e-7 beside a 30 x 30 grid of unit quads (the grid of boxes takes
    # cells of the tiny ones' size, then grows them so the grid's triangles are not all tested
    # against all): only the one tiny triangle that pierces the grid meets anything.
    vertices, faces = grid(30, 30)
    tiny = np.array([[0, 0, 0], [1e-7, 0, 0], [0, 1e-7, 0]], float)
    offsets = np.stack([np.linspace(0.3, 29.7, 3000), np.full(3000, 15.3), np.full(3000, 2.0)], axis=1)
    offsets[1234] = [12.3, 15.3, -0.5e-7]  # this one stands across z = 0, over the grid
    tiny_vertices = (offsets[:, None, :] + tiny[None] @ np.array([[1, 0, 0], [0, 0, 1], [0, 1, 0]])).reshape(-1, 3)
    n = len(vertices)
    mesh = shapekit.Mesh(np.vstack([vertices, tiny_vertices]), np.vstack([faces, n + np.arange(9000).reshape(-1, 3)]))
    pairs = csg.self_intersections(mesh)
    assert pairs[:, 1].tolist() == [len(faces) + 1234] * len(pairs) and len(pairs) >= 1
    xs, ys = vertices[faces][:, :, 0], vertices[faces][:, :, 1]
    for f in pairs[:, 0]:
        assert xs[f].min() <= 12.3 <= xs[f].max() and ys[f].min() <= 15.3 <= ys[f].max()


def test_many_piercing_triangles_across_the_grid_of_cells():
    # 700 small triangles standing across z = 0, each in the lower-right triangle of its own quad
    # of a 90 x 90 grid: the candidates span thousands of cells (tested in parallel chunks), and
    # each small triangle meets exactly the grid face it pierces.
    nx = ny = 90
    vertices, faces = grid(nx, ny)
    rng = np.random.default_rng(7)
    quads = rng.choice(nx * ny, size=700, replace=False)
    i, j = quads // ny, quads % ny
    centre = np.stack([i + 0.7, j + 0.2, np.zeros(len(quads))], axis=1)
    corners = np.array([[0, 0, -0.1], [0.05, 0, 0.1], [0, 0.05, 0.1]])
    small = (centre[:, None, :] + corners[None]).reshape(-1, 3)
    n = len(vertices)
    mesh = shapekit.Mesh(np.vstack([vertices, small]), np.vstack([faces, n + np.arange(3 * len(quads)).reshape(-1, 3)]))
    expected = sorted([int(q), len(faces) + k] for k, q in enumerate(quads))  # face q is the quad's (a, b, c)
    assert csg.self_intersections(mesh).tolist() == expected


def _pairs(mesh, use_patches=True):
    faces = np.asarray(mesh.faces, np.int32)
    offsets = np.arange(0, faces.size + 1, 3, dtype=np.int32)
    return _cgal.csg.self_intersecting_face_pairs(mesh.vertices, offsets, faces.ravel(), use_patches=use_patches)


def _helical_ramp(crossing=False):
    """A ramp of 6 x 90 quads winding one and a half times round the z axis (60 quads a turn,
    so that a patch of the self-intersection test could cover more than a turn), rising 0.1 a
    radian; or, ``crossing``, tilted about the radius 1.5 more on each turn, so that the turns
    above one another cross there. Triangle f lies at angular step (f % 540) % 90."""
    r, t = np.meshgrid(np.linspace(1, 2, 7), np.linspace(0, 3 * np.pi, 91), indexing="ij")
    z = 0.2 * t * (r - 1.5) if crossing else 0.1 * t
    vertices = np.stack([r * np.cos(t), r * np.sin(t), z], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(6), np.arange(90), indexing="ij")
    a = (i * 91 + j).ravel()
    b, c, d = a + 91, a + 92, a + 1
    return shapekit.Mesh(vertices, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]))


def test_pairs_inside_injective_patches_need_no_test():
    """Pairs of triangles within a patch proven to project injectively are not tested; the pairs
    found are the same as with every candidate tested, on meshes whose patches must be refused or
    grown smaller (ramps whose turns lie above one another, crossing or not; crumpled and dented
    spheres) and on clean ones (a sphere, a box, a grid)."""
    sphere = primitives.uv_sphere(1.0, resolution=64)
    dented = sphere.vertices.copy()
    # The top pushed down through the bottom, crossing it where the height was 0.4.
    dented[:, 2] = np.where(dented[:, 2] > 0, 0.2 - 1.5 * dented[:, 2], dented[:, 2])
    vertices, faces = grid(40, 40)
    rng = np.random.default_rng(7)
    # Moved at random by up to about its edge length (0.1), the sphere folds and crosses itself.
    crumpled = [
        shapekit.Mesh(sphere.vertices + amplitude * rng.standard_normal(sphere.vertices.shape), sphere.faces)
        for amplitude in (0.003, 0.01, 0.03, 0.1)
    ]
    cases = {
        "ramp": (_helical_ramp(), False),
        "crossing ramp": (_helical_ramp(crossing=True), True),
        "dented sphere": (shapekit.Mesh(dented, sphere.faces), True),
        "sphere": (sphere, False),
        "box": (primitives.box(0.8, resolution=20), False),
        "grid": (shapekit.Mesh(vertices, faces), False),
        **{f"crumpled {k}": (mesh, None) for k, mesh in enumerate(crumpled)},
    }
    crumpled_pairs = 0
    for name, (mesh, meets) in cases.items():
        assert mesh.n_faces >= 1024, name  # below that the test takes no patches
        found = _pairs(mesh)
        np.testing.assert_array_equal(found, _pairs(mesh, use_patches=False), err_msg=name)
        if meets is None:
            crumpled_pairs += len(found)
        else:
            assert (len(found) > 0) == meets, (name, len(found))
    assert crumpled_pairs > 0


def test_crossing_ramp_pairs_lie_on_the_crossing():
    # The two turns above one another cross where their heights agree, at radius 1.5: every
    # pair found joins a triangle of each turn (60 angular steps apart), both beside that radius.
    ramp = _helical_ramp(crossing=True)
    pairs = _pairs(ramp)
    assert len(pairs) > 0
    centre = ramp.vertices[ramp.faces].mean(axis=1)
    assert (np.abs(np.hypot(centre[pairs, 0], centre[pairs, 1]) - 1.5) < 0.2).all()
    step = (np.arange(ramp.n_faces) % 540) % 90
    assert (np.abs(np.abs(step[pairs[:, 0]] - step[pairs[:, 1]]) - 60) <= 1).all()


def test_injective_patches_on_the_shared_meshes():
    for name in ("armadillo.obj", "bunny.off", "fertility.off", "rocker-arm.obj", "homer.obj"):
        mesh = shapekit.load(shared_path("meshes", name))
        if mesh.is_triangle_mesh:
            np.testing.assert_array_equal(_pairs(mesh), _pairs(mesh, use_patches=False), err_msg=name)


def test_polygons_are_refused(cube_quads):
    with pytest.raises(ValueError, match="face 0 has 4 corners"):
        csg.self_intersections(shapekit.Mesh(*cube_quads))


# ---------------------------------------------------------------- Boolean operations


def _cube(origin=(0.0, 0.0, 0.0), size=1.0):
    """An axis-aligned cube as 12 outward triangles; vertex i is at origin + size * (i&1, i>>1&1, i>>2&1)."""
    corners = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], float)
    faces = [
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ]
    return shapekit.Mesh(np.asarray(origin, float) + size * corners, faces)


def _volume(mesh):
    return mesh.topology().signed_volume


def _assert_clean_solid(mesh):
    t = mesh.topology()
    assert mesh.is_triangle_mesh
    assert t.is_closed and t.is_edge_manifold and t.genus == 0
    assert csg.self_intersections(mesh).shape == (0, 2)


def _sphere_pair(level=3):
    a = primitives.icosphere(level, radius=1, center=(0, 0, 0))
    b = primitives.icosphere(level, radius=1, center=(0.7, 0.3, 0.2))
    return a, b


def test_cube_pair_volumes_are_exact():
    a, b = _cube(), _cube((0.5, 0.5, 0.5))
    assert _volume(a) == pytest.approx(1.0, rel=1e-15)
    inter, uni, diff = csg.intersection(a, b), csg.union(a, b), csg.difference(a, b)
    assert _volume(inter) == pytest.approx(0.125, rel=1e-12)
    assert _volume(uni) == pytest.approx(1.875, rel=1e-12)
    assert _volume(diff) == pytest.approx(0.875, rel=1e-12)
    for result in (inter, uni, diff):
        _assert_clean_solid(result)
    # The intersection is the cube [0.5, 1]^3: its corners come back exactly.
    assert inter.vertices.min(axis=0).tolist() == [0.5, 0.5, 0.5]
    assert inter.vertices.max(axis=0).tolist() == [1.0, 1.0, 1.0]


def test_sphere_pair_inclusion_exclusion():
    a, b = _sphere_pair()
    uni, inter, diff = csg.union(a, b), csg.intersection(a, b), csg.difference(a, b)
    va, vb = _volume(a), _volume(b)
    assert _volume(uni) + _volume(inter) == pytest.approx(va + vb, rel=1e-9)
    assert _volume(diff) == pytest.approx(va - _volume(inter), rel=1e-9)
    assert 0 < _volume(inter) < min(va, vb) < max(va, vb) < _volume(uni)
    for result in (uni, inter, diff):
        _assert_clean_solid(result)


def test_inputs_are_not_modified():
    a, b = _sphere_pair(1)
    before = a.vertices.copy(), a.faces.copy(), b.vertices.copy(), b.faces.copy()
    csg.union(a, b)
    after = a.vertices, a.faces, b.vertices, b.faces
    assert all(np.array_equal(x, y) for x, y in zip(before, after))


def _manifold_result(manifold3d, mesh, other, op):
    def solid(m):
        if hasattr(manifold3d, "Mesh64"):
            data = manifold3d.Mesh64(
                vert_properties=np.ascontiguousarray(m.vertices, np.float64),
                tri_verts=np.ascontiguousarray(m.faces, np.uint64),
            )
        else:
            data = manifold3d.Mesh(
                vert_properties=np.ascontiguousarray(m.vertices, np.float32),
                tri_verts=np.ascontiguousarray(m.faces, np.uint32),
            )
        return manifold3d.Manifold(data)

    x, y = solid(mesh), solid(other)
    return {"union": x + y, "difference": x - y, "intersection": x ^ y}[op]


def _manifold_volume(manifold3d, mesh, other, op):
    return _manifold_result(manifold3d, mesh, other, op).volume()


@pytest.mark.parametrize("op", ["union", "difference", "intersection"])
def test_matches_manifold3d(op):
    manifold3d = pytest.importorskip("manifold3d")
    a, b = _sphere_pair()
    result = getattr(csg, op)(a, b)
    assert _volume(result) == pytest.approx(_manifold_volume(manifold3d, a, b, op), rel=1e-6)
    assert result.topology().area == pytest.approx(_manifold_result(manifold3d, a, b, op).surface_area(), rel=1e-6)


def test_open_operand_is_refused():
    a = primitives.icosphere(2)
    open_b = shapekit.Mesh(a.vertices.copy(), a.faces[1:])
    with pytest.raises(ValueError, match="operand b is not closed: 3 boundary edges"):
        csg.union(a, open_b)
    with pytest.raises(ValueError, match="operand a is not closed"):
        csg.difference(open_b, a)


def test_inward_operand_is_refused():
    a = primitives.icosphere(2)
    inward = shapekit.Mesh(a.vertices.copy(), a.faces[:, ::-1])
    with pytest.raises(ValueError, match="operand b is inward-oriented"):
        csg.intersection(a, inward)


def test_self_intersecting_operand_is_refused():
    a = _cube()
    b = shapekit.Mesh(
        np.vstack([_cube().vertices, _cube((0.5, 0.5, 0.5)).vertices]), np.vstack([_cube().faces, _cube().faces + 8])
    )
    with pytest.raises(ValueError, match="operand b is self-intersecting"):
        csg.union(a, b)


def test_checked_operands_and_clean_results_are_not_checked_again():
    from shapekit.csg.operands import _known_valid as known_valid
    from shapekit.csg.operands import _points_digest

    def _known_valid(mesh):
        return known_valid(mesh, _points_digest(mesh))

    a, b = _sphere_pair()
    union = csg.union(a, b)
    assert _known_valid(a) and _known_valid(b) and _known_valid(union)
    # A chain reads the known-valid result as the full checks would: the same arrays.
    cutter = _cube((-0.4, -0.4, -2.0), 0.8)
    chained = csg.difference(union, cutter)
    unrecorded = union.copy()
    unrecorded._valid_operand = None
    fresh = csg.difference(unrecorded, cutter)
    np.testing.assert_array_equal(chained.vertices, fresh.vertices)
    np.testing.assert_array_equal(chained.faces, fresh.faces)
    assert _known_valid(unrecorded) and _known_valid(chained)
    # Points moved in place are checked again: vertex 0 pulled through the sphere crosses it.
    a.vertices[0] *= -1.5
    with pytest.raises(ValueError, match="operand a is self-intersecting"):
        csg.union(a, b)
    with pytest.raises(ValueError, match="operand is self-intersecting"):
        csg.ExactSolid(a)
    # Not recorded: unchecked calls, touching halves of a symmetric difference, autorefined operands.
    c, d = _sphere_pair()
    assert not _known_valid(csg.union(c, d, check=False)) and not _known_valid(c)
    assert not _known_valid(csg.symmetric_difference(c, d))
    crossing = shapekit.Mesh(
        np.vstack([_cube().vertices, _cube((0.5, 0.5, 0.5)).vertices]), np.vstack([_cube().faces, _cube().faces + 8])
    )
    csg.union(_cube((3, 0, 0)), crossing, self_intersecting="autorefine")
    assert not _known_valid(crossing)


def test_polygon_operand_is_refused(cube_quads):
    with pytest.raises(ValueError, match=r"operand a is not a triangle mesh.*triangulate"):
        csg.union(shapekit.Mesh(*cube_quads), _cube())


def test_disjoint_operands():
    a, b = _cube(), _cube((3, 0, 0))
    assert csg.intersection(a, b).n_faces == 0
    assert _volume(csg.union(a, b)) == pytest.approx(2.0, rel=1e-12)
    assert _volume(csg.difference(a, b)) == pytest.approx(1.0, rel=1e-12)


def test_apart_operands_skip_the_engines_and_stay_usable():
    a, far, near = csg.ExactSolid(_cube()), csg.ExactSolid(_cube((5, 0, 0))), csg.ExactSolid(_cube((0.5, 0, 0)))
    pair = a | far  # boxes apart: both shells side by side, exact
    assert pair.volume == 2.0 and pair.is_manifold and pair.n_faces == 24
    assert (a & far).is_empty and (a - far).volume == 1.0 and (a ^ far).volume == 2.0
    chained = pair | near  # corefinement on a two-component mesh
    assert chained.engine == "corefine" and chained.volume == pytest.approx(2.5, rel=1e-15)
    t = chained.to_mesh().topology()
    assert t.is_closed and t.n_components == 2


def test_unknown_op_is_refused():
    a = _cube()
    with pytest.raises(ValueError, match="op must be"):
        _cgal.csg.boolean(a.vertices, a.face_offsets, a.face_indices, a.vertices, a.face_offsets, a.face_indices, "xor")


def test_mesh_operators_are_the_boolean_operations():
    from shapekit.primitives import icosphere

    a, b = icosphere(2), icosphere(2, center=(0.5, 0, 0))
    for operator, function in (
        (a | b, csg.union(a, b)),
        (a - b, csg.difference(a, b)),
        (a & b, csg.intersection(a, b)),
    ):
        assert operator.topology().signed_volume == function.topology().signed_volume


# ---------------------------------------------------------------- symmetric difference, engines


def test_symmetric_difference_of_cubes():
    a, b = _cube(), _cube((0.5, 0.5, 0.5))
    for engine in ("corefine", "nef", "auto"):
        result = csg.symmetric_difference(a, b, engine=engine)
        assert _volume(result) == pytest.approx(1.75, rel=1e-12), engine
        assert result.topology().is_closed
    assert _volume(a ^ b) == pytest.approx(1.75, rel=1e-12)


def test_symmetric_difference_of_spheres_matches_inclusion_exclusion():
    a, b = _sphere_pair()
    sym = _volume(a ^ b)
    assert sym == pytest.approx(_volume(a) + _volume(b) - 2 * _volume(a & b), rel=1e-9)


@pytest.mark.parametrize("op", ["union", "difference", "intersection"])
def test_nef_engine_agrees_with_corefinement(op):
    a, b = _sphere_pair(2)
    core = getattr(csg, op)(a, b, engine="corefine")
    nef = getattr(csg, op)(a, b, engine="nef")
    assert _volume(nef) == pytest.approx(_volume(core), rel=1e-12)
    assert nef.topology().is_closed and nef.topology().is_edge_manifold


@pytest.mark.parametrize("op", ["union", "difference", "intersection", "symmetric_difference"])
def test_one_shot_boolean_equals_the_exact_solid_chain(op):
    # The two-mesh Boolean hands the operands' own meshes to the corefinement; ExactSolid
    # copies them (they stay usable): the rounded results are the same arrays, and the volume
    # is manifold3d's.
    a, b = _sphere_pair(3)
    one_shot = getattr(csg, op)(a, b)
    x, y = csg.ExactSolid(a), csg.ExactSolid(b)
    chained = x.boolean(y, op).to_mesh()
    assert np.array_equal(one_shot.vertices, chained.vertices) and np.array_equal(one_shot.faces, chained.faces)
    assert x.volume == pytest.approx(_volume(a), rel=1e-12) and x.n_faces == a.n_faces  # operands unchanged
    manifold3d = pytest.importorskip("manifold3d")
    if op != "symmetric_difference":
        assert _volume(one_shot) == pytest.approx(_manifold_volume(manifold3d, a, b, op), rel=1e-6)


def test_shared_edge_needs_nef_and_auto_falls_back():
    a, b = _cube(), _cube((1, 1, 0))  # the cubes share the edge x = y = 1
    with pytest.raises(ValueError, match=r"corefinement refused the union.*not be a 2-manifold.*engine='nef'"):
        csg.union(a, b, engine="corefine")
    for engine in ("nef", "auto"):
        result = csg.union(a, b, engine=engine)
        assert _volume(result) == pytest.approx(2.0, rel=1e-12)
        assert result.topology().is_closed
    solid = csg.ExactSolid(a) | csg.ExactSolid(b)
    assert solid.engine == "nef" and not solid.is_manifold


def test_shared_vertex_and_touching_face():
    a = _cube()
    # Touch at one vertex: Nef via auto, its non-manifold surface touching itself there.
    with pytest.warns(csg.CleanOutputWarning, match="keeps self-intersections that cleaning"):
        corner = csg.union(a, _cube((1, 1, 1)))
    assert _volume(corner) == pytest.approx(2.0, rel=1e-12)
    face = csg.union(a, _cube((1, 0, 0)))  # share the face x = 1: one box 2 x 1 x 1
    assert _volume(face) == pytest.approx(2.0, rel=1e-12)
    t = face.topology()
    assert t.is_closed and t.is_edge_manifold and t.genus == 0
    assert csg.intersection(a, _cube((1, 0, 0))).n_faces == 0  # regularised: no zero-thickness wall


def test_check_reads_a_non_manifold_mesh_as_split():
    # Two cubes sharing one corner vertex, as a welded file of their union stores them: CGAL's
    # surface mesh cannot hold the two fans at one vertex, so the check reads the faces as the
    # half-edge build splits them, and reports the fans touching there as a file with the corner
    # stored twice does.
    a, b = _cube(), _cube((1, 1, 1))
    faces = np.vstack([a.faces, b.faces + 8])
    apart = shapekit.Mesh(np.vstack([a.vertices, b.vertices]), faces)  # b's corner 0 is a's corner 7
    expected = csg.self_intersections(apart)
    assert len(expected) > 0 and (expected[:, 0] < 12).all() and (expected[:, 1] >= 12).all()  # a face of each
    welded = shapekit.Mesh(apart.vertices, np.where(faces == 8, 7, faces))
    with pytest.warns(UserWarning, match="split to fit"):
        report = csg.check(welded, strict=False)
    np.testing.assert_array_equal(report.self_intersections, expected)
    np.testing.assert_array_equal(csg.self_intersections(welded), expected)
    # The faces as stored: the first of b's faces at the shared corner is the one refused.
    stored = np.where(faces == 8, 7, faces)
    offsets = np.arange(0, stored.size + 1, 3, dtype=np.int32)
    with pytest.raises(shapekit.NonManifoldError, match="does not fit a half-edge mesh") as refused:
        _cgal.csg.self_intersecting_face_pairs(apart.vertices, offsets, stored.ravel().astype(np.int32))
    assert refused.value.faces == [12 + int(np.flatnonzero((b.faces == 0).any(axis=1))[0])]


def test_coplanar_faces_and_identical_operands():
    a = _cube()
    b = _cube((0.5, 0, 0))  # faces y=0, y=1, z=0, z=1 coplanar with a's
    assert _volume(csg.union(a, b)) == pytest.approx(1.5, rel=1e-12)
    assert _volume(csg.intersection(a, b)) == pytest.approx(0.5, rel=1e-12)
    assert _volume(csg.union(a, a)) == pytest.approx(1.0, rel=1e-12)
    assert _volume(csg.intersection(a, a)) == pytest.approx(1.0, rel=1e-12)
    assert csg.difference(a, a).n_faces == 0


def test_nested_solids():
    outer, inner = primitives.box(3), primitives.box(1)
    hollow = csg.difference(outer, inner)
    t = hollow.topology()
    assert _volume(hollow) == pytest.approx(26.0, rel=1e-12) and t.is_closed and t.n_components == 2
    assert _volume(csg.union(outer, inner)) == pytest.approx(27.0, rel=1e-12)
    assert _volume(csg.intersection(outer, inner)) == pytest.approx(1.0, rel=1e-12)


def test_cube_minus_cylinder_has_genus_one():
    cube = primitives.box(2.0)
    drill = primitives.cylinder(0.5, 3.0, resolution=24)
    result = cube - drill
    t = result.topology()
    assert t.is_closed and t.is_edge_manifold and t.genus == 1
    assert _volume(result) == pytest.approx(8.0 - _volume(drill) * 2 / 3, rel=1e-9)


def test_many_operands_fold_exactly():
    cubes = [_cube((0.5 * i, 0, 0)) for i in range(4)]
    assert _volume(csg.union(*cubes)) == pytest.approx(2.5, rel=1e-12)
    assert _volume(csg.union(*cubes, engine="nef")) == pytest.approx(2.5, rel=1e-12)
    assert _volume(csg.intersection(*cubes[:2])) == pytest.approx(0.5, rel=1e-12)


def test_exact_solid_chains_without_rounding():
    a, b = _sphere_pair(2)
    solid = csg.ExactSolid(a)
    chained = (solid - csg.ExactSolid(b)) | csg.ExactSolid(b)
    assert chained.volume == pytest.approx(_volume(csg.union(a, b)), rel=1e-12)
    moved = csg.ExactSolid(_cube()).transformed(np.diag([-2.0, 1, 1, 1]))  # mirror and stretch
    assert moved.volume == pytest.approx(2.0, rel=1e-15)
    assert moved.to_mesh().vertices.min(axis=0).tolist() == [-2.0, 0.0, 0.0]
    assert csg.ExactSolid().is_empty and (csg.ExactSolid() | solid).volume == solid.volume


def test_unknown_engine_is_refused():
    with pytest.raises(ValueError, match="engine must be one of"):
        csg.union(_cube(), _cube(), engine="fast")


# ---------------------------------------------------------------- checks and repair


def test_errors_name_faces():
    a = primitives.icosphere(1)
    neighbours = ", ".join(str(f - 1) for f in sorted(a.face_faces().row(0)))  # renumbered once face 0 is gone
    with pytest.raises(ValueError, match=rf"operand b is not closed: 3 boundary edges \(faces {neighbours}\)"):
        csg.union(a, shapekit.Mesh(a.vertices.copy(), a.faces[1:]))
    two = shapekit.Mesh(
        np.vstack([_cube().vertices, _cube((0.5, 0.5, 0.5)).vertices]), np.vstack([_cube().faces, _cube().faces + 8])
    )
    with pytest.raises(ValueError, match=r"operand a is self-intersecting: \d+ face pairs \(\d+, \d+\)"):
        csg.difference(two, a)


def test_degenerate_face_is_named():
    # Split the cube's edge 0-1 at its midpoint 8 on the front side only, and close the gap with
    # the zero-area triangle (0, 1, 8): still closed and manifold, but degenerate.
    cube = _cube()
    faces = [f for f in cube.faces.tolist() if f != [0, 1, 5]] + [[0, 8, 5], [8, 1, 5], [0, 1, 8]]
    mesh = shapekit.Mesh(np.vstack([cube.vertices, [[0.5, 0.0, 0.0]]]), faces)
    assert mesh.topology().is_closed
    with pytest.raises(ValueError, match=r"operand a has 1 degenerate faces \(zero area: faces 13\)"):
        csg.union(mesh, _cube())


def test_repair_orients_and_stitches():
    a = primitives.icosphere(2)
    inward = shapekit.Mesh(a.vertices.copy(), a.faces[:, ::-1].copy())
    fixed = csg.repair(inward)
    assert _volume(fixed) == pytest.approx(_volume(a), rel=1e-12)
    csg.check(fixed)
    # Every face with its own three vertices: stitching welds them back into one closed shell.
    soup = shapekit.Mesh(a.vertices[a.faces.reshape(-1)], np.arange(3 * a.n_faces).reshape(-1, 3))
    with pytest.raises(ValueError, match="not closed"):
        csg.check(soup)
    stitched = csg.repair(soup)
    assert stitched.topology().is_closed and stitched.n_vertices == a.n_vertices


# ---------------------------------------------------------------- clean output


def _drilled_block(resolution):
    """The README's drilled block: a cube minus a cylinder along y."""
    from shapekit import transform

    return primitives.box(2.0) - primitives.cylinder(
        0.5, 3.0, resolution=resolution, transform=transform.rotation_x(np.pi / 2)
    )


def _assert_manifold_solid(mesh, genus):
    t = mesh.topology()
    assert t.is_closed and t.is_edge_manifold and t.is_vertex_manifold and t.genus == genus
    assert not mesh.split  # the half-edge build needed no split or detached face


@pytest.mark.parametrize("resolution", [32, 64])
@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj"])
def test_drilled_block_survives_file_round_trips(resolution, suffix, tmp_path):
    # Rounding the exact result to double used to leave triangles with 5.5e-17 edges; binary
    # STL's float32 merged their corners, and the welded mesh was no longer manifold.
    drilled = _drilled_block(resolution)
    report = csg.check(drilled)
    assert report.is_clean, report
    edges = drilled.vertices[drilled.faces] - drilled.vertices[np.roll(drilled.faces, 1, axis=1)]
    diagonal = np.linalg.norm(np.ptp(drilled.vertices, axis=0))
    assert np.linalg.norm(edges, axis=2).min() > csg.SLIVER_TOLERANCE * diagonal
    _assert_manifold_solid(drilled, 1)
    drilled.save(tmp_path / f"drilled{suffix}")
    loaded = shapekit.load(tmp_path / f"drilled{suffix}", weld=True)
    assert loaded.n_faces == drilled.n_faces and loaded.n_vertices == drilled.n_vertices
    _assert_manifold_solid(loaded, 1)
    assert csg.check(loaded).is_clean
    rel = 1e-6 if suffix == ".stl" else 1e-15  # float32 against float64 coordinates
    assert _volume(loaded) == pytest.approx(_volume(drilled), rel=rel)
    if suffix != ".stl":
        np.testing.assert_array_equal(loaded.vertices, drilled.vertices)


@pytest.mark.parametrize("resolution", [32, 64])
def test_drilled_block_against_peers(resolution, tmp_path):
    manifold3d = pytest.importorskip("manifold3d")
    trimesh = pytest.importorskip("trimesh")
    from shapekit import transform

    box = primitives.box(2.0)
    drill = primitives.cylinder(0.5, 3.0, resolution=resolution, transform=transform.rotation_x(np.pi / 2))
    ours = _drilled_block(resolution)
    peer = _manifold_result(manifold3d, box, drill, "difference")
    assert _volume(ours) == pytest.approx(peer.volume(), rel=1e-9)
    # Both load back from binary STL as watertight, volume-bounding solids in trimesh too.
    ours.save(tmp_path / "ours.stl")
    loaded = trimesh.load(tmp_path / "ours.stl")
    assert loaded.is_watertight and loaded.is_winding_consistent and len(loaded.faces) == ours.n_faces
    assert loaded.euler_number == 0  # genus 1


def test_sliver_and_seam_results_are_clean():
    # Coincident faces and near-tangent spheres: intersection points fall close to vertices.
    a, b = _sphere_pair(3)
    centre = a.vertices.mean(axis=0)
    scaled = shapekit.Mesh(centre + 1.001 * (a.vertices - centre), a.faces)
    for result in (
        csg.union(a, scaled),
        csg.intersection(a, scaled),
        csg.difference(scaled, a),
        csg.union(_cube(), _cube((0.5, 1e-9, 0.25))),
        csg.difference(a, b),
    ):
        assert csg.check(result).is_clean
        _assert_manifold_solid(result, 0)


def test_a_wall_thinner_than_float32_spacing_is_reported():
    """A sphere minus a copy scaled by 1 - 3e-8: the exact shell and its float64 rounding are
    free of self-intersections, but float32 (spacing 6e-8 at radius 1) puts the two sheets
    through each other; the Boolean's final test (float32 in full, float64 where rounding moved
    something) reports it as csg.check does, with a CleanOutputWarning."""
    a = primitives.icosphere(level=3)
    inner = shapekit.Mesh(a.vertices * (1 - 3e-8), a.faces)
    with pytest.warns(csg.CleanOutputWarning, match="self-intersections"):
        shell = csg.difference(a, inner)
    assert shell.report == csg.CleanReport(0, 0, 0, True)
    report = csg.check(shell, strict=False)
    assert len(report.self_intersections) == 0 and len(report.float32_self_intersections) > 0
    assert shell.topology().n_components == 2 and shell.n_faces == 2 * a.n_faces


def test_check_reports_degenerate_sliver_and_intersecting_faces():
    # The cube's edge 1-5 (x = 1, y = 0) split at vertex 8 on the y = 0 side only, the gap closed
    # by the triangle (1, 5, 8), face 13.
    cube = _cube()
    faces = [f for f in cube.faces.tolist() if f != [0, 1, 5]] + [[0, 1, 8], [0, 8, 5], [1, 5, 8]]

    def split_at(point):
        return shapekit.Mesh(np.vstack([cube.vertices, [point]]), faces)

    sliver = csg.check(split_at([1 - 1e-13, 0.0, 0.5]), strict=False)
    assert sliver.degenerate_faces.tolist() == [] and sliver.sliver_faces.tolist() == [13]
    assert sliver.float32_degenerate_faces.tolist() == [13]  # float32(1 - 1e-13) == 1: on the edge
    assert sliver.tolerance == pytest.approx(csg.SLIVER_TOLERANCE * np.sqrt(3))
    assert not sliver.is_clean
    flat = csg.check(split_at([1.0, 0.0, 0.5]), strict=False)
    assert flat.degenerate_faces.tolist() == [13] and flat.sliver_faces.tolist() == []
    with pytest.raises(ValueError, match=r"mesh has 1 degenerate faces \(zero area: faces 13\)"):
        csg.check(split_at([1.0, 0.0, 0.5]))
    assert csg.check(primitives.icosphere(3)).is_clean
    two = shapekit.Mesh(
        np.vstack([_cube().vertices, _cube((0.5, 0.5, 0.5)).vertices]), np.vstack([_cube().faces, _cube().faces + 8])
    )
    crossing = csg.check(two, strict=False)
    np.testing.assert_array_equal(crossing.self_intersections, csg.self_intersections(two))
    assert len(crossing.float32_self_intersections) == len(crossing.self_intersections) > 0
    assert _cgal.csg.SLIVER_TOLERANCE == csg.SLIVER_TOLERANCE


# ---------------------------------------------------------------- primitives


@pytest.mark.parametrize(
    "make, volume, genus",
    [
        (lambda: primitives.box((1, 2, 3), resolution=3), 6.0, 0),
        (lambda: primitives.uv_sphere(1.0, resolution=64), 4 / 3 * np.pi, 0),
        (lambda: primitives.cylinder(1.0, 2.0, resolution=64), 2 * np.pi, 0),
        (lambda: primitives.cone(1.0, 3.0, resolution=64), np.pi, 0),
        (lambda: primitives.cone(1.0, 1.0, resolution=64, top_radius=0.5), np.pi * (1 + 0.5 + 0.25) / 3, 0),
        (lambda: primitives.torus(1.0, 0.25, resolution=96), 2 * np.pi**2 * 0.25**2, 1),
        (lambda: primitives.extrude([[0, 0], [2, 0], [2, 2], [1, 1], [0, 2]], 0.5), 3.0 * 0.5, 0),
        (lambda: primitives.revolve([[0, 0], [1, 0], [1, 1], [0, 1]], resolution=64), np.pi, 0),
    ],
)
def test_primitives_are_clean_solids_of_known_volume(make, volume, genus):
    mesh = make()
    t = mesh.topology()
    assert mesh.is_triangle_mesh and t.is_closed and t.is_edge_manifold and t.genus == genus
    assert t.signed_volume > 0
    assert t.signed_volume == pytest.approx(volume, rel=0.02)
    csg.check(mesh)  # no degenerate faces or self-intersections


def test_polygonal_primitive_volumes_are_exact():
    # The inscribed polygon's area is n/2 sin(2 pi/n): the cylinder's volume follows exactly.
    n = 12
    cyl = primitives.cylinder(1.0, 2.0, resolution=n)
    assert _volume(cyl) == pytest.approx(n / 2 * np.sin(2 * np.pi / n) * 2.0, rel=1e-12)
    assert _volume(primitives.box(2.0, resolution=4)) == pytest.approx(8.0, rel=1e-12)


def test_primitive_transform_and_mirror():
    from shapekit import transform

    m = transform.compose(transform.translation([5, 0, 0]), transform.scaling([1, 2, 1]))
    placed = primitives.box(1.0, transform=m)
    assert placed.vertices.min(axis=0).tolist() == [4.5, -1.0, -0.5]
    mirrored = primitives.cone(1.0, 1.0, resolution=16, transform=np.diag([-1.0, 1, 1, 1]))
    assert _volume(mirrored) > 0
    with pytest.raises(ValueError, match="profile point 1 has r = -1"):
        primitives.revolve([[0, 0], [-1, 0], [0, 1]])


# ---------------------------------------------------------------- against manifold3d


@pytest.mark.parametrize("op", ["union", "difference", "intersection"])
def test_primitives_match_manifold3d(op):
    manifold3d = pytest.importorskip("manifold3d")
    a = primitives.torus(1.0, 0.3, resolution=32)
    b = primitives.cylinder(
        0.4, 2.0, resolution=24, transform=np.array([[1, 0, 0, 1.0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], float)
    )
    ours = _volume(getattr(csg, op)(a, b))
    assert ours == pytest.approx(_manifold_volume(manifold3d, a, b, op), rel=1e-6)


@pytest.mark.parametrize(
    "name, genus",
    [("bunny.off", 0), ("fandisk.obj", 0), ("fertility.off", 4), ("rocker-arm.obj", 1), ("armadillo.obj", 0)],
)
def test_shared_meshes_against_moved_and_scaled_copies(name, genus):
    mesh = shapekit.load(shared_path("meshes", name))
    assert mesh.topology().genus == genus
    extent = mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0)
    moved = shapekit.Mesh(mesh.vertices + 0.13 * extent * [1, 0.5, 0.25], mesh.faces)
    union, inter = csg.union(mesh, moved), csg.intersection(mesh, moved)
    assert _volume(union) + _volume(inter) == pytest.approx(2 * _volume(mesh), rel=1e-9)
    assert _volume(csg.difference(mesh, moved)) == pytest.approx(_volume(mesh) - _volume(inter), rel=1e-9)
    t = union.topology()
    assert t.is_closed and t.is_edge_manifold
    if mesh.n_faces < 15_000:  # scaled by 1.001 about its centre: slivers everywhere
        centre = mesh.vertices.mean(axis=0)
        scaled = shapekit.Mesh(centre + 1.001 * (mesh.vertices - centre), mesh.faces)
        u, i = csg.union(mesh, scaled), csg.intersection(mesh, scaled)
        assert _volume(u) + _volume(i) == pytest.approx(_volume(mesh) * (1 + 1.001**3), rel=1e-9)
        assert u.topology().is_closed and i.topology().is_closed


# ---------------------------------------------------------------- the CSG tree


def _leaf(i, name=None):
    return csg.Primitive("box", size=1.0, center=(0.6 * i, 0.0, 0.0), name=name or f"leaf{i}")


def _balanced(leaves):
    nodes = list(leaves)
    while len(nodes) > 1:
        nodes = [nodes[k] | nodes[k + 1] for k in range(0, len(nodes), 2)]
    return nodes[0]


def test_tree_reevaluates_only_the_edited_path():
    tree = csg.Tree(_balanced(_leaf(i) for i in range(8)))
    full = tree.evaluate()
    assert tree.last_evaluations == 8 + 7  # every leaf and inner node once
    assert _volume(full) == pytest.approx(1 + 7 * 0.6, rel=1e-12)
    tree.evaluate()
    assert tree.last_evaluations == 0  # all cached
    tree.replace("leaf5", csg.Primitive("box", size=1.0, center=(3.0, 0.0, 0.5)))
    edited = tree.evaluate()
    assert tree.last_evaluations == 1 + 3  # the new leaf and its 3 ancestors
    assert _volume(edited) > _volume(full)
    tree.undo()
    assert _volume(tree.evaluate()) == _volume(full) and tree.last_evaluations == 0


def test_tree_cache_stays_within_its_faces_dropping_past_results_first(monkeypatch):
    from shapekit.csg import tree as tree_module

    tree = csg.Tree(_balanced(_leaf(i) for i in range(8)))
    tree.evaluate()
    held = tree._cached_faces  # the tree's nodes, its root solid and its mesh
    assert held == sum(getattr(v, "n_faces", 0) for v in tree._cache.values())
    monkeypatch.setattr(tree_module, "_CACHE_FACES", held + 200)
    for step in range(6):  # each edit adds a leaf, its 3 ancestors, a root solid and its mesh
        tree.replace("leaf5", csg.Primitive("box", size=1.0, center=(3.0, 0.0, 0.1 * (step + 1))))
        tree.evaluate()
        assert tree._cached_faces <= held + 200
        assert tree._cached_faces == sum(getattr(v, "n_faces", 0) for v in tree._cache.values())
    tree.evaluate()
    assert tree.last_evaluations == 0  # what the current tree needs stayed
    tree.replace("leaf5", csg.Primitive("box", size=1.0, center=(3.0, 0.2, 0.0)))
    tree.evaluate()
    assert tree.last_evaluations == 1 + 3  # the other subtrees' results stayed


def _placed(kind, offset, name, **params):
    from shapekit import transform

    return csg.Transform(transform.translation(offset), csg.Primitive(kind, **params), name=name)


def _same_mesh(a, b):
    return np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


@pytest.mark.parametrize(
    "edit",
    [
        ("s1", (0.93, 0.02, 0.01)),  # moved a little
        ("s1", (9.0, 0.0, 0.0)),  # moved far away from everything
        ("b0", (2.1, 0.05, 0.02)),  # onto another part of the tree (over b2)
        ("s3", (0.0, 0.0, 0.0)),  # into the hole the difference drilled
    ],
)
def test_tree_after_an_edit_equals_a_fresh_evaluation(edit, monkeypatch):
    """Re-evaluation after a leaf's transform changes gives the solid of evaluating the edited
    tree afresh: as many exact triangles and the same exact volume; rounded and cleaned, the same
    arrays (the cleaning starts from the canonical order of the rounded points), closed, manifold
    and of the same genus."""

    def leaf(name, offset):
        if name[0] == "s":
            return _placed("uv_sphere", offset, name, radius=0.5, resolution=24)
        return _placed("box", offset, name, size=0.8, resolution=3)

    places = {"b0": (0.0, 0.0, 0.0), "s1": (0.7, 0.0, 0.04), "b2": (1.4, 0.03, 0.08), "s3": (2.1, 0.0, 0.0)}
    nodes = {name: leaf(name, p) for name, p in places.items()}
    cutter = csg.Primitive("cylinder", radius=0.2, height=3.0, resolution=16, name="drill")
    root = csg.Union(nodes["b0"], nodes["s1"], nodes["b2"]) - cutter | nodes["s3"]
    tree = csg.Tree(root)
    before = tree.evaluate()
    name, offset = edit
    tree.replace(name, leaf(name, offset))
    edited = tree.evaluate()
    # The new transform and its ancestors: the union, the difference and the root (s3: the root).
    assert tree.last_evaluations == (2 if name == "s3" else 4)
    fresh_tree = csg.Tree(tree.root)
    fresh = fresh_tree.evaluate()
    assert fresh_tree.last_evaluations == 10  # the spheres share one leaf, so do the boxes
    again, afresh = tree.exact_solid(), csg.Tree(tree.root).exact_solid()
    assert again.n_faces == afresh.n_faces and again.volume == afresh.volume
    assert (edited.n_vertices, edited.n_faces) == (fresh.n_vertices, fresh.n_faces)
    assert _same_mesh(edited, fresh)
    assert not _same_mesh(edited, before)
    t, u = edited.topology(), fresh.topology()
    assert t.is_closed and t.is_edge_manifold and u.is_closed and u.is_edge_manifold and t.genus == u.genus
    assert t.signed_volume == pytest.approx(u.signed_volume, rel=1e-12)
    tree.undo()
    calls = _count_calls(monkeypatch, "to_mesh")
    again = tree.evaluate()  # the mesh of the first root, kept
    assert _same_mesh(again, before) and tree.last_evaluations == 0 and calls == {"to_mesh": 0}
    again.vertices[:] = 0.0  # a copy: the kept mesh is not touched
    assert _same_mesh(tree.evaluate(), before)


def _count_calls(monkeypatch, *methods):
    """Counts of the calls of ExactSolid's ``methods`` from now on (a dict, updated in place)."""
    calls = dict.fromkeys(methods, 0)
    for name in methods:
        method = getattr(csg.ExactSolid, name)

        def counted(self, *args, _name=name, _method=method, **kwargs):
            calls[_name] += 1
            return _method(self, *args, **kwargs)

        monkeypatch.setattr(csg.ExactSolid, name, counted)
    return calls


def test_tree_reads_leaves_as_self_intersecting_says_and_reuses_unchanged_subtrees(monkeypatch):
    """A leaf of two overlapping boxes in one mesh is refused by default and, with
    self_intersecting="autorefine", is the union of its boxes, as csg.union reads it; moving
    another leaf of an 8-leaf tree then recomputes only that leaf's path (no other subtree's
    Boolean, no leaf read again) and gives the arrays of a fresh evaluation."""
    cube = primitives.box(1.0)
    two = shapekit.Mesh(
        np.vstack([cube.vertices, cube.vertices + 0.5]), np.vstack([cube.faces, cube.faces + len(cube.vertices)])
    )
    leaves = [csg.Primitive(mesh=two, name="two")] + [_leaf(i) for i in range(3, 10)]
    tree = csg.Tree(_balanced(leaves))
    with pytest.raises(ValueError, match="leaf two is self-intersecting"):
        tree.evaluate()
    full = tree.evaluate(self_intersecting="autorefine")
    assert tree.last_evaluations == 8 + 7
    expected = csg.union(two, primitives.box(1.0, center=(1.8, 0.0, 0.0)), self_intersecting="autorefine")
    assert _volume(full) == pytest.approx(_volume(expected) + 6 * 0.6, rel=1e-12)  # boxes 4 to 9 add 0.6 each
    tree.replace("leaf8", csg.Primitive("box", size=1.0, center=(4.9, 0.2, 0.1)))
    calls = _count_calls(monkeypatch, "boolean", "transformed")
    edited = tree.evaluate(self_intersecting="autorefine")
    assert tree.last_evaluations == 1 + 3  # the new leaf and its 3 ancestors
    assert calls == {"boolean": 3, "transformed": 0}  # the other subtrees' solids reused
    fresh_tree = csg.Tree(tree.root)
    fresh = fresh_tree.evaluate(self_intersecting="autorefine")
    assert fresh_tree.last_evaluations == 8 + 7
    assert _same_mesh(edited, fresh)
    assert (
        tree.exact_solid(self_intersecting="autorefine").volume
        == fresh_tree.exact_solid(self_intersecting="autorefine").volume
    )
    with pytest.raises(ValueError, match="self_intersecting must be one of"):
        tree.evaluate(self_intersecting="ignore")


def test_tree_many_operand_node_redoes_its_fold_from_the_edit(monkeypatch):
    leaves = [_leaf(i) for i in range(6)]
    tree = csg.Tree(csg.Union(*leaves))
    tree.evaluate()
    tree.replace("leaf4", csg.Primitive("box", size=1.0, center=(2.4, 0.3, 0.0)))
    calls = _count_calls(monkeypatch, "boolean")
    edited = tree.evaluate()
    assert tree.last_evaluations == 2  # the new leaf and the node
    assert calls == {"boolean": 2}  # (((l0 | l1) | l2) | l3) kept: | leaf4, then | l5
    assert tree.exact_solid().volume == csg.Tree(tree.root).exact_solid().volume
    assert _volume(edited) == pytest.approx(
        3.8 + 0.44, rel=1e-12
    )  # the row, and the moved box's 0.3 and 1.0 wide bands


def test_tree_sees_a_leaf_mesh_edited_in_place():
    """Results cached for a leaf are not reused once its mesh is edited in place (the cache is
    keyed on the content as it is at evaluation)."""
    cube = primitives.box(size=1.0)
    leaf = csg.Primitive(mesh=cube, name="cube")
    tree = csg.Tree(leaf | csg.Primitive("box", size=1.0, center=(5.0, 0.0, 0.0)))
    assert _volume(tree.evaluate()) == pytest.approx(2.0, rel=1e-12)
    cube.vertices *= 2.0  # in place: the same Mesh, twice the size
    assert _volume(tree.evaluate()) == pytest.approx(9.0, rel=1e-12)
    assert tree.last_evaluations == 2  # the edited leaf and the union
    built = tree.root.operands[1].mesh()  # a primitive's own mesh, edited too
    built.vertices[:, 0] += 1.0
    assert _volume(tree.evaluate()) == pytest.approx(9.0, rel=1e-12) and tree.last_evaluations == 2
    cube.vertices /= 2.0  # back: the first results are still cached
    assert _volume(tree.evaluate()) == pytest.approx(2.0, rel=1e-12)


def test_tree_transforms_operations_and_json(tmp_path):
    from shapekit import transform

    drill = csg.Primitive("cylinder", radius=0.5, height=3.0, resolution=24, name="drill")
    root = csg.Primitive("box", size=2.0) - csg.Transform(transform.rotation_x(np.pi / 2), drill)
    tree = csg.Tree(root)
    result = tree.evaluate()
    assert result.topology().genus == 1
    tree.save(tmp_path / "tree.json")
    again = csg.Tree.load(tmp_path / "tree.json")
    assert again.root.key == tree.root.key
    assert _volume(again.evaluate()) == _volume(result)
    # Changing the transform recomputes the transform node and the difference only.
    tree.replace((1,), csg.Transform(transform.rotation_y(np.pi / 2), drill))
    tree.evaluate()
    assert tree.last_evaluations == 2


def test_tree_levelset_engine_is_close_to_exact():
    root = csg.Primitive("icosphere", level=3) - csg.Primitive("box", size=1.0, center=(0.8, 0, 0))
    tree = csg.Tree(root)
    exact = _volume(tree.evaluate())
    approx = tree.evaluate(engine="levelset", voxel_size=0.03).topology().signed_volume
    assert approx == pytest.approx(exact, rel=0.03)


def test_tree_ray_cast_matches_the_exact_mesh():
    root = (
        csg.Primitive("box", size=2.0) - csg.Primitive("cylinder", radius=0.5, height=3.0, resolution=32)
    ) | csg.Primitive("icosphere", level=2, radius=0.6, center=(0, 0, 1.2))
    tree = csg.Tree(root)
    mesh = tree.evaluate()
    rng = np.random.default_rng(1)
    origins = np.column_stack([rng.uniform(-1.2, 1.2, (400, 2)), np.full(400, 5.0)])
    directions = np.tile([0.0, 0, -1], (400, 1))
    t, leaf = tree.ray_cast(origins, directions)
    reference = shapekit.RayScene([mesh]).commit().intersect(origins, directions)
    assert np.array_equal(np.isfinite(t), reference.hit)
    assert np.allclose(t[reference.hit], reference.t[reference.hit], atol=1e-9)
    # Leaves in tree order: box 0, cylinder 1, sphere 2. The cylinder's wall is only reached
    # through the hole, which the sphere covers from above: every hit is on the box or the sphere.
    assert set(np.unique(leaf[np.isfinite(t)])) == {0, 2}
    assert (leaf[~np.isfinite(t)] == -1).all()


def test_membership_reference_catches_a_wrong_result():
    from shapekit.reference import csg as reference

    a, b = _sphere_pair(1)
    wrong = csg.intersection(a, b)
    lines = reference.membership_differences(
        "union", (a.vertices, a.faces), (b.vertices, b.faces), (wrong.vertices, wrong.faces)
    )
    assert lines and "expected True" in lines[0]


def test_checked_mode_membership():
    a, b = _sphere_pair(1)
    with shapekit.checked():
        for op in ("union", "difference", "intersection", "symmetric_difference"):
            getattr(csg, op)(a, b)


def test_booleans_are_deterministic_and_canonically_ordered():
    # Corefinement's output order and the rounding of its new points used to depend on the
    # threads' schedule; the result is now a function of the geometry alone.
    a = shapekit.primitives.icosphere(3)
    b = shapekit.primitives.icosphere(
        3, transform=np.array([[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    )
    results = [shapekit.union(a, b) for _ in range(12)]
    for r in results[1:]:
        np.testing.assert_array_equal(r.vertices, results[0].vertices)
        np.testing.assert_array_equal(r.face_indices, results[0].face_indices)
    v = results[0].vertices
    assert np.all(np.lexsort(v.T[::-1]) == np.arange(len(v)))  # vertices in (x, y, z) order


@pytest.mark.parametrize("engine", ["corefine", "nef"])
def test_unchecked_booleans_refuse_zero_volume_operands(engine):
    # check=False once let a flattened sphere or a flat tetrahedron segfault both engines.
    out = run_isolated(f"""
        import numpy as np
        import shapekit
        from shapekit import csg, primitives
        sphere = primitives.icosphere(2)
        flat_sphere = shapekit.Mesh(sphere.vertices * [1.0, 1.0, 0.0], sphere.faces)
        flat_tetrahedron = shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]],
                                         [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
        # and an open box (three faces dropped; found by tests/test_hostile.py)
        box = primitives.box()
        open_box = shapekit.Mesh(box.vertices, box.faces[3:])
        for operand in (flat_sphere, flat_tetrahedron, open_box):
            try:
                csg.union(operand, primitives.box(), engine={engine!r}, check=False)
            except ValueError as error:
                print(error)
    """)
    lines = out.strip().splitlines()
    assert len(lines) == 3, out
    assert all("encloses no volume" in line or "degenerate faces" in line for line in lines[:2]), out
    assert "operand a is not closed" in lines[2], out


def test_clean_report_counts_the_cleaning_of_the_drilled_block():
    # The drilled block's rounding leaves slivers (see the round-trip tests): cleaning removes
    # them by collapses or flips and reports that, with nothing left and no warning.
    import warnings

    from shapekit import transform

    block = primitives.box(2.0)
    drill = primitives.cylinder(0.5, 3.0, resolution=32, transform=transform.rotation_x(np.pi / 2))
    with warnings.catch_warnings():
        warnings.simplefilter("error", csg.CleanOutputWarning)
        result = csg.difference(block, drill)
        solid = (csg.ExactSolid(block) - csg.ExactSolid(drill)).to_mesh()
    for mesh in (result, solid):
        report = mesh.report
        assert isinstance(report, csg.CleanReport) and report.is_clean
        assert report.collapses + report.flips > 0
        assert csg.check(mesh, strict=False).is_clean


def test_clean_report_warns_when_something_is_left(recwarn):
    mesh = _cube()
    with pytest.warns(csg.CleanOutputWarning, match="2 degenerate or sliver triangles and self-intersections"):
        csg.reports._cleaned(mesh, (0, 0, 2, True))
    assert mesh.report == csg.CleanReport(0, 0, 2, True) and not mesh.report.is_clean


def test_cleaned_results_are_the_same_on_every_run():
    """The drilled block's rounding leaves slivers whose cleaning depends on the order of the
    faces; that order is canonical before cleaning, so a Boolean and a tree evaluation (the
    corefinement on both threads) give identical arrays every time."""
    from shapekit import transform

    block = primitives.box(2.0)
    drill = primitives.cylinder(0.5, 3.0, resolution=32, transform=transform.rotation_x(np.pi / 2))
    runs = [csg.difference(block, drill) for _ in range(6)]
    assert runs[0].report.collapses + runs[0].report.flips > 0  # the cleaning had work to do
    root = csg.Primitive(mesh=block, name="block") - csg.Transform(
        transform.translation([0.3, 0.0, 0.2]), csg.Primitive(mesh=drill, name="drill")
    )
    runs += [csg.Tree(root).evaluate() for _ in range(4)]
    for i, run in enumerate(runs):
        reference = runs[0 if i < 6 else 6]
        np.testing.assert_array_equal(run.vertices, reference.vertices)
        np.testing.assert_array_equal(run.face_indices, reference.face_indices)
        np.testing.assert_array_equal(run.face_offsets, reference.face_offsets)


def _two_box_mesh():
    """Two overlapping unit cubes, (0, 0, 0) and (0.5, 0.5, 0.5), in one mesh: their surfaces cross."""
    return shapekit.Mesh(
        np.vstack([_cube().vertices, _cube((0.5, 0.5, 0.5)).vertices]), np.vstack([_cube().faces, _cube().faces + 8])
    )


def _box_union_volume(boxes):
    """The volume of a union of axis-aligned boxes (lo, hi) by inclusion-exclusion."""
    from itertools import combinations

    total = 0.0
    for k in range(1, len(boxes) + 1):
        for subset in combinations(boxes, k):
            lo = np.max([b[0] for b in subset], axis=0)
            hi = np.min([b[1] for b in subset], axis=0)
            total += (-1) ** (k + 1) * np.prod(np.clip(hi - lo, 0, None))
    return total


def test_autorefine_resolves_overlapping_shells_into_their_union():
    two = _two_box_mesh()
    third = _cube((1.2, 0.25, 0.35))
    with pytest.raises(ValueError, match=r"operand a is self-intersecting: \d+ face pairs .*'autorefine'"):
        csg.union(two, third)  # refused by default
    expected = _box_union_volume(
        [
            (np.zeros(3), np.ones(3)),
            (np.full(3, 0.5), np.full(3, 1.5)),
            (np.array([1.2, 0.25, 0.35]), np.array([2.2, 1.25, 1.35])),
        ]
    )
    assert expected == pytest.approx(2.68375, abs=1e-15)
    result = csg.union(two, third, self_intersecting="autorefine")
    separate = csg.union(_cube(), _cube((0.5, 0.5, 0.5)), third)
    assert _volume(result) == pytest.approx(expected, rel=1e-14)
    _assert_clean_solid(result)
    assert csg.check(result).is_clean and result.report.is_clean
    # Exactly the same solid as the three separate boxes' union.
    solid = csg.ExactSolid(two, self_intersecting="autorefine") | csg.ExactSolid(third)
    assert (
        solid.volume
        == (csg.ExactSolid(_cube()) | csg.ExactSolid(_cube((0.5, 0.5, 0.5))) | csg.ExactSolid(third)).volume
    )
    np.testing.assert_array_equal(solid.to_mesh().vertices, separate.vertices)
    # The autorefined operand alone is the two boxes' union, and clean.
    alone = csg.ExactSolid(two, self_intersecting="autorefine").to_mesh()
    assert _volume(alone) == pytest.approx(2 - 0.125, rel=1e-14)
    assert csg.check(alone).is_clean
    # Also unchecked, as the other operand, and in the other operations.
    assert _volume(csg.difference(third, two, check=False, self_intersecting="autorefine")) == pytest.approx(
        1 - 0.19125, rel=1e-14
    )
    assert _volume(csg.intersection(two, third, self_intersecting="autorefine")) == pytest.approx(0.19125, rel=1e-14)
    with pytest.raises(ValueError, match="self_intersecting must be one of"):
        csg.union(two, third, self_intersecting="repair")


def test_self_intersecting_option_lists_its_literal():
    import typing

    from shapekit import _types

    assert typing.get_args(_types.SelfIntersecting) == csg.operands.SELF_INTERSECTING


def test_progress_reports_and_cancels_during_the_operand_checks():
    """The checks of large operands take a while before corefinement starts: they report the
    first 30 % of the C++ call (27 % of the Boolean's fraction) and can be cancelled there, also
    when more than two operands fold."""
    from shapekit.errors import Cancelled

    a = primitives.uv_sphere(1.0, resolution=448)  # ~200k faces each
    b = primitives.uv_sphere(1.0, center=(0.6, 0.2, 0.1), resolution=448)
    seen = []

    def stop_in_the_checks(fraction):
        seen.append(fraction)
        return not 0.0 < fraction < 1.0  # False (cancel) at the first report from inside the call

    with pytest.raises(Cancelled) as raised:
        csg.union(a, b, progress=stop_in_the_checks)
    assert 0.0 < raised.value.fraction < 0.27, seen
    # Three operands fold exactly: the first step checks its two operands in its first 30 %
    # (0.9 / 2 * 0.3 of the whole).
    seen.clear()
    with pytest.raises(Cancelled) as raised:
        csg.union(a, b, a, progress=stop_in_the_checks)
    assert 0.0 < raised.value.fraction < 0.135, seen


def test_autorefine_refuses_what_has_no_manifold_union_naming_faces():
    # One shell passing through itself (a corner pushed through the opposite faces): refused by
    # default, and its autorefinement bounds no outward volume.
    vertices = _cube().vertices.copy()
    vertices[7] = [-0.5, 0.4, 0.3]
    folded = shapekit.Mesh(vertices, _cube().faces)
    with pytest.raises(ValueError, match=r"operand b is self-intersecting: 5 face pairs \(2, 8\), \(7, 9\)"):
        csg.union(_cube((3.0, 0.0, 0.0)), folded)
    with pytest.raises(ValueError, match=r"5 face pairs \(2, 8\).*cannot resolve it.*inward-oriented"):
        csg.union(_cube((3.0, 0.0, 0.0)), folded, self_intersecting="autorefine")
    # The same box twice (every face coplanar with its copy), and a box nested in crossing shells.
    cube = _cube()
    twice = shapekit.Mesh(np.vstack([cube.vertices, cube.vertices]), np.vstack([cube.faces, cube.faces + 8]))
    with pytest.raises(ValueError, match=r"operand a is self-intersecting: 108 face pairs.*cannot resolve"):
        csg.ExactSolid(twice, name="operand a", self_intersecting="autorefine")
    inner = _cube((0.2, 0.2, 0.2), 0.3)
    nested = shapekit.Mesh(
        np.vstack([_two_box_mesh().vertices, inner.vertices]), np.vstack([_two_box_mesh().faces, inner.faces + 16])
    )
    with pytest.raises(ValueError, match=r"cannot resolve.*do not bound a volume"):
        csg.intersection(_cube(), nested, self_intersecting="autorefine")


# ---------------------------------------------------------------- Nef output triangulation


def test_nef_facet_touched_at_a_vertex_triangulates():
    # A sphere inside a box touching its faces at its poles and at four equator vertices leaves
    # those vertices alone inside the box's facets (sphere loops in the Nef structure); CGAL's
    # facet visitor walked them as edge cycles and segfaulted. The volume is the inclusion-
    # exclusion sum of corefinement intersections (points in an odd number of operands) and agrees
    # with a count over a grid of points.
    out = run_isolated("""
        import itertools
        import numpy as np
        from shapekit import csg, primitives
        from shapekit.rays import RayScene
        a = primitives.uv_sphere(resolution=24)
        b = primitives.uv_sphere(resolution=24, center=(0.6, 0.2, 0.1))
        c = primitives.box(1.2, center=(-0.5, 0.3, 0))
        e = primitives.box(2.0)
        for operands in ([a, e], [a, b, c, e]):
            result = csg.symmetric_difference(*operands, engine="nef")
            t = result.topology()
            assert t.is_closed, t
            solids = [csg.ExactSolid(m) for m in operands]
            exact = 0.0
            for k in range(1, len(solids) + 1):
                for subset in itertools.combinations(solids, k):
                    part = subset[0]
                    for s in subset[1:]:
                        part = part.boolean(s, "intersection", engine="corefine")
                    exact += (-2) ** (k - 1) * part.volume
            n = 120
            g = (np.arange(n) + 0.5) / n * 3.0 - 1.3
            points = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
            inside = sum(RayScene(m).contains(points).astype(int) for m in operands) % 2 == 1
            print(t.signed_volume, exact, inside.sum() * (3.0 / n) ** 3)
    """)
    rows = [[float(x) for x in line.split()] for line in out.splitlines() if line.strip()]
    assert len(rows) == 2, out
    for volume, exact, grid_estimate in rows:
        assert volume == pytest.approx(exact, rel=1e-12)
        assert volume == pytest.approx(grid_estimate, rel=0.01)
    assert rows[0][1] == pytest.approx(8.0 - _volume(primitives.uv_sphere(resolution=24)), rel=1e-12)


def _uv(center=(0.0, 0.0, 0.0)):
    return primitives.uv_sphere(resolution=24, center=center)


def _unit(origin=(0.0, 0.0, 0.0)):
    return primitives.box(1.0, center=np.add(origin, 0.5))


# (operation, operands, volume, vertices, triangles, closed, edge-manifold, components), as the
# Nef engine gave them with CGAL's facet visitor before its facets were triangulated here.
NEF_RESULTS = {
    "cubes ^": ("symmetric_difference", lambda: [_unit(), _unit((0.5, 0.5, 0.5))], 1.75, 22, 48, True, False, 1),
    "spheres |": ("union", lambda: [_uv(), _uv((0.6, 0.2, 0.1))], None, 506, 1008, True, True, 1),
    "spheres -": ("difference", lambda: [_uv(), _uv((0.6, 0.2, 0.1))], None, 398, 792, True, True, 1),
    "spheres &": ("intersection", lambda: [_uv(), _uv((0.6, 0.2, 0.1))], None, 290, 576, True, True, 1),
    "spheres ^": ("symmetric_difference", lambda: [_uv(), _uv((0.6, 0.2, 0.1))], None, 664, 1584, True, False, 1),
    "shared edge": ("union", lambda: [_unit(), _unit((1, 1, 0))], 2.0, 14, 24, True, False, 1),
    "shared vertex": ("union", lambda: [_unit(), _unit((1, 1, 1))], 2.0, 15, 24, True, True, 1),
    "shared face": ("union", lambda: [_unit(), _unit((1, 0, 0))], 2.0, 8, 12, True, True, 1),
    "coplanar faces": ("union", lambda: [_unit(), _unit((0.5, 0, 0))], 1.5, 8, 12, True, True, 1),
    "nested": ("difference", lambda: [primitives.box(3), primitives.box(1)], 26.0, 16, 24, True, True, 2),
    "four cubes": ("union", lambda: [_unit((0.5 * i, 0, 0)) for i in range(4)], 2.5, 8, 12, True, True, 1),
    "crossing boxes ^": (
        "symmetric_difference",
        lambda: [primitives.box(2.0), primitives.box(1.2, center=(-0.5, 0.3, 0))],
        6.56,
        20,
        40,
        True,
        False,
        1,
    ),
}


@pytest.mark.parametrize("name", list(NEF_RESULTS))
def test_nef_results_keep_their_volume_and_topology(name):
    op, operands, volume, n_vertices, n_faces, closed, edge_manifold, components = NEF_RESULTS[name]
    meshes = operands()
    result = getattr(csg, op)(*meshes, engine="nef")
    if volume is None:  # two spheres: the corefinement's exact volume
        volume = csg.ExactSolid(meshes[0]).boolean(csg.ExactSolid(meshes[1]), op, engine="corefine").volume
    t = result.topology()
    assert t.signed_volume == pytest.approx(volume, rel=1e-12)
    assert (result.n_vertices, result.n_faces) == (n_vertices, n_faces)
    assert (t.is_closed, t.is_edge_manifold, t.n_components) == (closed, edge_manifold, components)


def _flush_features():
    """A block and the cuts of everyday parts whose faces lie in the block's planes: a pocket and
    a blind hole flush with its top, a step sharing three of its faces, and a second pocket cut
    from the first result."""
    block = primitives.box((2.0, 1.0, 1.0))
    pocket = primitives.box((0.8, 0.6, 0.5), center=(0.0, 0.0, 0.25))
    hole = primitives.cylinder(0.3, 0.5, resolution=32, transform=shapekit.transform.translation((0.5, 0, 0.25)))
    step = primitives.box((1.0, 1.0, 0.5), center=(0.5, 0.0, 0.25))
    second = primitives.box((0.4, 0.2, 0.5), center=(0.7, 0.2, 0.25))
    return block, [("pocket", [pocket]), ("blind hole", [hole]), ("step", [step]), ("two pockets", [pocket, second])]


def test_flush_cuts_of_a_turned_part_are_clean_after_an_stl_round_trip(tmp_path):
    # Turned and moved, the cuts' faces are coplanar with the block's but for rounding; their
    # results are as clean as those of the axis-aligned part (whose faces are exactly coplanar),
    # with the same volumes to the snap's tolerance (points move by at most 4e-10 diagonals),
    # and save as binary STL to a closed manifold.
    turn = shapekit.transform.translation((0.1, -0.2, 0.3)) @ shapekit.transform.rotation([0.3, -0.7, 0.5], 0.83)

    def turned(mesh):
        return shapekit.Mesh(mesh.vertices @ turn[:3, :3].T + turn[:3, 3], mesh.faces)

    block, cuts = _flush_features()
    for name, tools in cuts:
        upright = csg.difference(block, *tools)
        result = csg.difference(turned(block), *map(turned, tools))
        assert csg.check(result, strict=False).is_clean, name
        assert result.topology().signed_volume == pytest.approx(upright.topology().signed_volume, rel=1e-9), name
        result.save(tmp_path / "part.stl")
        loaded = shapekit.load(tmp_path / "part.stl", weld=True)
        t = loaded.topology()
        assert t.is_closed and t.is_edge_manifold and t.is_vertex_manifold and not loaded.split, name
