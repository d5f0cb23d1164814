"""shapekit.csg local updates: cutting an exact solid along a box and joining it again, and CSG
tree edits applied inside a box around the edited node, against fresh evaluations (the same
exact volume: the same solid)."""

import numpy as np
import pytest

from shapekit import csg, primitives, transform
from shapekit.csg import local_update


def _solid(mesh):
    return csg.ExactSolid(mesh)


# ---------------------------------------------------------------- cut and rejoin


def test_cut_parts_hold_the_solid_and_rejoin_to_it():
    sphere = _solid(primitives.uv_sphere(radius=1.0, resolution=48))
    lo, hi = [0.3, -0.41, -0.37], [1.7, 0.63, 0.59]
    inside, outside = sphere._solid.cut(lo, hi)
    box = _solid(local_update._box_mesh(np.array(lo), np.array(hi)))
    assert inside.volume() == (sphere & box).volume
    assert outside.n_faces < sphere.n_faces
    joined = outside.rejoined(inside)
    assert joined.volume() == sphere.volume
    mesh = csg.ExactSolid._wrap(joined).to_mesh()
    topology = mesh.topology()
    assert topology.is_closed and topology.is_edge_manifold and topology.genus == 0
    # A solid that differs from the cut one inside the box only (a bump there) joins to the
    # Boolean's solid.
    bump = _solid(primitives.icosphere(level=2, radius=0.15, center=(1.05, 0.1, 0.05)))
    edited = outside.rejoined((csg.ExactSolid._wrap(inside) | bump)._solid)
    assert edited.volume() == (sphere | bump).volume


def test_cut_misses_or_swallows_the_box():
    sphere = _solid(primitives.icosphere(level=3))
    inside, outside = sphere._solid.cut([3.0, 3.0, 3.0], [4.0, 4.0, 4.0])  # far from it
    assert inside.n_faces == 0 and outside.n_faces == sphere.n_faces
    assert outside.rejoined(inside).volume() == sphere.volume
    inside, outside = sphere._solid.cut([-0.1, -0.1, -0.1], [0.1, 0.1, 0.1])  # within it
    assert inside.n_faces == 12 and outside.n_faces == sphere.n_faces
    assert outside.rejoined(inside).volume() == sphere.volume
    inside, outside = csg.ExactSolid()._solid.cut([2.0, 2.0, 2.0], [3.0, 3.0, 3.0])  # nothing to cut
    assert inside.n_faces == 0 and outside.n_faces == 0
    ball = _solid(primitives.icosphere(level=2, radius=0.2, center=(2.5, 2.5, 2.5)))
    assert outside.rejoined(ball._solid).volume() == ball.volume  # an inside alone is the solid


def test_cut_refuses_a_plane_through_a_vertex_and_rejoin_a_part_that_does_not_fit():
    cube = _solid(primitives.box(size=1.0))  # corners at +-0.5
    with pytest.raises(ValueError, match="a plane of the box passes through vertex"):
        cube._solid.cut([-0.5, -0.2, -0.2], [0.2, 0.2, 0.2])
    with pytest.raises(ValueError, match="lo < hi"):
        cube._solid.cut([0.2, 0.0, 0.0], [0.1, 0.3, 0.3])
    _, outside = cube._solid.cut([0.1, -0.7, -0.7], [0.9, 0.7, 0.7])
    small = _solid(primitives.icosphere(level=1, radius=0.1, center=(0.3, 0.0, 0.0)))
    with pytest.raises(ValueError, match="does not close the cut"):
        outside.rejoined(small._solid)  # leaves the cut open
    crossing = _solid(primitives.box(size=0.4, center=(0.1, 0.0, 0.0)))
    with pytest.raises(ValueError, match=r"off the cut|do not fit|does not close"):
        outside.rejoined(crossing._solid)


def _mesh_of(arrays):
    return csg.solid._mesh_of(arrays)


