"""The exact Booleans' property suite: random pairs of primitives and shared meshes under random
rigid motions and scalings, overlapping, nested, identical, coplanar, nearly coplanar, touching
and apart. Every union, intersection and difference must be closed and (where the exact solid
is a 2-manifold) manifold, free of degenerate, sliver and intersecting triangles, still so after
a float64 (PLY) and a float32 (binary STL) round trip loaded back welded, and keep
vol(A ∪ B) + vol(A ∩ B) = vol(A) + vol(B) and vol(A - B) = vol(A) - vol(A ∩ B) to 1e-9.

``SHAPEKIT_CSG_PAIRS`` sets the number of pairs (make test: the default below; make bench: a
long run); the counts are printed with ``-s``."""

import functools
import os
import warnings
from collections import Counter
from dataclasses import dataclass
from typing import Callable, Dict, List

import numpy as np
import pytest

import shapekit
from conftest import SHARED
from shapekit import csg, primitives, transform

PAIRS = int(os.environ.get("SHAPEKIT_CSG_PAIRS", "30"))
VOLUME_TOLERANCE = 1e-9  # relative to vol(A) + vol(B)
OPERATIONS = ("union", "intersection", "difference")

# Closed, manifold shared meshes (../shared/data/README.md), used where ../shared is present.
SHARED_MESHES = ("decimated-knight.off", "bunny.off", "fertility.off", "fandisk.obj")


def _rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation (3, 3): a normalised Gaussian quaternion's axis and angle."""
    w, *axis = (q := rng.normal(size=4)) / np.linalg.norm(q) * np.sign(q[0])
    return transform.rotation(axis, 2 * np.arccos(min(w, 1.0)))[:3, :3]


def _moved(mesh: shapekit.Mesh, rotation: np.ndarray, scale: float, offset: np.ndarray) -> shapekit.Mesh:
    return shapekit.Mesh(scale * mesh.vertices @ rotation.T + offset, mesh.faces)


def _unit(mesh: shapekit.Mesh) -> shapekit.Mesh:
    """``mesh`` centred on its bounding box and scaled to a unit half-diagonal."""
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    return shapekit.Mesh((mesh.vertices - (lo + hi) / 2) / (np.linalg.norm(hi - lo) / 2), mesh.faces)


@functools.lru_cache(maxsize=None)
def _load_unit(name: str) -> shapekit.Mesh:
    return _unit(shapekit.load(SHARED / "meshes" / name))


def _shapes() -> Dict[str, Callable[[np.random.Generator], shapekit.Mesh]]:
    """Operand makers, each a closed manifold of about unit radius around the origin."""
    shapes: Dict[str, Callable[[np.random.Generator], shapekit.Mesh]] = {
        "box": lambda rng: primitives.box(rng.uniform(0.6, 1.4, 3), resolution=int(rng.integers(1, 4))),
        "uv_sphere": lambda rng: primitives.uv_sphere(1.0, resolution=int(rng.integers(8, 25))),
        "icosphere": lambda rng: primitives.icosphere(int(rng.integers(1, 3))),
        "cylinder": lambda rng: primitives.cylinder(0.7, 1.5, resolution=int(rng.integers(6, 25))),
        "cone": lambda rng: primitives.cone(0.8, 1.5, resolution=int(rng.integers(6, 25))),
        "torus": lambda rng: primitives.torus(0.8, 0.3, resolution=int(rng.integers(12, 25))),
    }
    for name in SHARED_MESHES:
        if (SHARED / "meshes" / name).is_file():
            shapes[name] = lambda rng, name=name: _load_unit(name)
    return shapes


CONVEX = ("box", "uv_sphere", "icosphere", "cylinder", "cone")


@dataclass
class Pair:
    index: int
    kind: str
    a: shapekit.Mesh
    b: shapekit.Mesh
    description: str
    manifold: bool = True  # the exact union, intersection and difference are 2-manifolds


