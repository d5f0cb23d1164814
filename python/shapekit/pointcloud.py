"""Point clouds: the raw output of scanners, and surfaces reconstructed from them.

:class:`PointCloud` holds (n, 3) float64 ``points`` with optional (n, 3) unit ``normals`` and
(n, 3 or 4) uint8 ``colors``. Neighbour queries run on a k-d tree (nanoflann, built once per
cloud and cached) on all cores with the GIL released; normals are estimated by PCA or by jet
fitting and oriented by a minimum spanning tree (Hoppe et al. 1992) or towards a viewpoint;
outliers are removed statistically or by radius; clouds are simplified on a voxel grid or at
random. :func:`sample_mesh` draws points from a mesh uniformly by area or as a Poisson-disk set
(Yuksel's sample elimination), :func:`reconstruct` turns oriented points back into a
:class:`shapekit.Mesh` (shapekit's screened Poisson solver, CGAL Poisson or advancing front, or
OpenVDB's particles to level set),
and :func:`hausdorff_distance` measures how far two meshes are apart. Files: PLY (ascii and
binary, through shapekit's mesh PLY reader and writer) and XYZ (``x y z [nx ny nz]`` lines).

Checked mode compares k-NN and radius neighbours with numpy brute force, and PCA and jet
normals with numpy PCA and least squares (up to sign), and the screened Poisson implicit function
with a dense numpy solve, for clouds up to 4000 points (:mod:`shapekit.reference.pointcloud`; the
limits ``pointcloud.*`` of :data:`shapekit.checked.LIMITS`).
"""

from __future__ import annotations

import math
import os
import warnings
from typing import Any, Dict, Literal, Optional, Tuple, TypedDict, Union, overload

import numpy as np

from . import _checks, _core, repair, volume
from ._args import is_integer, memory_limit
from ._faces import vertex_array
from ._files import os_path
from ._optional import cgal
from ._progress import operation
from ._types import NormalEstimation, ProgressCallback, Reconstruction
from .io import MeshFormatWarning, _as_colors, read_arrays, write_arrays
from .mesh import Csr, Mesh, mesh_arguments
from .processing import hausdorff
from .processing.distance import _sample_triangles
from .rays import RayScene
from .rendering import png_bytes, render_points

__all__ = ["PointCloud", "hausdorff_distance", "load", "reconstruct", "sample_mesh", "scan"]

PathLike = Union[str, "os.PathLike[str]"]


def _as_cloud_points(points: Any, name: str = "points") -> np.ndarray:
    arr = vertex_array(points, name)
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}: point {i} has a non-finite coordinate: {arr[i].tolist()}")
    return np.ascontiguousarray(arr)


def _frozen_copy(a: np.ndarray) -> np.ndarray:
    out = np.array(a, order="C", copy=True)
    out.flags.writeable = False
    return out


def _positive_int(value: Any, name: str) -> int:
    if not is_integer(value) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


