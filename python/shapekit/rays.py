"""Ray queries on Embree 3: :class:`RayScene`.

A scene holds polygon meshes (fan-triangulated inside; every hit names the mesh's own face),
mesh instances placed by 4x4 transforms, and analytic quadrics (spheres and general quadrics
inside a box, as Embree user geometry). Its BVH is built once, on the first query, and reused;
:meth:`RayScene.update` refits it after vertex edits. Queries take numpy batches of rays
(origins and directions of shape (N, 3), float32 used as is, anything else as float64), run
in C++ with the GIL released, threaded across all cores (TBB, blocks of 256 rays). Each block
goes through Embree's 16-wide packets (rtcIntersect16 / rtcOccluded16) when its directions lie
within a narrow cone (camera rays) and through the rtcIntersect1M stream otherwise: measured on
armadillo with 1M rays on 2 cores, packets are 2x slower than the stream on scattered rays and
10-30 % faster on camera rays; a plain rtcIntersect1 loop loses to both (it is used for
scenes with quadrics, whose user-geometry callbacks are written for single rays).

Conventions: ``t`` is measured in units of the direction's length (hit point = origin +
t * direction); a ray hits in [tnear, tfar] (defaults 0 and inf). Geometry is intersected in
float32 (Embree) in the scene's own frame: coordinates relative to the centre of the scene's
bounding box, scaled by a power of two to its size, with each ray moved into that frame in
float64 (an origin far outside the box first moved along the ray to where it enters it). So
hits, containment and the hit distance along the normal are good to a few 1e-7 of the scene's
size wherever the scene lies (a unit box at 1e15, where float32 world coordinates are 1.3e8
apart) and however small it is (1e-30); a grazing ray stretches that error along itself by
1 / cos, and a ray from far away adds the float64 rounding of its own origin and direction
(about 1e-16 of the distance). Closest points and signed distances are computed in float64
relative to each query point. A miss is
``t = inf``, ``mesh_id = face_id = -1`` and NaN for the rest. An empty scene misses every ray,
contains no point, and has no closest point (NaN, -1, distance inf). Rays with NaN or Inf
components, zero-length directions, tnear < 0 or tfar < tnear raise ValueError naming the first
such ray.

Checked mode compares with the numpy reference (:mod:`shapekit.reference.rays`) up to the
limits ``rays.pairs`` (rays or points x triangles) and ``rays.quadric_points`` of
:data:`shapekit.checked.LIMITS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, cast

import numpy as np

from . import _checks, _core
from ._args import size_number
from ._faces import real_array, vertex_array
from .mesh import Mesh, as_mesh
from .polygons import bilinear_coordinates, bilinear_interpolate

__all__ = ["AllHits", "ClosestPoints", "HIT_FIELDS", "RayHits", "RayScene", "random_rays"]

HIT_FIELDS = ("mesh_id", "face_id", "triangle", "u", "v", "normal")


@dataclass(frozen=True)
class RayHits:
    """First hits of N rays. ``t`` (N,) float64, inf on a miss; ``mesh_id`` (N,) int32, the shape
    id in the scene (meshes and quadrics share one numbering), -1 on a miss; ``face_id`` (N,)
    int32, the mesh's polygon (0 for quadrics); ``triangle`` (N,) int32, the fan triangle k of that
    polygon (corners 0, k + 1, k + 2); ``u``, ``v`` (N,) float32 barycentrics on that triangle
    (point = (1-u-v) c0 + u c[k+1] + v c[k+2]); ``normal`` (N, 3) float32 unit geometric normal
    in world space on the side the winding makes outward (the gradient for quadrics);
    ``point`` (N, 3) float64 = origin + t * direction (NaN on a miss), computed on first access.
    Fields left out of :meth:`RayScene.intersect`'s ``fields`` are None."""

    t: np.ndarray
    mesh_id: Optional[np.ndarray] = None
    face_id: Optional[np.ndarray] = None
    triangle: Optional[np.ndarray] = None
    u: Optional[np.ndarray] = None
    v: Optional[np.ndarray] = None
    normal: Optional[np.ndarray] = None
    origins: Optional[np.ndarray] = field(default=None, repr=False)
    directions: Optional[np.ndarray] = field(default=None, repr=False)

    @property
    def point(self) -> np.ndarray:
        cached = self.__dict__.get("_point")
        if cached is None:
            with np.errstate(invalid="ignore"):
                cached = np.asarray(self.origins, float) + self.t[:, None] * np.asarray(self.directions, float)
            cached[~self.hit] = np.nan
            object.__setattr__(self, "_point", cached)
        return np.asarray(cached)

    @property
    def hit(self) -> np.ndarray:
        """(N,) bool: the ray hit something."""
        return self.mesh_id >= 0 if self.mesh_id is not None else np.isfinite(self.t)

    def __len__(self) -> int:
        return len(self.t)