def _axis_box(rng: np.random.Generator, lo: np.ndarray, size: np.ndarray) -> shapekit.Mesh:
    """An axis-aligned box with dyadic corners (exact in double), of resolution 1 to 3."""
    return primitives.box(size, center=lo + size / 2, resolution=int(rng.integers(1, 4)))


KINDS = ("overlapping", "overlapping", "nested", "identical", "coplanar", "nearly coplanar", "touching", "apart")


def make_pair(index: int, shapes: Dict[str, Callable[[np.random.Generator], shapekit.Mesh]], kinds=KINDS) -> Pair:
    """Pair ``index`` of the suite: its kind cycles through ``kinds``, its shapes, motions and
    offsets come from a generator seeded with ``index``."""
    rng = np.random.default_rng(index)
    kind = kinds[index % len(kinds)]
    names = sorted(shapes)
    if kind in ("coplanar", "touching"):
        # Axis-aligned boxes on a grid of 1/8: coincident face planes, shared faces, edges or corners.
        size_a = rng.integers(4, 13, 3) / 8
        a = _axis_box(rng, np.zeros(3), size_a)
        if kind == "coplanar":
            size_b = rng.integers(2, 13, 3) / 8
            lo_b = rng.integers(-4, 9, 3) / 8
            lo_b[rng.integers(3)] = 0.0  # at least one pair of faces in one plane
            description = f"boxes {size_a} and {size_b} at {lo_b}"
        else:
            size_b = rng.integers(4, 13, 3) / 8
            lo_b = rng.integers(-2, 3, 3) / 8  # overlapping a's range on every axis ...
            touching = rng.permutation(3)[: int(rng.integers(1, 4))]
            lo_b[touching] = size_a[touching]  # ... but on these, where a ends: a face, edge or corner
            description = f"boxes {size_a} and {size_b} touching on axes {sorted(touching)}"
        b = _axis_box(rng, lo_b, size_b)
        # The boxes' overlaps along the axes: none negative and two or more zero (touching along an
        # edge or at a corner) make the union not a 2-manifold.
        overlaps = np.minimum(size_a, lo_b + size_b) - np.maximum(0.0, lo_b)
        return Pair(index, kind, a, b, description, manifold=overlaps.min() < 0 or np.sum(overlaps == 0) < 2)
    first = names[int(rng.integers(len(names)))] if kind != "nearly coplanar" else "box"
    a = _moved(shapes[first](rng), _rotation(rng), rng.uniform(0.5, 2.0), rng.uniform(-1, 1, 3))
    if kind == "identical":
        return Pair(index, kind, a, shapekit.Mesh(a.vertices.copy(), a.faces.copy()), f"two copies of {first}")
    if kind == "nested":
        first = CONVEX[int(rng.integers(len(CONVEX)))]
        a = _moved(shapes[first](rng), _rotation(rng), rng.uniform(0.5, 2.0), rng.uniform(-1, 1, 3))
        centre = a.vertices.mean(axis=0)
        inner = shapekit.Mesh(centre + rng.uniform(0.2, 0.8) * (a.vertices - centre), a.faces)
        return Pair(index, kind, a, inner, f"{first} and a copy shrunk about its centre")
    if kind == "nearly coplanar":
        # The coplanar boxes under one random rotation: rounding moves the shared planes apart by ulps.
        rotation, size = _rotation(rng), rng.integers(4, 13, 3) / 8
        shift = np.zeros(3)
        shift[rng.integers(3)] = rng.integers(1, 4) / 8
        box = primitives.box(size, resolution=int(rng.integers(1, 4)))
        a = _moved(box, rotation, 1.0, np.zeros(3))
        b = _moved(shapekit.Mesh(box.vertices + shift, box.faces), rotation, 1.0, np.zeros(3))
        return Pair(index, kind, a, b, f"boxes {size} shifted by {shift}, rotated")
    second = names[int(rng.integers(len(names)))]
    b = _moved(shapes[second](rng), _rotation(rng), rng.uniform(0.5, 2.0), np.zeros(3))
    radius = lambda m: np.linalg.norm(m.vertices - m.vertices.mean(axis=0), axis=1).max()  # noqa: E731
    direction = (d := rng.normal(size=3)) / np.linalg.norm(d)
    reach = radius(a) + radius(b)
    distance = rng.uniform(0.05, 0.8) * reach if kind == "overlapping" else rng.uniform(1.05, 2.0) * reach
    b = shapekit.Mesh(b.vertices + a.vertices.mean(axis=0) + distance * direction, b.faces)
    return Pair(index, kind, a, b, f"{first} and {second} {distance:.3g} apart")