def test_arrays_of_a_join_are_clean_and_keep_the_faces_away_from_the_box():
    # A drilled block rounds to slivers (the cylinder's points off the box's faces), cleaned
    # near the box at every join and away from it once.
    block = _solid(primitives.box(size=2.0, resolution=4)) - _solid(
        primitives.cylinder(radius=0.5, height=3.0, resolution=32)
    )
    lo, hi = [0.31, -1.3, -0.43], [1.37, 1.3, 0.61]
    inside, outside = block._solid.cut(lo, hi)
    bump = _solid(primitives.icosphere(level=2, radius=0.2, center=(0.8, 0.7, 0.1)))
    box = _solid(local_update._box_mesh(np.array(lo), np.array(hi)))
    for part in (csg.ExactSolid._wrap(inside), csg.ExactSolid._wrap(inside) | bump, csg.ExactSolid._wrap(inside)):
        joined = outside.rejoined(part._solid)
        mesh, full = _mesh_of(outside.arrays_of(joined)), _mesh_of(joined.to_arrays(True))
        topology = mesh.topology()
        assert topology.is_closed and topology.is_edge_manifold and topology.genus == full.topology().genus
        assert csg.check(mesh).is_clean and mesh.report.remaining == 0 and not mesh.report.self_intersecting
        assert mesh.volume == pytest.approx(full.volume, rel=1e-12)
        # Away from the box the faces are the full arrays' own (the cleaning differs at most
        # near the box's faces).
        far = _faces_outside(mesh, lo, hi, 0.2)
        assert far == _faces_outside(full, lo, hi, 0.2) and len(far) > 0
    assert (block - box).volume < mesh.volume


def _faces_outside(mesh, lo, hi, margin):
    """The set of mesh's triangles (as sorted corner coordinates) farther than ``margin`` from
    the box (lo, hi) on some axis."""
    corners = mesh.vertices[mesh.faces]
    away = np.any((corners.max(axis=1) < np.subtract(lo, margin)) | (corners.min(axis=1) > np.add(hi, margin)), axis=1)
    return {tuple(sorted(map(tuple, t))) for t in corners[away]}


def test_arrays_of_a_join_that_grows_the_bounds_are_the_full_arrays():
    two = _solid(primitives.icosphere(level=3)) | _solid(primitives.icosphere(level=3, center=(3.0, 0.0, 0.0)))
    lo, hi = [1.9, -1.2, -1.2], [4.3, 1.2, 1.2]
    inside, outside = two._solid.cut(lo, hi)
    first = outside.rejoined(inside)
    _mesh_of(outside.arrays_of(first))  # sets the sliver tolerance from these bounds
    moved = _solid(primitives.icosphere(level=3, center=(3.1, 0.0, 0.0)))
    joined = outside.rejoined(moved._solid)  # wider bounds: another tolerance
    mesh, full = _mesh_of(outside.arrays_of(joined)), _mesh_of(joined.to_arrays(True))
    assert np.array_equal(mesh.vertices, full.vertices) and np.array_equal(mesh.faces, full.faces)
    with pytest.raises(ValueError, match="not a join of this outside part"):
        outside.arrays_of(two._solid)


# ---------------------------------------------------------------- tree edits


def _sphere(name, at, radius=0.5):
    return csg.Transform(transform.translation(at), csg.Primitive("uv_sphere", radius=radius, resolution=24), name=name)


def _box(name, at, size=0.8):
    return csg.Transform(transform.translation(at), csg.Primitive("box", size=size, resolution=3), name=name)


def _cylinder(name, at):
    return csg.Transform(
        transform.translation(at), csg.Primitive("cylinder", radius=0.2, height=3.0, resolution=16), name=name
    )


def _row(n):
    return [(_box if i % 2 == 0 else _sphere)(f"leaf{i}", (0.7 * i, 0.03 * (i % 3), 0.04 * (i % 2))) for i in range(n)]


def _balanced(nodes):
    nodes = list(nodes)
    while len(nodes) > 1:
        nodes = [nodes[k] | nodes[k + 1] if k + 1 < len(nodes) else nodes[k] for k in range(0, len(nodes), 2)]
    return nodes[0]