class PointCloud:
    """Points (n, 3) float64 with optional per-point ``normals`` (n, 3) and ``colors`` (n, 3 or
    4) uint8 (floats in [0, 1] are scaled by 255). NaN or infinite points raise ValueError naming
    the first one. The arrays are read-only views; methods return new clouds."""

    def __init__(self, points: Any, normals: Any = None, colors: Any = None):
        self._points = _as_cloud_points(points)
        n = len(self._points)
        self._normals: Optional[np.ndarray] = None
        if normals is not None:
            nrm = _as_cloud_points(normals, "normals")
            if len(nrm) != n:
                raise ValueError(f"normals has {len(nrm)} rows but there are {n} points")
            self._normals = nrm
        self._colors: Optional[np.ndarray] = None
        if colors is not None:
            c = _as_colors(np.asarray(colors))
            if c.ndim != 2 or c.shape[1] not in (3, 4) or len(c) != n:
                raise ValueError(f"colors must have shape ({n}, 3) or ({n}, 4), got {c.shape}")
            self._colors = np.ascontiguousarray(c)
        # Own copies, frozen, so that the cached k-d tree never sees the caller's edits (and
        # the caller's arrays stay writable).
        self._points = _frozen_copy(self._points)
        self._normals = None if self._normals is None else _frozen_copy(self._normals)
        self._colors = None if self._colors is None else _frozen_copy(self._colors)
        self._tree: Optional[_core.pointcloud.KdTree] = None

    # ------------------------------------------------------------------ data
    @property
    def points(self) -> np.ndarray:
        """(n, 3) float64 positions."""
        return self._points

    @property
    def normals(self) -> Optional[np.ndarray]:
        """(n, 3) float64 unit normals, or None."""
        return self._normals

    @property
    def colors(self) -> Optional[np.ndarray]:
        """(n, 3) or (n, 4) uint8 colours, or None."""
        return self._colors

    def __len__(self) -> int:
        return len(self._points)

    def _repr_png_(self) -> bytes:
        """A notebook's picture of the cloud: :func:`shapekit.rendering.render_points` (lit by
        its normals where it has them, its colours where it has them), as PNG bytes."""
        return png_bytes(render_points(self._points, normals=self._normals, colors=self._colors))

    def __repr__(self) -> str:
        extra = "".join(
            f", {name}" for name, a in (("normals", self._normals), ("colors", self._colors)) if a is not None
        )
        return f"PointCloud({len(self)} points{extra})"

    def with_normals(self, normals: Any) -> "PointCloud":
        """A copy with ``normals`` (n, 3) replacing the cloud's."""
        return PointCloud(self._points, normals, self._colors)

    def select(self, indices: Any) -> "PointCloud":
        """The points at ``indices`` (int array or boolean mask), with their normals and colours."""
        idx = np.asarray(indices)

        def pick(a: Optional[np.ndarray]) -> Optional[np.ndarray]:
            return None if a is None else a[idx]

        return PointCloud(self._points[idx], pick(self._normals), pick(self._colors))

    def bbox(self) -> np.ndarray:
        """(2, 3): the minimum and maximum corner."""
        self._require_points("bbox")
        return np.stack([self._points.min(axis=0), self._points.max(axis=0)])

    def _require_points(self, what: str) -> None:
        if len(self._points) == 0:
            raise ValueError(f"{what}: the point cloud is empty (0 points)")

    def _kdtree(self) -> _core.pointcloud.KdTree:
        if self._tree is None:
            self._require_points("k-d tree")
            self._tree = _core.pointcloud.KdTree(self._points)
        return self._tree

    # ------------------------------------------------------------- neighbours
    def knn(self, k: int, queries: Any = None) -> Tuple[np.ndarray, np.ndarray]:
        """The ``k`` nearest cloud points of each query ((m, 3), default: the cloud itself, each
        point then finding itself first): (m, k) int32 indices and (m, k) float64 Euclidean
        distances, ascending. ValueError if k exceeds the cloud's size."""
        k = _positive_int(k, "k")
        self._require_points("knn")
        q = self._points if queries is None else _as_cloud_points(queries, "queries")
        return _checks.pointcloud.knn(self._kdtree().knn(q, k), self._points, q, k)

    def radius_neighbors(self, radius: float, queries: Any = None) -> Tuple[Csr, np.ndarray]:
        """Every cloud point within ``radius`` (world units) of each query: a :class:`Csr` of
        int32 indices (row i for query i, ascending distance) and the matching float64
        distances (flat, aligned with the CSR indices)."""
        self._require_points("radius_neighbors")
        q = self._points if queries is None else _as_cloud_points(queries, "queries")
        offsets, indices, distances = self._kdtree().radius(q, float(radius))
        return _checks.pointcloud.radius_neighbors(Csr(offsets, indices), self._points, q, float(radius)), distances

    # ---------------------------------------------------------------- normals
    def estimate_normals(
        self, k: int = 16, method: NormalEstimation = "pca", degree: int = 2, orient: bool = False
    ) -> "PointCloud":
        """A copy with unit normals estimated from each point's ``k`` nearest neighbours (itself
        included): ``"pca"``, the direction of least variance, or ``"jet"``, the normal of a
        least-squares height polynomial of ``degree`` (1 to 4) in the PCA frame (more accurate on
        curved surfaces; needs k >= (degree + 1)(degree + 2) / 2). Signs are arbitrary unless
        ``orient=True``, which orients them as :meth:`orient_normals` with the same ``k`` does,
        from the same k-NN search (the same normals as the two calls, in less time). O(n k log n),
        threaded."""
        k = _positive_int(k, "k")
        self._require_points("estimate_normals")
        tree = self._kdtree()
        if method not in ("pca", "jet"):
            raise ValueError(f"method must be 'pca' or 'jet', got {method!r}")
        if orient:
            normals = tree.oriented_normals(k, 0 if method == "pca" else int(degree))
            normals = _checks.pointcloud.oriented_normals(normals, self, k, method, int(degree))
        elif method == "pca":
            normals = _checks.pointcloud.pca_normals(tree.normals_pca(k), self._points, k)
        else:
            normals = _checks.pointcloud.jet_normals(tree.normals_jet(k, int(degree)), self._points, k, int(degree))
        out = self.with_normals(normals)
        out._tree = self._tree
        return out

    def orient_normals(self, k: int = 16, viewpoint: Any = None) -> "PointCloud":
        """A copy with normals flipped consistently. Without ``viewpoint``: along a minimum
        spanning tree of the k-NN graph (Hoppe et al.) weighted by 1 - |a| plus the mean
        |n . e| of the edge's ends, where a = n_i . n_j - 2 (n_i . e)(n_j . e) (e the unit edge
        direction) compares n_j with n_i mirrored as on a circular arc through both points, so
        that the two sides of a thin part come out opposite; edges longer than 1.5 times the
        points' median neighbour distance join only what shorter ones leave apart. A point
        whose k-NN edges' agreements sum below zero is then flipped and its neighbours vote
        again, until none is outvoted (this turns back the clusters a wrong step of the walk
        carries along in thin parts). Each connected part is then turned outward by the first of three votes whose lead is at
        least a fifth of its weight: the volume its points enclose (the sum of (p - centroid) .
        n times the squared point spacing, positive for outward normals of a closed surface, to
        which every point contributes), the points farthest along 26 directions (the cube's
        faces, edges and corners; an outward normal points away from the part there), and, for
        open sheets, its mean normal up (+z); scans of closed objects so end up pointing outward
        even where their extremes are thin tips with sideways normals. O(n k log n), threaded
        but for the walk. :meth:`estimate_normals` with ``orient=True`` does both steps from one
        k-NN search. With ``viewpoint`` (3,): every normal turned to face it (a scanner's
        position)."""
        if self._normals is None:
            raise ValueError("orient_normals: the cloud has no normals; call estimate_normals first")
        self._require_points("orient_normals")
        if viewpoint is not None:
            vp = np.asarray(viewpoint, dtype=float).reshape(-1)
            if vp.shape != (3,) or not np.isfinite(vp).all():
                raise ValueError(f"viewpoint must be 3 finite numbers, got {viewpoint!r}")
            normals, _ = _core.pointcloud.orient_normals_towards(self._points, self._normals, vp.tolist())
        else:
            k = _positive_int(k, "k")
            normals, _ = self._kdtree().orient_normals_mst(self._normals, k)
            normals = _checks.pointcloud.orient_normals(normals, self._points, self._normals, k)
        out = self.with_normals(normals)
        out._tree = self._tree
        return out

    # ---------------------------------------------------------- outliers, simplification
    def remove_statistical_outliers(self, k: int = 16, std_ratio: float = 2.0) -> Tuple["PointCloud", np.ndarray]:
        """Drops points whose mean distance to their ``k`` nearest other points exceeds the
        cloud's mean of that value by more than ``std_ratio`` standard deviations. Returns the
        kept cloud and the kept indices (int32, ascending)."""
        self._require_points("remove_statistical_outliers")
        kept = self._kdtree().statistical_inliers(_positive_int(k, "k"), float(std_ratio))
        return self.select(kept), kept

    def remove_radius_outliers(self, radius: float, min_neighbors: int) -> Tuple["PointCloud", np.ndarray]:
        """Drops points with fewer than ``min_neighbors`` other points within ``radius``.
        Returns the kept cloud and the kept indices (int32, ascending)."""
        self._require_points("remove_radius_outliers")
        if min_neighbors < 0:
            raise ValueError(f"min_neighbors must be >= 0, got {min_neighbors!r}")
        kept = self._kdtree().radius_inliers(float(radius), int(min_neighbors))
        return self.select(kept), kept

    def voxel_downsample(self, voxel_size: float) -> "PointCloud":
        """One point per occupied cell of a grid of cubes of side ``voxel_size`` (world units,
        from the cloud's minimum corner): the centroid of the cell's points, with their mean
        normal (renormalised) and mean colour. Cells in order of first appearance."""
        self._require_points("voxel_downsample")
        centroids, cell, counts = _core.pointcloud.voxel_downsample(self._points, float(voxel_size))
        normals = colors = None
        if self._normals is not None:
            normals = np.stack([np.bincount(cell, self._normals[:, d], len(counts)) for d in range(3)], axis=1)
            length = np.linalg.norm(normals, axis=1, keepdims=True)
            normals = np.where(length > 0, normals / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])
        if self._colors is not None:
            colors = np.stack(
                [
                    np.bincount(cell, self._colors[:, c].astype(float), len(counts)) / counts
                    for c in range(self._colors.shape[1])
                ],
                axis=1,
            )
            colors = np.rint(colors).astype(np.uint8)
        return PointCloud(centroids, normals, colors)

    def random_downsample(self, n: int, seed: Optional[int] = None) -> "PointCloud":
        """``n`` distinct points chosen uniformly at random (numpy's generator seeded by
        ``seed``), in their original order."""
        n = _positive_int(n, "n")
        if n > len(self):
            raise ValueError(f"random_downsample: n = {n} is larger than the cloud ({len(self)} points)")
        pick = np.sort(np.random.default_rng(seed).choice(len(self), n, replace=False))
        return self.select(pick)

    # ------------------------------------------------------------------ files
    def save(self, path: PathLike, *, binary: bool = True) -> None:
        """Write the cloud as PLY (``.ply``; binary little-endian or ascii, with normals and
        colours) or XYZ (``.xyz``: ``x y z [nx ny nz]``, shortest round-trip decimals). The file
        is replaced only once complete (a failed write raises OSError and leaves it as it was)."""
        raw, p = os_path(path)
        ext = os.path.splitext(p)[1].lower()
        if ext == ".xyz":
            if self._colors is not None:
                warnings.warn(f"{p}: XYZ cannot store colours; not written", MeshFormatWarning, stacklevel=2)
            _core.pointcloud.write_xyz(raw, self._points, self._normals)
        elif ext == ".ply":
            data = {"vertices": self._points, "faces": None}
            if self._normals is not None:
                data["vertex_normals"] = self._normals
            if self._colors is not None:
                data["vertex_colors"] = self._colors
            write_arrays(data, raw, "ply", binary=binary)
        else:
            raise ValueError(f"{p}: point clouds are saved as .ply or .xyz, not {ext or 'no extension'!r}")

    # -------------------------------------------------------- reconstruction
    def reconstruct(self, method: Reconstruction = "poisson", **options: Any) -> Mesh:
        """Shortcut for :func:`reconstruct` (``reconstruct(self, method, **options)``)."""
        return reconstruct(self, method, **options)