@dataclass(frozen=True)
class AllHits:
    """Every hit along each ray, sorted by t, in CSR form: ray i's hits are
    ``[offsets[i], offsets[i + 1])`` of ``t``, ``mesh_id``, ``face_id``. ``offsets`` int64."""

    offsets: np.ndarray
    t: np.ndarray
    mesh_id: np.ndarray
    face_id: np.ndarray

    @property
    def counts(self) -> np.ndarray:
        """(N,) number of hits of each ray."""
        return np.diff(self.offsets)

    def ray(self, i: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, mesh_id, face_id) of ray i's hits."""
        s = slice(self.offsets[i], self.offsets[i + 1])
        return self.t[s], self.mesh_id[s], self.face_id[s]


@dataclass(frozen=True)
class ClosestPoints:
    """Closest surface points: ``point`` (N, 3), ``mesh_id`` and ``face_id`` (N,) int32,
    ``distance`` (N,) float64 (unsigned)."""

    point: np.ndarray
    mesh_id: np.ndarray
    face_id: np.ndarray
    distance: np.ndarray


class _MeshEntry:
    def __init__(
        self,
        mesh: Mesh,
        vertices: np.ndarray,
        offsets: np.ndarray,
        indices: np.ndarray,
        transform: Optional[np.ndarray],
    ) -> None:
        self.mesh = mesh
        self.vertices = vertices
        self.offsets = offsets
        self.indices = indices
        self.transform = transform

    def world_vertices(self) -> np.ndarray:
        if self.transform is None:
            return np.asarray(self.vertices)
        h = np.c_[self.vertices, np.ones(len(self.vertices))] @ self.transform.T
        return np.asarray(h[:, :3])