# Each tree, the node edited and how: replacing it with the same kind of node at new places.
_TREES = {
    "balanced union": (lambda: _balanced(_row(8)), "leaf5", _sphere, (3.5, 0.0, 0.04)),
    "many-operand union": (lambda: csg.Union(*_row(5)), "leaf2", _box, (1.4, 0.06, 0.0)),
    "drilled, the drill moved": (
        lambda: csg.Union(*_row(3)) - _cylinder("drill", (0.7, 0.0, 0.0)) | _sphere("s3", (2.1, 0.0, 0.0)),
        "drill",
        _cylinder,
        (0.7, 0.0, 0.0),
    ),
    "drilled, a part moved": (
        lambda: csg.Union(*_row(3)) - _cylinder("drill", (0.7, 0.0, 0.0)) | _sphere("s3", (2.1, 0.0, 0.0)),
        "leaf1",
        _sphere,
        (0.7, 0.0, 0.0),
    ),
    "intersected": (
        lambda: (
            (_sphere("ball", (0.3, 0.0, 0.0)) | _box("block", (-0.3, 0.0, 0.0))) & _box("cap", (0.0, 0.0, 0.5), 1.2)
        ),
        "ball",
        _sphere,
        (0.3, 0.0, 0.0),
    ),
}


def _count(monkeypatch, function):
    """The list of results of local_update's ``function`` from now on: calls that returned (a
    plan refused for a plane through a vertex is made again in a moved box)."""
    returned = []
    original = getattr(local_update, function)

    def counted(*args):
        result = original(*args)
        returned.append(result)
        return result

    monkeypatch.setattr(local_update, function, counted)
    return returned


@pytest.mark.parametrize("name", list(_TREES))
def test_tree_edit_applied_locally_is_the_fresh_solid(name, monkeypatch):
    build, edited, make, at = _TREES[name]
    tree = csg.Tree(build(), local_updates=True)
    tree.evaluate()
    local_calls, plans = _count(monkeypatch, "evaluate"), _count(monkeypatch, "build_plan")
    # A first edit (evaluated along its path), a second one (which makes the plan), a small move
    # within the plan's box (reusing it), then a long one (a new plan).
    moves = [(0.01, 0.0, 0.0), (0.02, 0.01, 0.0), (0.035, 0.015, 0.01), (0.0, 0.45, 0.0)]
    for step, move in enumerate(moves):
        tree.replace(edited, make(edited, np.add(at, move)))
        mesh = tree.evaluate()
        solid, fresh = tree.exact_solid(), csg.Tree(tree.root, local_updates=False).exact_solid()
        assert solid.volume == fresh.volume  # the same exact solid
        t, u = mesh.topology(), fresh.to_mesh().topology()
        assert t.is_closed and t.is_edge_manifold and t.genus == u.genus and t.n_components == u.n_components
        assert mesh.report.remaining == 0 and not mesh.report.self_intersecting
        # A plan's results clean and test only the faces near its box, the others kept from its
        # first result: the mesh passes the full test (as float64 and float32) all the same, and
        # its rounded volume is the fresh mesh's.
        assert csg.check(mesh).is_clean
        assert mesh.volume == pytest.approx(fresh.to_mesh().volume, rel=1e-12)
        assert len(local_calls) == step
    assert len(plans) == 2  # the long move left the first plan's box


def test_tree_edit_under_a_symmetric_difference_is_evaluated_along_its_path(monkeypatch):
    root = (_sphere("a", (0.0, 0.0, 0.0)) ^ _box("b", (0.4, 0.0, 0.0))) | _sphere("c", (1.2, 0.0, 0.0))
    tree = csg.Tree(root, local_updates=True)
    tree.evaluate()
    calls = _count(monkeypatch, "evaluate")
    for x in (0.05, 0.06):
        tree.replace("a", _sphere("a", (x, 0.0, 0.0)))
        assert tree.exact_solid().volume == csg.Tree(tree.root).exact_solid().volume
    assert not calls and not tree._plans