def load(path: PathLike) -> PointCloud:
    """Read a point cloud from PLY (vertex x y z, optional nx ny nz and red green blue [alpha];
    faces are ignored with a warning) or XYZ. Errors raise :class:`shapekit.MeshFormatError`
    with the line and byte."""
    raw, p = os_path(path)
    ext = os.path.splitext(p)[1].lower()
    if ext == ".xyz":
        points, normals = _core.pointcloud.read_xyz(raw)
        return PointCloud(points, normals)
    if ext == ".ply":
        data = read_arrays(raw, "ply")
        if len(data["face_offsets"]) > 1:
            warnings.warn(
                f"{p}: ignored {len(data['face_offsets']) - 1} faces (read as a point cloud)",
                MeshFormatWarning,
                stacklevel=2,
            )
        return PointCloud(data["vertices"], data.get("vertex_normals"), data.get("vertex_colors"))
    raise ValueError(f"{p}: point clouds are read from .ply or .xyz, not {ext or 'no extension'!r}")


# ---------------------------------------------------------------------- sampling
def _sample_uniform(mesh: Mesh, n: int, rng: np.random.Generator) -> Tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    points, normals, faces, area = _sample_triangles(mesh, n, rng)
    if not area > 0:
        raise ValueError("sample_mesh: the mesh has zero surface area")
    return points, normals, faces, area