def _volume(mesh: shapekit.Mesh) -> float:
    return mesh.topology().signed_volume if mesh.n_faces else 0.0


def _surface_problems(mesh: shapekit.Mesh, manifold: bool) -> List[str]:
    """What is wrong with a Boolean's result (or its reloaded file) as a clean closed solid. Where
    the exact solid is not a 2-manifold (boxes touching along an edge or at a corner), the
    solids that touch there are reported as intersecting: only the rest is asked of it."""
    if mesh.n_faces == 0:
        return []
    problems = []
    t = mesh.topology()
    if not t.is_closed:
        problems.append("not closed")
    if manifold and not (t.is_edge_manifold and t.is_vertex_manifold and not mesh.split):
        split = f", {len(mesh.split.detached_faces)} faces detached" if mesh.split else ""
        problems.append(f"not manifold (edge {t.is_edge_manifold}, vertex {t.is_vertex_manifold}{split})")
    report = csg.check(mesh, strict=False)
    fields = [f for f in report.__dataclass_fields__ if f != "tolerance" and (manifold or "intersections" not in f)]
    found = {f: len(getattr(report, f)) for f in fields if len(getattr(report, f))}
    if found:
        problems.append("not clean: " + ", ".join(f"{f} {n}" for f, n in found.items()))
    return problems


def _result_problems(op: str, pair: Pair, tmp_path, counts: Counter, volumes: Dict[str, float]) -> List[str]:
    """The problems of one Boolean of the pair: its surface, and its surface after each round trip."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", csg.CleanOutputWarning)  # the surface checks below report it
        result = getattr(csg, op)(pair.a, pair.b)
    counts["results"] += 1
    volumes[op] = _volume(result)
    manifold = pair.manifold or op != "union"
    problems = _surface_problems(result, manifold)
    for suffix in (".ply", ".stl"):
        path = tmp_path / f"result{suffix}"
        result.save(path)
        loaded = shapekit.load(path, weld=True) if result.n_faces else result
        counts["round trips"] += 1
        if loaded.n_faces != result.n_faces:
            problems.append(f"{suffix} round trip: {loaded.n_faces} faces of {result.n_faces}")
        problems += [f"{suffix} round trip: {p}" for p in _surface_problems(loaded, manifold)]
    return problems


def check_pair(pair: Pair, tmp_path, counts: Counter) -> List[str]:
    """Every property of the pair's three Booleans; the problems found, each naming the case."""
    problems = []
    va, vb = _volume(pair.a), _volume(pair.b)
    volumes: Dict[str, float] = {}
    for op in OPERATIONS:
        try:
            problems += [f"{op}: {p}" for p in _result_problems(op, pair, tmp_path, counts, volumes)]
        except Exception as error:  # every operation is defined on these pairs: an error is a problem too
            problems.append(f"{op}: {type(error).__name__}: {error}")
    if len(volumes) == len(OPERATIONS):
        scale = abs(va) + abs(vb)
        union, inter, diff = (volumes[op] for op in OPERATIONS)
        if abs(union + inter - va - vb) > VOLUME_TOLERANCE * scale:
            problems.append(f"vol(A|B) + vol(A&B) = {union + inter!r}, vol(A) + vol(B) = {va + vb!r}")
        if abs(diff - (va - inter)) > VOLUME_TOLERANCE * scale:
            problems.append(f"vol(A-B) = {diff!r}, vol(A) - vol(A&B) = {va - inter!r}")
        counts["volume identities"] += 2
    return [f"pair {pair.index} ({pair.kind}: {pair.description}): {p}" for p in problems]