def test_an_invalid_node_in_a_planned_place_raises_its_own_error(monkeypatch):
    tree = csg.Tree(_balanced(_row(4)), local_updates=True)
    tree.evaluate()
    for x in (0.71, 0.72):  # the second edit makes the plan
        tree.replace("leaf1", _sphere("leaf1", (x, 0.0, 0.0)))
        tree.evaluate()
    assert tree._plans
    sphere = primitives.uv_sphere(radius=0.5, resolution=24)
    open_mesh = csg.Primitive("mesh", mesh=type(sphere)(sphere.vertices, sphere.faces[:-3]))
    reads = _count(monkeypatch, "evaluate")
    tree.replace("leaf1", csg.Transform(transform.translation((0.73, 0.0, 0.0)), open_mesh, name="leaf1"))
    with pytest.raises(ValueError, match="not closed"):
        tree.evaluate()
    assert not reads  # refused before any local work


def test_small_trees_evaluate_the_path_unless_asked():
    tree = csg.Tree(_balanced(_row(4)))  # the default: local only for solids of 20,000 faces and more
    tree.evaluate()
    tree.replace("leaf1", _sphere("leaf1", (0.72, 0.0, 0.0)))
    tree.evaluate()
    assert tree.last_evaluations == 1 + 2 and not tree._plans  # the new transform and its two ancestors


def _random_leaf(rng, name, at):
    kind = rng.choice(["uv_sphere", "box", "cylinder", "icosphere"])
    if kind == "uv_sphere":
        shape = csg.Primitive(kind, radius=rng.uniform(0.3, 0.6), resolution=16)
    elif kind == "box":
        shape = csg.Primitive(kind, size=rng.uniform(0.4, 0.9), resolution=2)
    elif kind == "cylinder":
        shape = csg.Primitive(kind, radius=rng.uniform(0.15, 0.4), height=rng.uniform(0.5, 2.0), resolution=12)
    else:
        shape = csg.Primitive(kind, level=2, radius=rng.uniform(0.3, 0.6))
    return csg.Transform(transform.translation(at), shape, name=name)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_trees_edited_locally_keep_the_fresh_solid(seed, monkeypatch):
    """Random trees of 3 to 6 overlapping leaves under unions, differences and intersections,
    two random leaves each moved three times in a row by small random steps: every edit after a
    leaf's first applied locally, to the solid of a fresh evaluation, its mesh closed, manifold
    and clean (225 edits of 75 such trees: all local, all equal)."""
    rng = np.random.default_rng(seed)
    local_calls = _count(monkeypatch, "evaluate")
    edits = 0
    for _ in range(4):
        n = int(rng.integers(3, 7))
        places = [rng.uniform([0.0, -0.3, -0.3], [1.5, 0.3, 0.3]) for _ in range(n)]
        leaves = [_random_leaf(rng, f"l{i}", places[i]) for i in range(n)]
        nodes = list(leaves)
        while len(nodes) > 1:
            i = int(rng.integers(len(nodes) - 1))
            op = str(rng.choice(["union", "union", "difference", "intersection"]))
            nodes[i : i + 2] = [csg.Operation(op, nodes[i], nodes[i + 1])]
        tree = csg.Tree(nodes[0], local_updates=True)
        tree.evaluate()
        for k in rng.choice(n, 2, replace=False):
            for _ in range(3):
                places[k] = places[k] + rng.uniform(-0.03, 0.03, 3)
                tree.replace(f"l{k}", csg.Transform(transform.translation(places[k]), leaves[k].child, name=f"l{k}"))
                mesh, solid = tree.evaluate(), tree.exact_solid()
                assert solid.volume == csg.Tree(tree.root, local_updates=False).exact_solid().volume
                if not solid.is_empty:
                    t = mesh.topology()
                    assert t.is_closed and t.is_edge_manifold and csg.check(mesh).is_clean
            edits += 2  # the first of the three is evaluated along its path
    assert len(local_calls) == edits