@overload
def sample_mesh(
    mesh: Any,
    n: int,
    method: str = ...,
    seed: Optional[int] = ...,
    return_faces: Literal[False] = ...,
    oversampling: int = ...,
) -> PointCloud: ...


@overload
def sample_mesh(
    mesh: Any,
    n: int,
    method: str = ...,
    seed: Optional[int] = ...,
    *,
    return_faces: Literal[True],
    oversampling: int = ...,
) -> Tuple[PointCloud, np.ndarray]: ...


@overload
def sample_mesh(
    mesh: Any,
    n: int,
    method: str = ...,
    seed: Optional[int] = ...,
    return_faces: bool = ...,
    oversampling: int = ...,
) -> Union[PointCloud, Tuple[PointCloud, np.ndarray]]: ...


@mesh_arguments("mesh")
def sample_mesh(
    mesh: Mesh,
    n: int,
    method: str = "uniform",
    seed: Optional[int] = None,
    return_faces: bool = False,
    oversampling: int = 5,
) -> Union[PointCloud, Tuple[PointCloud, np.ndarray]]:
    """``n`` points on the surface of ``mesh`` with the normals of the faces they lie on:
    ``"uniform"``, independent and uniform by area (numpy's generator seeded by ``seed``); or
    ``"poisson"``, a Poisson-disk set by Yuksel's weighted sample elimination from
    ``oversampling * n`` uniform candidates (even spacing, no clumps). With ``return_faces`` also
    the (n,) index of the face each point lies on. Polygons are fan-triangulated."""
    n = _positive_int(n, "n")
    if mesh.n_faces == 0:
        raise ValueError("sample_mesh: the mesh has no faces")
    rng = np.random.default_rng(seed)
    if method == "uniform":
        points, normals, faces, _ = _sample_uniform(mesh, n, rng)
    elif method == "poisson":
        candidates, normals, faces, area = _sample_uniform(mesh, _positive_int(oversampling, "oversampling") * n, rng)
        keep = _core.pointcloud.sample_elimination(candidates, n, float(area))
        points, normals, faces = candidates[keep], normals[keep], faces[keep]
    else:
        raise ValueError(f"method must be 'uniform' or 'poisson', got {method!r}")
    cloud = PointCloud(points, normals)
    return (cloud, faces.astype(np.int32)) if return_faces else cloud