def _run(pairs: int, tmp_path, kinds=KINDS) -> List[str]:
    shapes = _shapes()
    counts: Counter = Counter()
    problems: List[str] = []
    for index in range(pairs):
        pair = make_pair(index, shapes, kinds)
        counts[f"pairs {pair.kind}"] += 1
        problems += check_pair(pair, tmp_path, counts)
    print(
        f"\ncsg property suite: {pairs} pairs over {len(shapes)} shapes ("
        + ", ".join(f"{k[6:]} {v}" for k, v in sorted(counts.items()) if k.startswith("pairs "))
        + f"), {counts['results']} results, {counts['round trips']} file round trips, "
        f"{counts['volume identities']} volume identities; problems: {len(problems)}"
    )
    return problems


def test_random_pairs_are_clean_closed_solids_of_consistent_volume(tmp_path):
    problems = _run(PAIRS, tmp_path)
    assert not problems, "\n".join(problems[:40])


def test_nearly_coplanar_boxes(tmp_path):
    # Two boxes, one shifted along an axis, under one random rotation: rounding the rotated
    # corners moves the shared face planes apart by ulps. Unsnapped, the exact A - B kept fins
    # about 1e-16 thick along them, which rounded to double were degenerate and crossed each
    # other; the Booleans now first snap such faces onto common planes.
    problems = _run(4, tmp_path, kinds=("nearly coplanar",))
    assert not problems, "\n".join(problems[:40])


@pytest.mark.parametrize("resolution, turn", [(5, 0.0), (1, 3e-14), (3, 1e-12)])
def test_nearly_coplanar_fine_and_turned_boxes(tmp_path, resolution, turn):
    # Boxes whose shared faces are grids of 50 triangles (a large flat region on each side),
    # and a copy turned by an angle far below the sliver tolerance about a random axis: the
    # faces meet at that angle instead of lying parallel. Clean either way, the volumes kept.
    rng = np.random.default_rng(resolution)
    rotation = _rotation(rng)
    box = primitives.box((1.0, 0.75, 0.5), resolution=resolution)
    shifted = shapekit.Mesh(box.vertices + [0.25, 0.0, 0.0], box.faces)
    turned = _moved(shifted, transform.rotation(rng.normal(size=3), turn)[:3, :3], 1.0, np.zeros(3))
    pair = Pair(
        0,
        "nearly coplanar",
        _moved(box, rotation, 1.0, np.zeros(3)),
        _moved(turned, rotation, 1.0, np.zeros(3)),
        f"boxes of resolution {resolution}, the second turned by {turn}",
    )
    problems = check_pair(pair, tmp_path, Counter())
    assert not problems, "\n".join(problems[:40])


def test_the_suite_covers_each_kind_of_pair():
    # The default run draws every kind at least three times, shared meshes or not.
    kinds = Counter(make_pair(i, _shapes()).kind for i in range(PAIRS))
    assert set(kinds) == set(KINDS)
    assert min(kinds.values()) >= 3 or PAIRS < 24


def test_touching_boxes_are_known_solids():
    # The expected volumes of touching pairs: vol(A & B) = 0 whatever they share.
    shapes = _shapes()
    touching = [p for p in (make_pair(i, shapes) for i in range(64)) if p.kind == "touching"]
    assert {p.manifold for p in touching} == {True, False}
    for pair in touching[:4]:
        va, vb = _volume(pair.a), _volume(pair.b)
        assert _volume(csg.intersection(pair.a, pair.b)) == pytest.approx(0.0, abs=1e-12)
        assert _volume(csg.union(pair.a, pair.b)) == pytest.approx(va + vb, rel=1e-12)