class RayScene:
    """An Embree scene of meshes, instances and quadrics, for batched ray queries.

    ``meshes``: a :class:`shapekit.Mesh`, a ``(vertices, faces)`` pair, or a sequence of them;
    ``transforms``: None or one 4x4 matrix (or None) per mesh, acting on column vectors like
    :mod:`shapekit.transform` (a transformed mesh becomes an Embree instance);
    ``quality``: Embree's BVH build quality, ``"low"`` (fastest build), ``"medium"`` or
    ``"high"`` (fastest queries); ``robust``: Embree's robust (watertight) traversal mode,
    on by default so rays through shared edges and vertices do not slip through.
    Mesh ids are the order of addition; :meth:`add_sphere` and :meth:`add_quadric` continue
    the same numbering. Every method is thread-safe: queries run concurrently, while
    :meth:`update`, ``add_*`` and :meth:`commit` wait for the queries in flight and hold new
    ones back until they are done (a reader-writer lock). Scene coordinates are limited to
    ±1e18 (Embree traces in float); rays may start anywhere finite and have any non-zero
    direction length: each is mapped to an equivalent ray Embree can trace.
    """

    def __init__(
        self, meshes: Any = (), transforms: Optional[Sequence[Any]] = None, quality: str = "medium", robust: bool = True
    ) -> None:
        self._scene = _core.rays.RayScene(quality, robust)
        self._shapes: List[Union[_MeshEntry, Dict[str, Any]]] = []
        meshes = _as_mesh_list(meshes)
        if transforms is not None:
            if isinstance(transforms, np.ndarray) and transforms.shape == (4, 4):
                transforms = [transforms]
            transforms = list(transforms)
            if len(transforms) != len(meshes):
                raise ValueError(f"{len(meshes)} meshes but {len(transforms)} transforms")
        for k, mesh in enumerate(meshes):
            self.add_mesh(mesh, None if transforms is None else transforms[k])

    # ------------------------------------------------------------------ building
    def add_mesh(self, mesh: Any, transform: Any = None) -> int:
        """Add a mesh (a Mesh or a ``(vertices, faces)`` pair), optionally placed by a 4x4
        transform. Returns its id."""
        given = mesh if isinstance(mesh, Mesh) else None
        converted = as_mesh(mesh)
        # The scene keeps its own copy of the positions: update() replaces them explicitly.
        vertices = converted.vertices.copy() if given is not None else converted.vertices
        offsets, indices = converted.face_offsets, converted.face_indices
        mesh = given
        xf = _affine(transform)
        shape_id = self._scene.add_mesh(vertices, offsets, indices, xf)
        self._shapes.append(_MeshEntry(mesh, vertices, offsets, indices, xf))
        return shape_id

    def add_sphere(self, radius: float, *, center: Any = (0.0, 0.0, 0.0)) -> int:
        """Add the analytic sphere |p - center| = radius (``center`` (3,)); returns its id (its
        face is 0)."""
        c = np.asarray(center, dtype=float).reshape(3)
        r = size_number(radius, "radius")
        shape_id = self._scene.add_sphere(c, r)
        q = np.array([1, 1, 1, 0, 0, 0, -2 * c[0], -2 * c[1], -2 * c[2], c @ c - r * r])
        self._shapes.append({"kind": "quadric", "q": q, "lo": c - r, "hi": c + r, "sphere": (c, r)})
        return shape_id

    def add_quadric(self, coefficients: Any, lower: Any, upper: Any, transform: Any = None) -> int:
        """Add the quadric A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J = 0
        (``coefficients`` = A..J) clipped to the box ``lower``..``upper``, both in the
        quadric's own frame, placed in the world by an affine 4x4 ``transform`` (column vectors;
        the world quadric is f(M⁻¹ x), still a quadric, so an ellipsoid is a scaled sphere);
        returns its id. Its normal is the gradient (pointing to where the polynomial grows).
        :meth:`closest_point` finds the nearest point of the clipped surface (in world space)."""
        q = np.asarray(coefficients, dtype=float).reshape(-1)
        lo = np.asarray(lower, dtype=float).reshape(-1)
        hi = np.asarray(upper, dtype=float).reshape(-1)
        xf = _affine(transform)
        shape_id = self._scene.add_quadric(q, lo, hi, xf)
        self._shapes.append({"kind": "quadric", "q": q, "lo": lo, "hi": hi, "sphere": None, "transform": xf})
        return shape_id

    def update(self, mesh_id: int, vertices: Any = None) -> None:
        """Take new vertex positions for mesh ``mesh_id``: ``vertices`` (same count), or, if None,
        the current ``vertices`` of the Mesh it was built from (after in-place edits). The BVH is
        refit (not rebuilt) at the next query."""
        entry = self._mesh_entry(mesh_id)
        if vertices is None:
            if entry.mesh is None:
                raise ValueError(f"mesh {mesh_id} was given as arrays: pass the new vertices")
            vertices = entry.mesh.vertices
        new = np.array(vertices, dtype=float)
        self._scene.update_mesh(int(mesh_id), new)
        entry.vertices = new

    def commit(self) -> "RayScene":
        """Build the BVH now (queries do it on demand)."""
        self._scene.commit()
        return self

    @property
    def n_shapes(self) -> int:
        return len(self._shapes)

    def _mesh_entry(self, mesh_id: int) -> _MeshEntry:
        index = int(mesh_id)
        entry = self._shapes[index] if 0 <= index < len(self._shapes) else None
        if not isinstance(entry, _MeshEntry):
            raise ValueError(f"{mesh_id} is not the id of a mesh in this scene ({len(self._shapes)} shapes)")
        return entry

    # ------------------------------------------------------------------ queries
    def intersect(
        self, origins: Any, directions: Any, tnear: Any = None, tfar: Any = None, fields: Sequence[str] = HIT_FIELDS
    ) -> RayHits:
        """First hit of each ray (see :class:`RayHits`). ``fields``: which of ``HIT_FIELDS``
        ("mesh_id", "face_id", "triangle", "u", "v", "normal") to compute besides ``t``, the
        others None: each costs a write of N values into new memory (all of them are 32 bytes
        a ray, ``t`` alone 8), so a caller that needs only distances and ids runs up to a third
        faster on cheap rays. Float32 origins and directions are traced as they are."""
        origins, directions = _rays_arrays(origins, directions)
        fields = [str(f) for f in ([fields] if isinstance(fields, str) else fields)]
        unknown = sorted(set(fields) - set(HIT_FIELDS) - {"t"})
        if unknown:
            raise ValueError(f"unknown hit fields {unknown}; choose from t, {', '.join(HIT_FIELDS)}")
        raw = self._scene.intersect(origins, directions, tnear, tfar, 0, fields)
        found = {name: getattr(raw, name) for name in ("t", *HIT_FIELDS)}
        hits = RayHits(**found, origins=origins, directions=directions)
        return _checks.rays.intersect(hits, self, origins, directions, tnear, tfar)

    def occluded(self, origins: Any, directions: Any, tnear: Any = None, tfar: Any = None) -> np.ndarray:
        """(N,) bool: anything in [tnear, tfar] along the ray (shadow rays; stops at the first hit)."""
        origins, directions = _rays_arrays(origins, directions)
        result = self._scene.occluded(origins, directions, tnear, tfar)
        return _checks.rays.occluded(result, self, origins, directions, tnear, tfar)

    def all_hits(self, origins: Any, directions: Any, tnear: Any = None, tfar: Any = None) -> AllHits:
        """Every hit along each ray, sorted by t (see :class:`AllHits`).

        Collected in one traversal per ray by an Embree intersection-filter callback that
        records each candidate and rejects it (so traversal goes on), then sorted. Duplicates are
        merged: the same face twice (the diagonal of a fan-triangulated polygon) and two faces of
        the same mesh at the same t (within 1e-6 relative) facing the ray the same way (a ray
        through a shared edge crosses once). Two faces at the same t facing opposite ways (a ray
        grazing a silhouette edge) stay two hits, so the parity is kept. A ray hitting a closed
        mesh thus has an even number of hits when it starts outside."""
        origins, directions = _rays_arrays(origins, directions)
        result = AllHits(*self._scene.all_hits(origins, directions, tnear, tfar))
        return _checks.rays.all_hits(result, self, origins, directions, tnear, tfar)

    def contains(
        self, points: Any, mesh_id: Optional[int] = None, directions: int = 3, method: str = "vote+winding"
    ) -> np.ndarray:
        """(N,) bool: the point is inside a shape of the scene, or of shape ``mesh_id`` only.
        ``method="vote"``: the parity of the hits along ``directions`` (1..7) fixed ray
        directions, the majority deciding (ties: outside), casting stopped once the majority is
        reached; meaningful for closed (watertight) shapes. On meshes using every edge an even
        number of times, in a robust scene, the first ray alone decides where its crossings are
        clear of edges, transversal and away from the point. ``"vote+winding"`` (default): the
        same, and where the cast rays disagreed (a ray grazed an edge or slipped through a gap)
        the generalized winding number (>= 1/2) decides, when the selection holds only meshes.
        ``"winding"``: the winding number for every point, O(triangles) per point, which also
        answers sensibly for open and self-intersecting meshes. Non-finite points are outside;
        overlapping shapes count separately (inside either is inside)."""
        pts = _as_points(points)
        n_dirs = int(directions)
        if not 1 <= n_dirs <= 7:
            raise ValueError(f"directions must be between 1 and 7, got {directions}")
        shape = self._shape_index(mesh_id)
        result = self._scene.contains(pts, n_dirs, shape, method)
        return _checks.rays.contains(result, self, pts, shape, n_dirs, method)

    def winding_number(self, points: Any, mesh_id: Optional[int] = None) -> np.ndarray:
        """(N,) float generalized winding number (Jacobson et al. 2013) of the scene's meshes
        (summed; quadrics skipped), or of mesh ``mesh_id``, around each point: 1 inside a
        closed outward mesh, 0 outside, fractional near holes. Exact solid angles, O(triangles)
        per point, threaded."""
        pts = _as_points(points)
        shape = self._shape_index(mesh_id)
        result = self._scene.winding_number(pts, shape)
        return _checks.rays.winding_number(result, self, pts, shape)

    def _shape_index(self, mesh_id: Optional[int]) -> int:
        shape = -1 if mesh_id is None else int(mesh_id)
        if shape >= len(self._shapes) or (mesh_id is not None and shape < 0):
            raise ValueError(f"{mesh_id} is not a shape of this scene ({len(self._shapes)} shapes)")
        return shape

    def closest_point(self, points: Any) -> ClosestPoints:
        """Closest point of the scene's surfaces to each of the (N, 3) ``points``: Embree point
        queries visit the shapes whose bounds are within the best distance so far, in float64,
        with point-triangle projection for meshes, the closed form for spheres, and for a
        general quadric clipped to its box the Lagrange conditions x = (I + 2λA)⁻¹(p − λb)
        solved exactly in A's eigenbasis (all real roots of the rational f(x(λ)) = 0, the
        degenerate and singular cases included), plus the same in 2D for the conic in each box
        face and the surface's crossings of the box edges, in world space (so also under
        non-rigid placements). Returns :class:`ClosestPoints`: point (N, 3), mesh_id, face_id
        (0 on quadrics), unsigned distance (N,) in the scene's units. Non-finite points get
        NaN, -1, inf. Checked mode compares quadrics (up to 2000 points) with a sampling
        reference."""
        pts = _as_points(points)
        result = ClosestPoints(*self._scene.closest_point(pts))
        return _checks.rays.closest_point(result, self, pts)

    def signed_distance(self, points: Any, mesh_id: Optional[int] = None) -> np.ndarray:
        """(N,) distance from each of the (N, 3) points to the closest surface point (of any
        shape, quadrics included), negative inside (:meth:`contains`, of shape ``mesh_id`` or
        of any). Meaningful for closed shapes: watertight meshes, spheres, quadrics whose
        clipped surface is closed (an ellipsoid inside its box)."""
        pts = _as_points(points)
        distance = self.closest_point(pts).distance
        inside = self.contains(pts, mesh_id)
        return np.where(inside, -distance, distance)

    def interpolate(self, hits: RayHits, attribute: Any, quads: str = "triangles") -> np.ndarray:
        """Per-vertex attributes (normals, colours, UVs, ...) interpolated at the hits with
        their barycentrics. ``attribute``: an (n_vertices, k) or (n_vertices,) array for a
        one-mesh scene, or a dict / sequence giving one array per mesh id. ``quads="bilinear"``
        interpolates hits on quad faces bilinearly over the quad instead of over its fan
        triangle (:func:`shapekit.polygons.bilinear_coordinates` of the hit point). Rows of
        misses (and of shapes without an attribute) are NaN. Returns (N, k) (or (N,)) float64."""
        if quads not in ("triangles", "bilinear"):
            raise ValueError(f"quads must be 'triangles' or 'bilinear', got {quads!r}")
        missing = [f for f in ("mesh_id", "face_id", "triangle", "u", "v") if getattr(hits, f) is None]
        if missing:
            raise ValueError(f"interpolate needs hits with {', '.join(missing)} (intersect's fields)")
        mesh_ids, face_ids, triangles, hit_u, hit_v = (
            cast(np.ndarray, getattr(hits, f)) for f in ("mesh_id", "face_id", "triangle", "u", "v")
        )
        per_mesh = (
            attribute
            if isinstance(attribute, (dict, list, tuple))
            else {i: attribute for i, s in enumerate(self._shapes) if isinstance(s, _MeshEntry)}
        )
        if isinstance(per_mesh, (list, tuple)):
            per_mesh = dict(enumerate(per_mesh))
        first = next((np.asarray(a) for a in per_mesh.values() if a is not None), None)
        if first is None:
            raise ValueError("no attribute array given")
        tail = first.shape[1:]
        out = np.full((len(hits.t),) + tail, np.nan)
        for mesh_id, values in per_mesh.items():
            if values is None:
                continue
            entry = self._mesh_entry(mesh_id)
            values = np.asarray(values, dtype=float)
            if len(values) != len(entry.vertices) or values.shape[1:] != tail:
                raise ValueError(
                    f"the attribute of mesh {mesh_id} has shape {values.shape}; "
                    f"expected ({len(entry.vertices)},) + {tail}"
                )
            rows = np.flatnonzero(mesh_ids == mesh_id)
            if not len(rows):
                continue
            start = entry.offsets[face_ids[rows]].astype(np.int64)
            k = triangles[rows].astype(np.int64)
            c0 = entry.indices[start]
            c1 = entry.indices[start + k + 1]
            c2 = entry.indices[start + k + 2]
            u = hit_u[rows].astype(float)
            v = hit_v[rows].astype(float)
            w = np.stack([1 - u - v, u, v], axis=1)
            w = w.reshape(w.shape + (1,) * len(tail))
            out[rows] = w[:, 0] * values[c0] + w[:, 1] * values[c1] + w[:, 2] * values[c2]
            if quads == "bilinear":
                faces = face_ids[rows]
                on_quad = np.flatnonzero(np.diff(entry.offsets)[faces] == 4)
                if len(on_quad):
                    corners = entry.indices[entry.offsets[faces[on_quad]][:, None] + np.arange(4)]
                    uv = bilinear_coordinates(entry.world_vertices()[corners], hits.point[rows[on_quad]])
                    out[rows[on_quad]] = bilinear_interpolate(values[corners], uv)
        return out