# ---------------------------------------------------------------------- reconstruction
def scan(
    surface: Any,
    position: Any,
    target: Any = (0.0, 0.0, 0.0),
    *,
    kind: str = "lidar",
    resolution: Any = (256, 192),
    fov: Any = (60.0, 45.0),
    noise: float = 0.0,
    max_range: float = math.inf,
    baseline: float = 0.2,
    up: Any = (0.0, 1.0, 0.0),
    seed: Optional[int] = None,
) -> PointCloud:
    """A simulated range scan of ``surface`` (a Mesh or a :class:`shapekit.RayScene`) from a
    scanner at ``position`` looking at ``target``: a :class:`PointCloud` of what it sees, with
    normals (the surface's, turned towards the scanner).

    ``kind="lidar"``: a time-of-flight scanner sweeping ``resolution`` = (columns, rows) beams
    evenly in azimuth and elevation over ``fov`` = (horizontal, vertical) degrees; each return
    is the first hit within ``max_range``, its measured range off by Gaussian ``noise`` (a
    standard deviation in world units) along the beam. ``kind="structured_light"``: a
    projector at ``position`` and a camera ``baseline`` world units to its right (perpendicular
    to the view direction and ``up``) triangulate the points that both see, so surface in the
    camera's shadow gives no points; the depth noise of triangulation grows with the square of
    the range, ``noise`` being its standard deviation at range 1. Beams that hit nothing give no
    point. Ray casting runs in Embree on all cores; the same ``seed`` gives the same noise."""
    if kind not in ("lidar", "structured_light"):
        raise ValueError(f"kind must be 'lidar' or 'structured_light', got {kind!r}")
    scene = surface if isinstance(surface, RayScene) else RayScene(surface)
    eye, look_at, up_vector = (np.asarray(x, dtype=np.float64).reshape(3) for x in (position, target, up))
    forward = look_at - eye
    if not (np.isfinite(forward).all() and np.linalg.norm(forward) > 0):
        raise ValueError(f"scan: position {eye.tolist()} and target {look_at.tolist()} must be distinct finite points")
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up_vector)
    if not np.linalg.norm(right) > 1e-12:
        raise ValueError(f"scan: up {up_vector.tolist()} is parallel to the view direction")
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    if np.ndim(resolution) != 1 or len(resolution) != 2:
        raise ValueError(f"resolution must be (columns, rows), got {resolution!r}")
    columns, rows = (_positive_int(x, "resolution") for x in resolution)
    h_fov, v_fov = (float(x) for x in np.broadcast_to(np.asarray(fov, dtype=float), 2))
    if not (0 < h_fov < 360 and 0 < v_fov < 180):
        raise ValueError(f"fov must be (horizontal, vertical) degrees in (0, 360) x (0, 180), got {fov}")
    if not (noise >= 0 and math.isfinite(noise)) or not max_range > 0:
        raise ValueError(f"noise must be finite and >= 0 and max_range > 0, got noise={noise}, max_range={max_range}")
    # Beams at the centres of an even azimuth x elevation grid.
    azimuth = np.radians(((np.arange(columns) + 0.5) / columns - 0.5) * h_fov)
    elevation = np.radians((0.5 - (np.arange(rows) + 0.5) / rows) * v_fov)
    az, el = np.meshgrid(azimuth, elevation)
    directions = (
        np.cos(el)[..., None] * (np.cos(az)[..., None] * forward + np.sin(az)[..., None] * right)
        + np.sin(el)[..., None] * true_up
    ).reshape(-1, 3)
    origins = np.broadcast_to(eye, directions.shape)
    hits = scene.intersect(origins, directions, np.zeros(len(directions)), np.full(len(directions), float(max_range)))
    seen = hits.hit
    points, directions, ranges = hits.point[seen], directions[seen], hits.t[seen]
    assert hits.normal is not None  # intersect computes every field unless told otherwise
    normals = hits.normal[seen].astype(np.float64)
    if kind == "structured_light":
        if not (baseline > 0 and math.isfinite(baseline)):
            raise ValueError(f"baseline must be a positive distance, got {baseline}")
        camera = eye + baseline * right
        to_point = points - camera
        # Seen by the camera: nothing between it and the point (a small margin short of the point).
        blocked = scene.occluded(
            np.broadcast_to(camera, to_point.shape), to_point, np.zeros(len(points)), np.full(len(points), 1.0 - 1e-6)
        )
        keep = ~blocked
        points, directions, ranges, normals = points[keep], directions[keep], ranges[keep], normals[keep]
    if noise > 0:
        rng = np.random.default_rng(seed)
        sigma = noise * (ranges**2 if kind == "structured_light" else 1.0)
        points = points + (rng.normal(size=len(points)) * sigma)[:, None] * directions
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    normals *= np.where(np.einsum("ij,ij->i", normals, directions) > 0, -1.0, 1.0)[:, None]
    return PointCloud(points, normals)


