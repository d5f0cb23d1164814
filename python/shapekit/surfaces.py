# Past 800 lines for a reason: the Surface base class holds what every kind shares
# (derivatives, curvatures, tessellation, ray intersection); each kind below it is short.
"""Parametric surfaces: bicubic patches from basis matrices (the Utah teapot), tensor-product
Bezier and B-spline / NURBS surfaces, surfaces of revolution and sweeps, the sphere, torus and
quadrics; their derivatives, normals and curvatures, tessellation into a :class:`shapekit.Mesh`
and ray intersection by Newton iteration.

A surface is a set of patches (one for most surfaces, 32 for the teapot), each on the
parameter rectangle ``domain`` = (u0, u1, v0, v1). ``surface.derivatives(u, v, order, patch)``
returns (n, terms, 3) with terms S, Su, Sv (order 1) and Suu, Suv, Svv (order 2);
``evaluate``, ``normals`` (unit Su × Sv) and ``curvatures`` (Gaussian and mean, from the first
and second fundamental forms) build on it. Bicubic patches and B-spline / NURBS surfaces are
evaluated in C++ (TBB, GIL released; ``BSplineSurface.grid`` contracts the u basis once per row);
the analytic surfaces are closed-form numpy.

:meth:`Surface.tessellate` samples every patch on a uniform (nu + 1) x (nv + 1) grid and welds
coincident vertices, so neighbouring patches share their boundary vertices (crack-free) and a
degenerate edge (a pole) collapses to one vertex with triangles around it. With
``tolerance=`` the resolution is chosen per *edge class* (the u or v direction of a patch, joined
with every direction of a neighbour that shares that boundary edge), starting from a
second-derivative bound and rescaled by sqrt(error / tolerance) per class (refining where the
bound is missed, coarsening where it is beaten) until the measured parametric chordal error of
every patch is at most the tolerance; the error falls as O(h²) with the parameter step h
(measured: halving h divides it by ~4).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, cast

import numpy as np

from . import _checks, _core
from ._args import require_finite
from ._teapot import control_points as _teapot_control_points
from .curves import BSplineCurve, Curve, FunctionCurve, basis_matrix, check_output_size
from .mesh import Mesh
from .rays import RayScene

__all__ = [
    "Surface",
    "BicubicPatches",
    "BSplineSurface",
    "FunctionSurface",
    "Curvatures",
    "Tessellation",
    "SurfaceHits",
    "bezier_surface",
    "teapot",
    "sphere",
    "torus",
    "ellipsoid",
    "cylinder",
    "cone",
    "elliptic_paraboloid",
    "hyperbolic_paraboloid",
    "hyperboloid",
    "revolution",
    "sweep",
]

_TERMS = {0: 1, 1: 3, 2: 6}


class Curvatures(NamedTuple):
    """Per point (n,): ``gaussian`` K = (LN - M²) / (EG - F²), ``mean`` H = (EN - 2FM + GL) /
    (2 (EG - F²)) and the principal curvatures ``k1 >= k2`` = H ± √(H² - K), with L, M, N taken
    along the unit normal Su × Sv / |Su × Sv| (a sphere with outward normals: K = 1/r², H = -1/r)."""

    gaussian: np.ndarray
    mean: np.ndarray
    k1: np.ndarray
    k2: np.ndarray


@dataclass
class Tessellation:
    """A tessellated surface: ``mesh`` (welded quads, triangles at poles), per face its ``patch``
    (m,) and per face corner its ``corner_uv`` (n_corners, 2) aligned with ``mesh.face_indices``,
    the grid ``resolution`` (n_patches, 2) used per patch, and ``max_error``: the largest
    measured parametric chordal error (distance between S at a triangle's sample parameters and
    the triangle's linear interpolation there), when measured."""

    mesh: Mesh
    patch: np.ndarray
    corner_uv: np.ndarray
    resolution: np.ndarray
    max_error: Optional[float] = None


class SurfaceHits(NamedTuple):
    """Ray hits on a parametric surface: ``hit`` (n,) bool, ``t`` (n,) (inf on a miss; point =
    origin + t · direction), ``patch`` (n,) int (-1 on a miss), ``u``, ``v`` (n,), ``point`` (n, 3),
    ``normal`` (n, 3) unit Su × Sv, ``iterations`` (n,) Newton steps taken, ``converged`` (n,)."""

    hit: np.ndarray
    t: np.ndarray
    patch: np.ndarray
    u: np.ndarray
    v: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray


def _params(u: Any, v: Any) -> Tuple[np.ndarray, np.ndarray]:
    u = np.ascontiguousarray(np.asarray(u, float).reshape(-1))
    v = np.ascontiguousarray(np.asarray(v, float).reshape(-1))
    if u.shape != v.shape:
        raise ValueError(f"u and v must have the same length, got {u.shape} and {v.shape}")
    return u, v


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.asarray(np.einsum("ij,ij->i", a, b))


class Surface:
    """Base class: ``n_patches`` patches, each on the rectangle ``domain`` = (u0, u1, v0, v1)."""

    n_patches: int = 1
    domain: Tuple[float, float, float, float] = (0.0, 1.0, 0.0, 1.0)

    def derivatives(self, u: Any, v: Any, order: int = 1, patch: Any = None) -> np.ndarray:
        """(n, terms, 3): S, then Su, Sv (order >= 1), then Suu, Suv, Svv (order 2) at (u[k], v[k])
        on patch[k] (default 0)."""
        raise NotImplementedError

    def _patch_ids(self, patch: Any, n: int) -> np.ndarray:
        if patch is None:
            return np.zeros(n, np.int32)
        p = np.asarray(patch)
        if p.size and not np.issubdtype(p.dtype, np.integer):
            raise ValueError(f"patch ids must be integers, got {p.dtype}")
        p = np.broadcast_to(p.astype(np.int32), (n,)).copy() if p.ndim == 0 else p.astype(np.int32).reshape(-1)
        if p.shape != (n,):
            raise ValueError(f"patch must be a scalar or have shape ({n},), got {p.shape}")
        bad = np.flatnonzero((p < 0) | (p >= self.n_patches))
        if len(bad):
            raise ValueError(f"patch[{bad[0]}] = {p[bad[0]]} but the surface has {self.n_patches} patches")
        return p

    def evaluate(self, u: Any, v: Any, patch: Any = None) -> np.ndarray:
        """Points (n, 3) at (u[k], v[k]) on patch[k]."""
        return self.derivatives(u, v, 0, patch)[:, 0]

    def normals(self, u: Any, v: Any, patch: Any = None) -> np.ndarray:
        """Unit normals (n, 3) Su × Sv / |Su × Sv| (NaN where the surface is singular, e.g. a pole)."""
        d = self.derivatives(u, v, 1, patch)
        n = np.cross(d[:, 1], d[:, 2])
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.asarray(n / np.linalg.norm(n, axis=1, keepdims=True))

    def curvatures(self, u: Any, v: Any, patch: Any = None) -> Curvatures:
        """Gaussian, mean and principal curvatures (1/length) at the parameters (see :class:`Curvatures`)."""
        d = self.derivatives(u, v, 2, patch)
        su, sv = d[:, 1], d[:, 2]
        n = np.cross(su, sv)
        with np.errstate(invalid="ignore", divide="ignore"):
            n = n / np.linalg.norm(n, axis=1, keepdims=True)
            E, F, G = _dot(su, su), _dot(su, sv), _dot(sv, sv)
            L, M, N = _dot(d[:, 3], n), _dot(d[:, 4], n), _dot(d[:, 5], n)
            det = E * G - F * F
            K = (L * N - M * M) / det
            H = (E * N - 2 * F * M + G * L) / (2 * det)
            root = np.sqrt(np.maximum(H * H - K, 0.0))
        return Curvatures(K, H, H + root, H - root)

    def grid(self, nu: int, nv: int, patch: int = 0) -> np.ndarray:
        """Points (nu, nv, 3) on an nu x nv grid of equally spaced parameters over ``patch``."""
        u0, u1, v0, v1 = self.domain
        uu, vv = np.meshgrid(np.linspace(u0, u1, int(nu)), np.linspace(v0, v1, int(nv)), indexing="ij")
        return self.evaluate(uu.ravel(), vv.ravel(), np.full(uu.size, patch)).reshape(int(nu), int(nv), 3)

    def u_curve(self, u: float, patch: int = 0) -> FunctionCurve:
        """The coordinate curve u = ``u`` of ``patch``: C(v) = S(u, v) over the patch's v range, a
        :class:`shapekit.curves.FunctionCurve` with the surface's exact derivatives (C' = Sv,
        C'' = Svv), so its length, curvature and adaptive polylines are those of the surface."""
        return self._coordinate_curve(float(u), patch, along_v=True)

    def v_curve(self, v: float, patch: int = 0) -> FunctionCurve:
        """The coordinate curve v = ``v`` of ``patch``: C(u) = S(u, v) over the u range, with
        C' = Su and C'' = Suu (see :meth:`u_curve`)."""
        return self._coordinate_curve(float(v), patch, along_v=False)

    def _coordinate_curve(self, fixed: float, patch: int, along_v: bool) -> FunctionCurve:
        u0, u1, v0, v1 = self.domain
        lo, hi = (u0, u1) if along_v else (v0, v1)
        if not lo <= fixed <= hi:
            raise ValueError(f"{'u' if along_v else 'v'} = {fixed} lies outside the domain {self.domain}")
        self._patch_ids(patch, 1)
        terms = (0, 2, 5) if along_v else (0, 1, 3)  # S, Sv, Svv or S, Su, Suu

        def at(t: np.ndarray, order: int) -> np.ndarray:
            k, ids = np.full_like(t, fixed), np.full(len(t), patch)
            return self.derivatives(k, t, order, ids) if along_v else self.derivatives(t, k, order, ids)

        return FunctionCurve(
            lambda t: at(t, 0)[:, 0],
            (v0, v1) if along_v else (u0, u1),
            derivative=lambda t: at(t, 1)[:, terms[1]],
            second_derivative=lambda t: at(t, 2)[:, terms[2]],
        )

    def coordinate_curves(
        self, nu: int = 9, nv: int = 9, samples: int = 64, patch: int = 0
    ) -> Tuple[np.ndarray, np.ndarray]:
        """Polylines of the u- and v-curves of ``patch`` for drawing: ``nu`` curves u = const at
        equally spaced u (each sampled at ``samples`` v values) as (nu, samples, 3), and ``nv``
        curves v = const as (nv, samples, 3)."""
        nu, nv, samples = int(nu), int(nv), int(samples)
        if nu < 1 or nv < 1 or samples < 2:
            raise ValueError(f"need nu, nv >= 1 and samples >= 2, got {nu}, {nv}, {samples}")
        u0, u1, v0, v1 = self.domain
        check_output_size((nu + nv) * samples * 3, "coordinate curves")
        us, vs = np.linspace(u0, u1, nu), np.linspace(v0, v1, nv)
        ts_v, ts_u = np.linspace(v0, v1, samples), np.linspace(u0, u1, samples)
        ids = np.full((nu * samples,), patch)
        u_lines = self.evaluate(np.repeat(us, samples), np.tile(ts_v, nu), ids).reshape(nu, samples, 3)
        ids = np.full((nv * samples,), patch)
        v_lines = self.evaluate(np.tile(ts_u, nv), np.repeat(vs, samples), ids).reshape(nv, samples, 3)
        return u_lines, v_lines

    # ------------------------------------------------------------------ tessellation
    def tessellate(
        self, resolution: Any = 16, *, tolerance: Optional[float] = None, max_resolution: int = 1024
    ) -> Tessellation:
        """A welded :class:`shapekit.Mesh` of the surface: every patch as a grid of
        ``resolution`` (an int or (nu, nv)) quads, or, with ``tolerance`` (length units), the
        coarsest per-edge-class resolution whose measured chordal error is <= tolerance. Shared
        boundary vertices are welded (crack-free); quads collapsed at a pole become triangles."""
        if tolerance is not None:
            return self._tessellate_adaptive(float(tolerance), int(max_resolution))
        given = np.asarray(resolution)
        res = np.broadcast_to(given.astype(np.int64), (2,)) if given.shape in ((), (1,), (2,)) else None
        if res is None or np.any(res < 1):
            raise ValueError(f"resolution must be a positive int or a (nu, nv) pair, got {resolution!r}")
        per_patch = np.tile(res, (self.n_patches, 1))
        return self._tessellate(per_patch)

    def _grid_samples(self, resolution: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per patch the uniform grid's (patch, u, v) arrays, concatenated, with offsets."""
        u0, u1, v0, v1 = self.domain
        pid, us, vs, starts = [], [], [], [0]
        for p, (nu, nv) in enumerate(resolution):
            uu, vv = np.meshgrid(np.linspace(u0, u1, nu + 1), np.linspace(v0, v1, nv + 1), indexing="ij")
            us.append(uu.ravel())
            vs.append(vv.ravel())
            pid.append(np.full(uu.size, p, np.int32))
            starts.append(starts[-1] + uu.size)
        return np.concatenate(pid), np.concatenate(us), np.concatenate(vs), np.array(starts)

    def _tessellate(self, resolution: np.ndarray, measure: bool = False) -> Tessellation:
        n_vertices = int(np.sum(np.prod(resolution + 1, axis=1)))
        check_output_size(n_vertices * 12, "tessellation")
        pid, us, vs, starts = self._grid_samples(resolution)
        points = self.evaluate(us, vs, pid)
        patch_quads: List[np.ndarray] = []
        patch_ids: List[np.ndarray] = []
        for p, (nu, nv) in enumerate(resolution):
            i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
            a = starts[p] + i * (nv + 1) + j
            # Counter-clockwise in (u, v): the normal is Su x Sv.
            patch_quads.append(np.stack([a, a + nv + 1, a + nv + 2, a + 1], -1).reshape(-1, 4))
            patch_ids.append(np.full(nu * nv, p, np.int32))
        quads = np.concatenate(patch_quads)
        face_patch = np.concatenate(patch_ids)
        uv = np.stack([us, vs], 1)
        scale = float(np.ptp(points, axis=0).max()) if len(points) else 1.0
        offsets = np.arange(0, 4 * len(quads) + 1, 4, dtype=np.int32)
        welded = _core.repair.weld_vertices(
            points, offsets, quads.astype(np.int32).ravel(), 1e-9 * max(scale, 1e-300), False
        )
        vmap = np.asarray(welded.vertex_map)
        corners = vmap[quads]
        # Drop corners equal to their successor (a collapsed pole edge): quads become triangles.
        keep = corners != np.roll(corners, -1, axis=1)
        sizes = keep.sum(1)
        good = sizes >= 3
        keep &= good[:, None]
        indices = corners[keep]
        corner_uv = uv[quads[keep]]
        face_offsets = np.concatenate([[0], np.cumsum(sizes[good])])
        with warnings.catch_warnings():
            # Expected where patches only touch at a point (the teapot's handle meets the body
            # at one control point): the split is kept in mesh.split, not warned about.
            warnings.simplefilter("ignore")
            mesh = Mesh(np.asarray(welded.vertices), (face_offsets, indices))
        tess = Tessellation(mesh, face_patch[good], corner_uv, resolution.copy())
        if measure:
            tess.max_error = float(self._patch_errors(tess).max(initial=0.0))
        return tess

    def _patch_errors(self, tess: Tessellation) -> np.ndarray:
        """Per patch the largest parametric chordal error over its triangles (fan of each face),
        sampled at the triangle's centroid and edge midpoints."""
        mesh = tess.mesh
        offsets, indices = mesh.face_offsets, mesh.face_indices
        sizes = np.diff(offsets)
        first = np.repeat(offsets[:-1], sizes - 2)
        k = np.arange(len(first)) - np.repeat(np.cumsum(sizes - 2) - (sizes - 2), sizes - 2)
        tri_corner = np.stack([first, first + k + 1, first + k + 2], 1)
        tri_patch = np.repeat(tess.patch, sizes - 2)
        P = mesh.vertices[indices[tri_corner]]
        UV = tess.corner_uv[tri_corner]
        bary = np.array([[1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0], [0, 0.5, 0.5], [0.5, 0, 0.5]])
        errors = np.zeros(self.n_patches)
        for b in bary:
            uv = np.einsum("c,tcd->td", b, UV)
            lin = np.einsum("c,tcd->td", b, P)
            d = np.linalg.norm(self.evaluate(uv[:, 0], uv[:, 1], tri_patch) - lin, axis=1)
            np.maximum.at(errors, tri_patch, d)
        return errors

    def _edge_classes(self) -> np.ndarray:
        """class id per (patch, direction): directions joined across shared boundary edges."""
        parent = list(range(2 * self.n_patches))

        def find(x: int) -> int:
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        u0, u1, v0, v1 = self.domain
        s = np.linspace(0, 1, 5)
        # Edges: v = v0 and v = v1 run along u (direction 0); u = u0 and u = u1 run along v (1).
        params = [
            (u0 + (u1 - u0) * s, np.full(5, v0), 0),
            (u0 + (u1 - u0) * s, np.full(5, v1), 0),
            (np.full(5, u0), v0 + (v1 - v0) * s, 1),
            (np.full(5, u1), v0 + (v1 - v0) * s, 1),
        ]
        pid = np.repeat(np.arange(self.n_patches), 5)
        pts = [
            self.evaluate(np.tile(pu, self.n_patches), np.tile(pv, self.n_patches), pid).reshape(-1, 5, 3)
            for pu, pv, _ in params
        ]
        scale = max(float(np.ptp(np.concatenate(pts).reshape(-1, 3), axis=0).max()), 1e-300)
        seen: Dict[bytes, int] = {}
        for (_, _, direction), edge_pts in zip(params, pts):
            for p in range(self.n_patches):
                e = edge_pts[p]
                if np.ptp(e, axis=0).max() <= 1e-9 * scale:
                    continue  # a pole: no neighbour to agree with
                q = np.round(e / (1e-6 * scale)).astype(np.int64)
                key = min(q.tobytes(), q[::-1].tobytes())
                node = 2 * p + direction
                if key in seen:
                    a, b = find(seen[key]), find(node)
                    parent[a] = b
                else:
                    seen[key] = node
        return np.array([find(x) for x in range(2 * self.n_patches)])

    def _tessellate_adaptive(self, tolerance: float, max_resolution: int) -> Tessellation:
        if not (tolerance > 0 and math.isfinite(tolerance)):
            raise ValueError(f"tolerance must be a positive length, got {tolerance}")
        classes = self._edge_classes()
        u0, u1, v0, v1 = self.domain
        # Start from the second-derivative bound e <= h² max|S''| / 8 on a 9x9 sample per patch.
        s = np.linspace(0, 1, 9)
        uu, vv = np.meshgrid(u0 + (u1 - u0) * s, v0 + (v1 - v0) * s, indexing="ij")
        n = uu.size
        d = self.derivatives(
            np.tile(uu.ravel(), self.n_patches),
            np.tile(vv.ravel(), self.n_patches),
            2,
            np.repeat(np.arange(self.n_patches), n),
        )
        second = np.linalg.norm(d[:, 3:], axis=2).reshape(self.n_patches, n, 3).max(axis=1)
        need = np.ones(2 * self.n_patches)
        need[0::2] = np.ceil((u1 - u0) * np.sqrt((second[:, 0] + second[:, 1]) / (4 * tolerance)))
        need[1::2] = np.ceil((v1 - v0) * np.sqrt((second[:, 2] + second[:, 1]) / (4 * tolerance)))
        level = np.ones(classes.max() + 1)
        np.maximum.at(level, classes, need)
        best: Optional[Tessellation] = None
        for _ in range(8):
            level = np.minimum(np.maximum(level, 1), max_resolution)
            resolution = level[classes].reshape(self.n_patches, 2).astype(np.int64)
            tess = self._tessellate(resolution)
            errors = self._patch_errors(tess)
            tess.max_error = float(errors.max(initial=0.0))
            if tess.max_error <= tolerance and (best is None or tess.mesh.n_faces < best.mesh.n_faces):
                best = tess
            if best is not None and tess.max_error > tolerance and np.all(level >= max_resolution):
                break
            # The error goes as h²: every class takes the largest sqrt(e / tol) of its patches,
            # refining where the bound is missed and coarsening where it is beaten.
            factor = np.zeros_like(level)
            ratio = np.sqrt(np.maximum(errors, 1e-300) / tolerance) * 1.03
            np.maximum.at(factor, classes[0::2], ratio)
            np.maximum.at(factor, classes[1::2], ratio)
            new_level = np.ceil(level * factor)
            if best is not None and np.array_equal(np.minimum(np.maximum(new_level, 1), max_resolution), level):
                break
            level = new_level
        return best if best is not None else tess

    # ------------------------------------------------------------------ rays
    def intersect_rays(
        self,
        origins: Any,
        directions: Any,
        *,
        coarse: int = 8,
        iterations: int = 30,
        scene_resolution: Optional[Any] = None,
    ) -> SurfaceHits:
        """First hits of rays (n, 3) with the surface: each ray is first cast (shapekit.RayScene,
        Embree) against a coarse tessellation of ``coarse`` quads per patch edge, the hit's
        (patch, u, v) interpolated from the triangle's corners, then refined by Newton's method
        on O + t D - S(u, v) = 0 (3x3 Jacobian [D, -Su, -Sv]) to |residual| <= 1e-12 x the
        surface's size. A ray whose iteration leaves the patch or does not converge keeps the
        coarse hit with ``converged`` False; rays missing the coarse mesh miss."""
        o = np.ascontiguousarray(origins, float).reshape(-1, 3)
        dvec = np.ascontiguousarray(directions, float).reshape(-1, 3)
        if o.shape != dvec.shape:
            raise ValueError(f"origins and directions must have the same shape (n, 3), got {o.shape} and {dvec.shape}")
        tess = self.tessellate(coarse if scene_resolution is None else scene_resolution)
        hits = RayScene(tess.mesh).intersect(o, dvec)
        n = len(o)
        hit = np.asarray(hits.hit).copy()
        t = np.full(n, np.inf)
        patch = np.full(n, -1, np.int64)
        u = np.full(n, np.nan)
        v = np.full(n, np.nan)
        idx = np.flatnonzero(hit)
        face = np.asarray(hits.face_id)[idx]
        k = np.asarray(hits.triangle)[idx]
        b1 = np.asarray(hits.u, float)[idx]
        b2 = np.asarray(hits.v, float)[idx]
        start = tess.mesh.face_offsets[face]
        uv = (
            (1 - b1 - b2)[:, None] * tess.corner_uv[start]
            + b1[:, None] * tess.corner_uv[start + k + 1]
            + b2[:, None] * tess.corner_uv[start + k + 2]
        )
        u0, u1, v0, v1 = self.domain
        uv = np.clip(uv, [u0, v0], [u1, v1])  # float32 barycentrics may step past the patch edge
        pu, pv, pt, pp = uv[:, 0].copy(), uv[:, 1].copy(), np.asarray(hits.t, float)[idx].copy(), tess.patch[face]
        size = max(float(np.ptp(tess.mesh.vertices, axis=0).max()), 1e-300)
        steps = np.zeros(len(idx), np.int64)
        done = np.zeros(len(idx), bool)
        failed = np.zeros(len(idx), bool)
        O, D = o[idx], dvec[idx]
        for _ in range(iterations):
            live = np.flatnonzero(~done & ~failed)
            if not len(live):
                break
            dd = self.derivatives(pu[live], pv[live], 1, pp[live])
            residual = O[live] + pt[live, None] * D[live] - dd[:, 0]
            converged = np.linalg.norm(residual, axis=1) <= 1e-12 * size
            done[live[converged]] = True
            live, residual, dd = live[~converged], residual[~converged], dd[~converged]
            if not len(live):
                break
            J = np.stack([D[live], -dd[:, 1], -dd[:, 2]], axis=2)
            singular = np.abs(np.linalg.det(J)) <= 1e-300
            failed[live[singular]] = True
            live, residual, J = live[~singular], residual[~singular], J[~singular]
            step = np.linalg.solve(J, -residual[..., None])[..., 0]
            pt[live] += step[:, 0]
            pu[live] += step[:, 1]
            pv[live] += step[:, 2]
            steps[live] += 1
            # Leaving the patch (beyond rounding) means the hit is on another patch or nowhere.
            slack_u, slack_v = 1e-7 * (u1 - u0), 1e-7 * (v1 - v0)
            outside = (
                (pu[live] < u0 - slack_u)
                | (pu[live] > u1 + slack_u)
                | (pv[live] < v0 - slack_v)
                | (pv[live] > v1 + slack_v)
                | (pt[live] < 0)
            )
            failed[live[outside]] = True
            pu[live] = np.clip(pu[live], u0, u1)
            pv[live] = np.clip(pv[live], v0, v1)
        ok = done & ~failed
        coarse_t = np.asarray(hits.t, float)[idx]
        pu = np.where(ok, np.clip(pu, u0, u1), uv[:, 0])
        pv = np.where(ok, np.clip(pv, v0, v1), uv[:, 1])
        pt = np.where(ok, pt, coarse_t)
        t[idx], u[idx], v[idx], patch[idx] = pt, pu, pv, pp
        converged_all = np.zeros(n, bool)
        converged_all[idx] = ok
        iters = np.zeros(n, np.int64)
        iters[idx] = steps
        point = np.full((n, 3), np.nan)
        normal = np.full((n, 3), np.nan)
        if len(idx):
            point[idx] = o[idx] + t[idx, None] * dvec[idx]
            normal[idx] = self.normals(pu, pv, pp)
        return SurfaceHits(hit, t, patch, u, v, point, normal, iters, converged_all)


def _patch_array(patches: Any) -> np.ndarray:
    p = np.ascontiguousarray(np.asarray(patches, dtype=float))
    if p.ndim == 3:
        p = p[None]
    if p.ndim != 4 or p.shape[1:] != (4, 4, 3):
        raise ValueError(f"bicubic patches must have shape (4, 4, 3) or (n_patches, 4, 4, 3), got {np.shape(patches)}")
    require_finite(p, "bicubic patches (patch, row, column)", point_axes=3)
    return p


class BicubicPatches(Surface):
    """Bicubic patches S(u, v) = U·Mu·P·Mvᵀ·Vᵀ on [0, 1]²: control nets (n_patches, 4, 4, 3) (or
    one (4, 4, 3)), with ``P[i][j]`` weighting the u-basis i and the v-basis j; ``basis`` (and
    optionally a different ``basis_v``) a 4x4 matrix or a :data:`shapekit.curves.BASIS` name."""

    def __init__(self, patches: Any, basis: Any = "bezier", basis_v: Any = None) -> None:
        self.patches = _patch_array(patches)
        self.basis_u = basis_matrix(basis)
        self.basis_v = self.basis_u if basis_v is None else basis_matrix(basis_v)
        self.n_patches = len(self.patches)
        self.domain = (0.0, 1.0, 0.0, 1.0)

    @classmethod
    def spline(cls, grid: Any, basis: Any = "bspline") -> "BicubicPatches":
        """Patches from sliding 4x4 windows over a control grid (n_u, n_v, 3), n_u, n_v >= 4: patch
        (i, j) (index i (n_v - 3) + j) uses grid[i:i + 4, j:j + 4] (uniform bicubic B-spline or
        Catmull-Rom surfaces: neighbouring patches join with C2 / C1 continuity)."""
        g = np.asarray(grid, dtype=float)
        if g.ndim != 3 or g.shape[0] < 4 or g.shape[1] < 4 or g.shape[2] != 3:
            raise ValueError(f"a control grid must have shape (n_u >= 4, n_v >= 4, 3), got {g.shape}")
        windows = [g[i : i + 4, j : j + 4] for i in range(g.shape[0] - 3) for j in range(g.shape[1] - 3)]
        return cls(np.stack(windows), basis)

    def derivatives(self, u: Any, v: Any, order: int = 1, patch: Any = None) -> np.ndarray:
        u, v = _params(u, v)
        pid = self._patch_ids(patch, len(u))
        check_output_size(len(u) * _TERMS.get(order, 6) * 3, "bicubic patches")
        out = _core.surfaces.basis_patches(self.basis_u, self.basis_v, self.patches, pid, u, v, int(order))
        return _checks.surfaces.patch_derivatives(out, self, pid, u, v)


class BSplineSurface(Surface):
    """A tensor-product B-spline surface of degrees (p, q) with control points (n_u, n_v, 3),
    knot vectors (arrays, or ``"open-uniform"`` / ``"uniform"``) in u and v, and optional weights
    (n_u, n_v) > 0 (NURBS). The domain is [knots_u[p], knots_u[n_u]] x [knots_v[q], knots_v[n_v]]."""

    def __init__(
        self,
        control: Any,
        degree: Any = 3,
        knots_u: Any = "open-uniform",
        knots_v: Any = "open-uniform",
        weights: Any = None,
    ) -> None:
        c = np.ascontiguousarray(np.asarray(control, dtype=float))
        if c.ndim != 3 or c.shape[2] != 3:
            raise ValueError(f"surface control points must have shape (n_u, n_v, 3), got {c.shape}")
        require_finite(c, "surface control points", point_axes=2)
        p, q = (int(degree), int(degree)) if np.ndim(degree) == 0 else (int(degree[0]), int(degree[1]))
        # The curve class validates each knot vector with its message (shape, order, multiplicity).
        cu = BSplineCurve(c[:, 0], p, knots_u)
        cv = BSplineCurve(c[0], q, knots_v)
        self.control, self.degree = c, (p, q)
        self.knots_u, self.knots_v = cu.knots, cv.knots
        self.weights = None
        if weights is not None:
            w = np.ascontiguousarray(weights, float)
            if w.shape != c.shape[:2]:
                raise ValueError(f"weights must have shape {c.shape[:2]}, got {w.shape}")
            badw = np.argwhere(~(np.isfinite(w) & (w > 0)))
            if len(badw):
                i, j = badw[0]
                raise ValueError(f"weight ({i}, {j}) is {w[i, j]}; NURBS weights must be finite and > 0")
            self.weights = w
        self.domain = cu.domain + cv.domain

    def derivatives(self, u: Any, v: Any, order: int = 1, patch: Any = None) -> np.ndarray:
        u, v = _params(u, v)
        self._patch_ids(patch, len(u))
        check_output_size(len(u) * _TERMS.get(order, 6) * 3, "B-spline surface")
        p, q = self.degree
        out = _core.surfaces.bspline(
            p, q, self.knots_u, self.knots_v, self.control, self.weights, u, v, False, int(order)
        )
        return _checks.surfaces.bspline_derivatives(out, self, u, v)

    def evaluate_grid(self, u: Any, v: Any, order: int = 0) -> np.ndarray:
        """(len(u), len(v), terms, 3) on the grid of every (u[i], v[j]); the u basis is contracted
        once per row, about twice as fast per point as :meth:`derivatives`."""
        u = np.ascontiguousarray(np.asarray(u, float).reshape(-1))
        v = np.ascontiguousarray(np.asarray(v, float).reshape(-1))
        check_output_size(len(u) * len(v) * _TERMS.get(order, 6) * 3, "B-spline surface grid")
        p, q = self.degree
        out = _core.surfaces.bspline(
            p, q, self.knots_u, self.knots_v, self.control, self.weights, u, v, True, int(order)
        )
        return out.reshape(len(u), len(v), -1, 3)

    def grid(self, nu: int, nv: int, patch: int = 0) -> np.ndarray:
        u0, u1, v0, v1 = self.domain
        return self.evaluate_grid(np.linspace(u0, u1, int(nu)), np.linspace(v0, v1, int(nv)))[:, :, 0]


def bezier_surface(control: Any) -> BSplineSurface:
    """The tensor-product Bezier surface of degrees (n_u - 1, n_v - 1) with control points
    (n_u, n_v, 3), as a clamped B-spline on [0, 1]² (one span: the Bernstein basis)."""
    c = np.asarray(control, dtype=float)
    if c.ndim != 3 or c.shape[0] < 2 or c.shape[1] < 2 or c.shape[2] != 3:
        raise ValueError(f"Bezier surface control points must have shape (n_u >= 2, n_v >= 2, 3), got {c.shape}")
    p, q = c.shape[0] - 1, c.shape[1] - 1
    return BSplineSurface(c, (p, q), np.r_[np.zeros(p + 1), np.ones(p + 1)], np.r_[np.zeros(q + 1), np.ones(q + 1)])


def teapot() -> BicubicPatches:
    """The Utah teapot: Newell's 32 bicubic Bezier patches (rim 0-3, body 4-11, handle 12-15, spout
    16-19, lid 20-27, bottom 28-31), 306 published control points, z up, about 6.4 x 4 x 3.15
    units. See shapekit._teapot for the data's provenance. The published nets are transposed
    here (u along each published row of four) so that Su × Sv points out of the teapot."""
    return BicubicPatches(_teapot_control_points().transpose(0, 2, 1, 3), "bezier")


class FunctionSurface(Surface):
    """A closed-form surface: ``function(u, v, order)`` returns (n, terms, 3) like
    :meth:`Surface.derivatives`, on one patch with ``domain`` (u0, u1, v0, v1)."""

    def __init__(self, function: Callable[[np.ndarray, np.ndarray, int], np.ndarray], domain: Sequence[float]) -> None:
        self.function = function
        self.domain = cast(Tuple[float, float, float, float], tuple(float(x) for x in domain))
        if len(self.domain) != 4 or not (self.domain[1] > self.domain[0] and self.domain[3] > self.domain[2]):
            raise ValueError(f"domain must be (u0, u1, v0, v1) with u1 > u0 and v1 > v0, got {domain}")

    def derivatives(self, u: Any, v: Any, order: int = 1, patch: Any = None) -> np.ndarray:
        u, v = _params(u, v)
        self._patch_ids(patch, len(u))
        if order not in _TERMS:
            raise ValueError(f"surface derivative order must be 0, 1 or 2, got {order}")
        u0, u1, v0, v1 = self.domain
        bad = np.flatnonzero(~((u >= u0) & (u <= u1) & (v >= v0) & (v <= v1)))
        if len(bad):
            i = bad[0]
            raise ValueError(f"(u, v)[{i}] = ({u[i]}, {v[i]}) lies outside the domain {self.domain}")
        check_output_size(len(u) * _TERMS[order] * 3, "surface")
        return self.function(u, v, order)


# A profile coordinate at v and its first two derivatives.
ProfileParts = Callable[[np.ndarray], Tuple[np.ndarray, np.ndarray, np.ndarray]]


def _rotational(
    radius: ProfileParts, height: ProfileParts, a: float, b: float, v_domain: Tuple[float, float]
) -> FunctionSurface:
    """S(u, v) = (a ρ(v) cos u, b ρ(v) sin u, z(v)), u in [0, 2π]; radius and height return the
    function and its first two derivatives as three arrays."""

    def function(u: np.ndarray, v: np.ndarray, order: int) -> np.ndarray:
        r, r1, r2 = radius(v)
        z, z1, z2 = height(v)
        c, s = np.cos(u), np.sin(u)
        zero = np.zeros_like(u)
        terms = [np.stack([a * r * c, b * r * s, z], 1)]
        if order >= 1:
            terms += [np.stack([-a * r * s, b * r * c, zero], 1), np.stack([a * r1 * c, b * r1 * s, z1], 1)]
        if order >= 2:
            terms += [
                np.stack([-a * r * c, -b * r * s, zero], 1),
                np.stack([-a * r1 * s, b * r1 * c, zero], 1),
                np.stack([a * r2 * c, b * r2 * s, z2], 1),
            ]
        return np.stack(terms, 1)

    return FunctionSurface(function, (0.0, 2 * np.pi) + tuple(v_domain))


def _shift(surface: FunctionSurface, center: Sequence[float]) -> FunctionSurface:
    c = np.asarray(center, float).reshape(3)
    inner = surface.function

    def function(u: np.ndarray, v: np.ndarray, order: int) -> np.ndarray:
        out = inner(u, v, order)
        out[:, 0] += c
        return out

    surface.function = function
    return surface


def sphere(radius: float = 1.0, center: Sequence[float] = (0, 0, 0)) -> FunctionSurface:
    """The sphere (r sin v cos u, r sin v sin u, -r cos v) + center: u in [0, 2π] around z, v in
    [0, π] from the south pole; Su × Sv points outward."""
    r = float(radius)
    return _shift(
        _rotational(
            lambda v: (r * np.sin(v), r * np.cos(v), -r * np.sin(v)),
            lambda v: (-r * np.cos(v), r * np.sin(v), r * np.cos(v)),
            1,
            1,
            (0, np.pi),
        ),
        center,
    )


def ellipsoid(a: float, b: float, c: float, center: Sequence[float] = (0, 0, 0)) -> FunctionSurface:
    """The ellipsoid with semi-axes a, b, c (x²/a² + y²/b² + z²/c² = 1), parametrized like :func:`sphere`."""
    c = float(c)
    return _shift(
        _rotational(
            lambda v: (np.sin(v), np.cos(v), -np.sin(v)),
            lambda v: (-c * np.cos(v), c * np.sin(v), c * np.cos(v)),
            float(a),
            float(b),
            (0, np.pi),
        ),
        center,
    )


def torus(major_radius: float = 2.0, minor_radius: float = 0.5, center: Sequence[float] = (0, 0, 0)) -> FunctionSurface:
    """The torus ((R + r cos v) cos u, (R + r cos v) sin u, r sin v), u, v in [0, 2π], outward
    normals, with R = ``major_radius`` and r = ``minor_radius``."""
    R, r = float(major_radius), float(minor_radius)
    return _shift(
        _rotational(
            lambda v: (R + r * np.cos(v), -r * np.sin(v), -r * np.cos(v)),
            lambda v: (r * np.sin(v), r * np.cos(v), -r * np.sin(v)),
            1,
            1,
            (0, 2 * np.pi),
        ),
        center,
    )


def cylinder(radius: float = 1.0, height: float = 1.0) -> FunctionSurface:
    """The open cylinder x² + y² = r², z = v in [0, height]."""
    r = float(radius)
    return _rotational(
        lambda v: (np.full_like(v, r), 0 * v, 0 * v), lambda v: (v, np.ones_like(v), 0 * v), 1, 1, (0, float(height))
    )


def cone(radius: float = 1.0, height: float = 1.0) -> FunctionSurface:
    """The open cone from the apex at the origin, x² + y² = (r z / h)², z = v·h for v in [0, 1]."""
    r, h = float(radius), float(height)
    return _rotational(
        lambda v: (r * v, np.full_like(v, r), 0 * v), lambda v: (h * v, np.full_like(v, h), 0 * v), 1, 1, (0, 1)
    )


def elliptic_paraboloid(a: float = 1.0, b: float = 1.0, height: float = 1.0) -> FunctionSurface:
    """z = height · ((x/a)² + (y/b)²) up to z = height: (a v cos u, b v sin u, height v²), v in [0, 1]."""
    h = float(height)
    return _rotational(
        lambda v: (v, np.ones_like(v), 0 * v),
        lambda v: (h * v * v, 2 * h * v, np.full_like(v, 2 * h)),
        float(a),
        float(b),
        (0, 1),
    )


def hyperboloid(
    a: float = 1.0, b: float = 1.0, c: float = 1.0, sheets: int = 1, extent: float = 1.0
) -> FunctionSurface:
    """x²/a² + y²/b² - z²/c² = 1 (one sheet: (a cosh v cos u, b cosh v sin u, c sinh v), v in
    [-extent, extent]) or = -1 (two sheets, the upper one: (a sinh v cos u, b sinh v sin u, c cosh v),
    v in [0, extent])."""
    c, e = float(c), float(extent)
    if sheets == 1:
        return _rotational(
            lambda v: (np.cosh(v), np.sinh(v), np.cosh(v)),
            lambda v: (c * np.sinh(v), c * np.cosh(v), c * np.sinh(v)),
            float(a),
            float(b),
            (-e, e),
        )
    if sheets == 2:
        return _rotational(
            lambda v: (np.sinh(v), np.cosh(v), np.sinh(v)),
            lambda v: (c * np.cosh(v), c * np.sinh(v), c * np.cosh(v)),
            float(a),
            float(b),
            (0, e),
        )
    raise ValueError(f"a hyperboloid has 1 or 2 sheets, got {sheets}")


def hyperbolic_paraboloid(a: float = 1.0, b: float = 1.0, extent: float = 1.0) -> FunctionSurface:
    """The saddle z = (x/a)² - (y/b)² over [-extent, extent]²: S(u, v) = (u, v, u²/a² - v²/b²)."""
    ia, ib = 1.0 / float(a) ** 2, 1.0 / float(b) ** 2

    def function(u: np.ndarray, v: np.ndarray, order: int) -> np.ndarray:
        zero, one = np.zeros_like(u), np.ones_like(u)
        terms = [np.stack([u, v, ia * u * u - ib * v * v], 1)]
        if order >= 1:
            terms += [np.stack([one, zero, 2 * ia * u], 1), np.stack([zero, one, -2 * ib * v], 1)]
        if order >= 2:
            terms += [
                np.stack([zero, zero, 2 * ia * one], 1),
                np.stack([zero, zero, zero], 1),
                np.stack([zero, zero, -2 * ib * one], 1),
            ]
        return np.stack(terms, 1)

    e = float(extent)
    return FunctionSurface(function, (-e, e, -e, e))


def revolution(profile: Curve) -> FunctionSurface:
    """The surface of revolution of a 2-D profile curve (x(t), z(t)) (x the distance from the z
    axis) about z: S(u, v) = (x(v) cos u, x(v) sin u, z(v)), u in [0, 2π], v the profile's domain."""
    if profile.dim != 2:
        raise ValueError(f"the profile must be a 2-D curve (radius, height), got dimension {profile.dim}")

    def parts(v: np.ndarray, k: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        d = profile.derivatives(v, 2)
        return d[:, 0, k], d[:, 1, k], d[:, 2, k]

    return _rotational(lambda v: parts(v, 0), lambda v: parts(v, 1), 1, 1, profile.domain)


def sweep(profile: Curve, path: Curve) -> FunctionSurface:
    """The translational sweep S(u, v) = profile(u) + path(v) - path(v0) of a 3-D profile along a
    3-D path (u the profile's parameter, v the path's); Suv = 0."""
    if profile.dim != 3 or path.dim != 3:
        raise ValueError(f"sweep needs 3-D curves, got dimensions {profile.dim} and {path.dim}")
    base = path.evaluate([path.domain[0]])[0]

    def function(u: np.ndarray, v: np.ndarray, order: int) -> np.ndarray:
        a = profile.derivatives(u, max(order, 0))
        b = path.derivatives(v, max(order, 0))
        terms = [a[:, 0] + b[:, 0] - base]
        if order >= 1:
            terms += [a[:, 1], b[:, 1]]
        if order >= 2:
            terms += [a[:, 2], np.zeros_like(a[:, 2]), b[:, 2]]
        return np.stack(terms, 1)

    return FunctionSurface(function, profile.domain + path.domain)