def _rays_arrays(origins: Any, directions: Any) -> Tuple[np.ndarray, np.ndarray]:
    """Origins and directions as arrays of a real dtype: both float32 if both are (traced as they
    are), else float64."""
    o, d = real_array(origins, "origins", True), real_array(directions, "directions", True)
    if o.dtype != d.dtype:
        o, d = o.astype(np.float64), d.astype(np.float64)
    return o, d


def random_rays(points: Any, n: int, seed: Optional[int] = 0) -> "tuple[np.ndarray, np.ndarray]":
    """Rays from a sphere around ``points`` aimed at random points of their bounding box.

    The sphere is centred on the box (of the (m, 3) array ``points``, or of a Mesh's vertices)
    with the box's diagonal as radius; origins are uniform on it and each direction (not
    normalised) runs from its origin to a point drawn uniformly in the box, so ``t`` in [0, 1]
    spans origin to target. Returns ``(origins, directions)``, both (n, 3) float64 arrays; the
    same ``seed`` gives the same rays. A workload of scattered rays for tests and timing."""
    pts = _as_points(points.vertices if hasattr(points, "vertices") else points)
    if len(pts) == 0:
        raise ValueError("random_rays needs at least one point to bound")
    rng = np.random.default_rng(seed)
    lo, hi = pts.min(0), pts.max(0)
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo)
    on_sphere = rng.normal(size=(int(n), 3))
    origins = centre + on_sphere / np.linalg.norm(on_sphere, axis=1, keepdims=True) * radius
    return origins, lo + rng.random((int(n), 3)) * (hi - lo) - origins


def _affine(transform: Any) -> Optional[np.ndarray]:
    """A 4x4 affine transform as float64, or None."""
    if transform is None:
        return None
    xf = np.asarray(transform, dtype=float)
    if xf.shape != (4, 4):
        raise ValueError(f"a transform must be a 4x4 matrix, got shape {xf.shape}")
    if not np.allclose(xf[3], [0, 0, 0, 1]):
        raise ValueError("projective transforms are not supported (the last row must be 0 0 0 1)")
    return xf


def _as_mesh_list(meshes: Any) -> List[Any]:
    if isinstance(meshes, Mesh):
        return [meshes]
    if isinstance(meshes, tuple) and len(meshes) == 2 and not isinstance(meshes[0], (Mesh, tuple)):
        return [meshes]  # one (vertices, faces) pair
    return list(meshes)


def _as_points(points: Any) -> np.ndarray:
    return vertex_array(points, "points")