def reconstruct(
    cloud: PointCloud,
    method: Reconstruction = "poisson",
    *,
    progress: Optional[ProgressCallback] = None,
    **options: Any,
) -> Mesh:
    """A triangle :class:`shapekit.Mesh` through the points of ``cloud``:

    * ``"poisson"``: Poisson surface reconstruction from oriented normals (see
      :meth:`PointCloud.orient_normals`), closed and wound outward. ``solver="screened"``
      (default): shapekit's screened Poisson solver (Kazhdan & Hoppe 2013, on all cores, no GPL
      code): a grid of 2^``depth`` cubes (default 8, 1 to 10) over the points' bounding cube
      enlarged ``scale`` times (default 1.1), samples weighted by their area (1 / local density,
      ``density_weights=True``), the implicit function pulled to 0 at the samples with weight
      ``screening`` (alpha, default 4; 0 is plain Poisson), solved coarse to fine (whole grids up
      to depth 5, then each finer level, while most samples' neighbourhoods hold at least
      ``samples_per_node`` samples per cube, default 0.15, only in a band around those samples,
      and while the median sample lies within ``noise_cells`` finer cells of the current
      level's surface, default 0.35, ``math.inf`` never stops: noisier samples would be fitted,
      bumps and spurious handles, so noisy scans stop a level or two coarser), optionally
      low-pass filtered (``smoothing`` passes of [1/4, 1/2, 1/4] per axis over the finest
      level's function, default 0: smoother surfaces from noisy scans, rounded detail on clean
      ones) and contoured by marching cubes on the finest level's grid where the surface passes
      (capped at the cube if the surface reaches it), dropping components narrower than
      ``min_component_cells`` finest cubes (2^``depth`` across the enlarged bounding cube) along
      every axis (default 2: the specks marching cubes closes around a lone grid node; 0 keeps
      every component); O(n log n + surface cells x levels);
      ``timings`` is filled with the seconds of each phase (``density``, ``system``, ``solve``,
      ``contouring``), the ``isovalue`` and per-level ``unknowns`` and ``iterations``; a
      solve whose memory, estimated before any work from the band of 8³-node bricks around the
      sampled cells of the finest level, would exceed ``max_memory`` bytes (default half the
      physical memory) raises MemoryError stating the estimate and the limit.
      ``solver="cgal"``: CGAL's Poisson reconstruction, options ``spacing`` (world units,
      default CGAL's average spacing over 6 neighbours); ``mesher="marching_cubes"`` (default:
      the implicit function sampled on cubes of ``voxel_size``, default the spacing, only where
      the surface passes, contoured on all cores) or ``"surface_mesher"`` (CGAL's sequential
      mesher, default criteria: far fewer, coarser triangles, whose chords may lie up to 0.375 x
      the spacing from the zero set the marching cubes follow); ``solver_tolerance`` (relative
      residual of the conjugate gradients, default 1e-6); ``timings`` (``spacing``,
      ``refinement``, ``assembly``, ``solve``, ``contouring``, ``solver_iterations``,
      ``triangulation_vertices``, ``average_spacing``, ``voxel_size``);
    * ``"advancing_front"``: CGAL's advancing-front reconstruction, interpolating the points
      themselves (no normals; options ``radius_ratio_bound=5``, ``beta=0.52``); unused points are
      dropped from the mesh; closed parts face outward, and the same cloud gives the same mesh on
      every run;
    * ``"level_set"``: :func:`shapekit.volume.points_to_level_set` with spheres of ``radius``
      (default 2 x the mean nearest-neighbour spacing) on voxels of ``voxel_size`` (default
      radius / 2), eroded back by the radius and meshed (closed, slightly smoothed corners).

    ``progress``: a callable taking the fraction done (0 to 1), called from this thread at most
    every 0.1 s during the work; returning False cancels with :class:`shapekit.errors.Cancelled`.
    Checked mode compares the screened solver's implicit function (at depth at most 4, clouds up
    to 4000 points) with the dense numpy solve of :mod:`shapekit.reference.pointcloud`. Check the
    result with ``mesh.topology()`` and :func:`hausdorff_distance`."""
    if not isinstance(cloud, PointCloud):
        raise TypeError(f"reconstruct needs a PointCloud, got {type(cloud).__name__}")
    cloud._require_points("reconstruct")
    with operation(progress) as stages:
        stages.stage(0.0, 0.95)  # then the result's half-edge mesh
        return _reconstruct(cloud, method, options, stages)


def _reconstruct(cloud: PointCloud, method: str, options: Dict[str, Any], stages: Any) -> Mesh:
    if method == "poisson":
        if cloud.normals is None:
            raise ValueError("Poisson reconstruction needs oriented normals: call estimate_normals and orient_normals")
        timings = options.pop("timings", None)
        solver = options.pop("solver", "screened")
        report: Dict[str, Any]
        if solver == "screened":
            speck = _finite_number(options.pop("min_component_cells", 2.0), "min_component_cells", 0.0)
            depth, scale = options.get("depth", 8), options.get("scale", 1.1)
            screened = _screened_poisson(cloud, options)  # validates depth and scale
            triangles = _without_specks(screened.points, screened.triangles, speck * _finest_cell(cloud, depth, scale))
            points, indices = _referenced(screened.points, triangles.reshape(-1))
            offsets = np.arange(0, len(indices) + 1, 3, dtype=np.int32)
            report = dict(screened.seconds)
            report.update(isovalue=screened.isovalue, unknowns=screened.unknowns, iterations=screened.iterations)
        elif solver == "cgal":
            solved = cgal("shapekit.pointcloud.reconstruct(solver='cgal')").reconstruction.poisson_reconstruction(
                cloud.points,
                cloud.normals,
                float(options.pop("spacing", 0.0)),
                str(options.pop("mesher", "marching_cubes")),
                float(options.pop("voxel_size", 0.0)),
                float(options.pop("solver_tolerance", 1e-6)),
            )
            points, offsets, indices = solved.points, solved.face_offsets, solved.face_indices
            report = dict(solved.seconds)
            report.update(
                solver_iterations=solved.solver_iterations,
                triangulation_vertices=solved.triangulation_vertices,
                average_spacing=solved.average_spacing,
            )
            if solved.voxel_size is not None:
                report["voxel_size"] = solved.voxel_size
        else:
            raise ValueError(f"solver must be 'screened' or 'cgal', got {solver!r}")
        if timings is not None:
            timings.update(report)
    elif method == "advancing_front":
        points, (offsets, indices) = cgal(
            "shapekit.pointcloud.reconstruct(method='advancing_front')"
        ).reconstruction.advancing_front_reconstruction(
            cloud.points, float(options.pop("radius_ratio_bound", 5.0)), float(options.pop("beta", 0.52))
        )
        points, indices = _referenced(points, indices)
    elif method == "level_set":
        radius = options.pop("radius", None)
        if radius is None:
            k = min(2, len(cloud))
            radius = 2.0 * float(cloud.knn(k)[1][:, k - 1].mean()) or 1.0
        voxel = float(options.pop("voxel_size", radius / 2))
        if options:
            raise TypeError(f"unknown options for {method!r}: {sorted(options)}")
        return _level_set_surface(cloud.points, float(radius), voxel, stages)
    else:
        raise ValueError(f"method must be 'poisson', 'advancing_front' or 'level_set', got {method!r}")
    if options:
        raise TypeError(f"unknown options for {method!r}: {sorted(options)}")
    stages.stage(0.95, 1.0)
    return Mesh._from_arrays(points, offsets, indices)


def _referenced(points: np.ndarray, indices: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The points that ``indices`` use, in their order, and the indices renumbered to them."""
    used = np.zeros(len(points), bool)
    used[indices] = True
    renumber = np.cumsum(used) - 1
    return points[used], renumber[indices].astype(np.int32)


def _finest_cell(cloud: PointCloud, depth: int, scale: float) -> float:
    """The edge of the screened solver's finest cubes: the points' bounding cube enlarged
    ``scale`` times, over 2^``depth``."""
    return float(scale) * float(np.ptp(cloud.points, axis=0).max()) / float(1 << int(depth))


def _without_specks(points: np.ndarray, triangles: np.ndarray, size: float) -> np.ndarray:
    """``triangles`` (m, 3) without the components whose bounding box is smaller than ``size``
    along every axis. Marching cubes closes a surface around a lone grid node on the far side
    of the isovalue, a component narrower than two cells that no sampled surface has; O(m)."""
    if size <= 0 or len(triangles) == 0:
        return triangles
    offsets = np.arange(0, 3 * len(triangles) + 1, 3, dtype=np.int32)
    labels = _core.mesh.face_components(points, offsets, triangles.reshape(-1), "vertex")
    n = int(labels.max()) + 1
    if n == 1:
        return triangles
    corners = points[triangles]
    lo, hi = np.full((n, 3), np.inf), np.full((n, 3), -np.inf)
    np.minimum.at(lo, labels, corners.min(axis=1))
    np.maximum.at(hi, labels, corners.max(axis=1))
    keep: np.ndarray = (hi - lo).max(axis=1) >= size
    kept: np.ndarray = triangles[keep[labels]]
    return kept


def _finite_number(value: Any, name: str, low: float) -> float:
    if (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, (int, float, np.integer, np.floating))
        or not math.isfinite(value)
        or value < low
    ):
        raise ValueError(f"{name} must be a finite number >= {low:g}, got {value!r}")
    return float(value)


class _PoissonSettings(TypedDict):
    """The screened Poisson solve's options, validated (see :meth:`PointCloud.reconstruct`)."""

    depth: int
    screening: float
    scale: float
    samples_per_node: float
    density_weights: bool
    smoothing: int


def _screened_poisson(cloud: PointCloud, options: Dict[str, Any]) -> _core.pointcloud.ScreenedPoissonResult:
    """Validated options, the C++ solve and, in checked mode, the comparison of its implicit
    function with the numpy reference (at depth at most 4)."""
    depth = options.pop("depth", 8)
    if not is_integer(depth) or not 1 <= depth <= 10:
        raise ValueError(f"depth must be an integer from 1 to 10, got {depth!r}")
    screening = _finite_number(options.pop("screening", 4.0), "screening", 0.0)
    scale = _finite_number(options.pop("scale", 1.1), "scale", 1.0)
    samples_per_node = _finite_number(options.pop("samples_per_node", 0.15), "samples_per_node", 0.0)
    density_weights = bool(options.pop("density_weights", True))
    smoothing = options.pop("smoothing", 0)
    if not is_integer(smoothing) or not 0 <= smoothing <= 16:
        raise ValueError(f"smoothing must be an integer from 0 to 16 (passes), got {smoothing!r}")
    settings = _PoissonSettings(
        depth=int(depth),
        screening=screening,
        scale=scale,
        samples_per_node=samples_per_node,
        density_weights=density_weights,
        smoothing=int(smoothing),
    )
    noise_cells = options.pop("noise_cells", 0.35)
    if noise_cells != math.inf:
        noise_cells = _finite_number(noise_cells, "noise_cells (or math.inf)", 0.0)
    if len(cloud) < 4:
        raise ValueError(f"screened Poisson reconstruction needs at least 4 points, got {len(cloud)}")
    normals = cloud.normals
    assert normals is not None  # reconstruct refuses a cloud without normals
    _check_poisson_memory(cloud.points, settings["depth"], settings["scale"], options.pop("max_memory", None))
    result = _core.pointcloud.screened_poisson_reconstruction(
        cloud.points, normals, noise_cells=float(noise_cells), **settings
    )
    checked: _core.pointcloud.ScreenedPoissonResult = _checks.pointcloud.screened_poisson(result, cloud, settings)
    return checked


# Bytes of the screened solver per grid slot of a level's band (the bricks of 8^3 cells and nodes
# it allocates: band flag, node kind, value, unknown number, gradient field), per unknown (six
# neighbours, degree, diagonal, residual, slot, the solve's vectors), per cell holding samples
# (its 8x8 screening terms and splats, 432 bytes, and their products) and per sample.
_POISSON_BYTES_PER_SLOT = 26
# The band's share of its bricks' nodes (measured: 1.34M unknowns in 5.3M slots of a sphere's
# band at depth 8, band_cells 3).
_POISSON_UNKNOWNS_PER_SLOT = 0.25
_POISSON_BYTES_PER_UNKNOWN = 100
_POISSON_BYTES_PER_SAMPLE_CELL = 500
_POISSON_BYTES_PER_SAMPLE = 112
_POISSON_BAND_CELLS = 3  # the dilation of the sampled cells (ScreenedPoissonOptions::band_cells)


def _poisson_memory_estimate(points: Any, depth: int = 8, scale: float = 1.1) -> float:
    """Bytes the screened Poisson solver (``pointcloud.reconstruct``, ``solver="screened"``) will
    hold at its peak for ``points`` (n, 3) at ``depth``: its finest level's band of 8³ bricks
    around the sampled cells (counted here, O(n log n)), its unknowns and sample cells, the
    coarser levels (a third more) and the dense tables (brick tables, the density grid two
    levels coarser). Within 10 % above the peak measured on spheres of 60k points at depth 8 and
    200k at depth 9; a level refined only where samples are dense holds less."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    n = len(p)
    cells = 1 << int(depth)
    lo, hi = p.min(axis=0), p.max(axis=0)
    side = float(scale) * float((hi - lo).max())
    if not (side > 0 and math.isfinite(side)):
        return 0.0
    origin = 0.5 * (lo + hi) - 0.5 * side
    c = np.clip(np.floor((p - origin) / (side / cells)).astype(np.int64), 0, cells - 1)
    c = np.unique(c[:, 0] << 42 | c[:, 1] << 21 | c[:, 2])
    sampled = np.stack([c >> 42, c >> 21 & (1 << 21) - 1, c & (1 << 21) - 1], axis=1)
    r = _POISSON_BAND_CELLS
    bricks = np.unique(
        np.concatenate(
            [
                ((sampled[:, 0] + dx >> 3) + 1) << 42
                | ((sampled[:, 1] + dy >> 3) + 1) << 21
                | ((sampled[:, 2] + dz >> 3) + 1)
                for dx in (-r, r)
                for dy in (-r, r)
                for dz in (-r, r)
            ]
        )
    )
    slots = 512 * len(bricks)
    finest = (
        slots * _POISSON_BYTES_PER_SLOT
        + slots * _POISSON_UNKNOWNS_PER_SLOT * _POISSON_BYTES_PER_UNKNOWN
        + len(sampled) * _POISSON_BYTES_PER_SAMPLE_CELL
    )
    tables = 2 * 8 * (cells // 8 + 1) ** 3 + 8 * ((cells >> 2) + 1) ** 3
    return 4 / 3 * finest + tables + n * _POISSON_BYTES_PER_SAMPLE


def _check_poisson_memory(points: np.ndarray, depth: int, scale: float, max_memory: Any) -> None:
    limit = memory_limit(max_memory)
    estimate = _poisson_memory_estimate(points, depth, scale)
    if estimate > limit:
        raise MemoryError(
            f"screened Poisson reconstruction at depth {depth} of {len(points)} points would take about "
            f"{estimate / 2**30:.3g} GiB, beyond the limit of {limit / 2**30:.3g} GiB; use a smaller depth "
            "or pass a larger max_memory"
        )


def _level_set_surface(points: np.ndarray, radius: float, voxel_size: float, stages: Any) -> Mesh:
    """The union of spheres around surface samples is a shell: its outer side lies ``radius``
    outside the surface, its inner sides (one per cavity) as far inside. The outer side (the
    component of largest volume) is filled as a solid and eroded back by ``radius``. ``stages``:
    the progress of the operation around it (of :func:`shapekit._progress.operation`)."""
    stages.stage(0.0, 0.25)
    shell = volume.points_to_level_set(points, radius, voxel_size).to_mesh()
    stages.stage(0.25, 0.35)
    if shell.n_faces == 0:
        raise ValueError("level-set reconstruction produced no surface; increase radius")
    _, report = repair.orient_outward(shell)
    volumes = np.nan_to_num(np.abs(report.component_volumes))
    outer = np.flatnonzero(report.face_component == int(np.argmax(volumes)))
    offsets, indices = shell.face_offsets, shell.face_indices
    sizes = np.diff(offsets)[outer]
    corners = indices[
        np.repeat(offsets[outer], sizes) + np.arange(sizes.sum()) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    ]
    solid = Mesh(shell.vertices, (np.concatenate([[0], np.cumsum(sizes)]), corners))
    stages.stage(0.35, 0.7)
    filled = volume.mesh_to_level_set(solid, voxel_size)
    stages.stage(0.7, 0.9)
    eroded = filled.offset(-radius)
    stages.stage(0.9, 1.0)
    return eroded.to_mesh()


@mesh_arguments("a", "b")
def hausdorff_distance(a: Mesh, b: Mesh, samples: int = 20000, seed: int = 0) -> Tuple[float, float]:
    """Symmetric Hausdorff distance between two meshes and their mean distance, in world units:
    ``(h.max, h.mean)`` of :func:`shapekit.processing.hausdorff` (``samples`` area-uniform points
    on each surface plus its vertices, each measured to the other surface exactly)."""
    h = hausdorff(a, b, samples, seed)
    return h.max, h.mean
