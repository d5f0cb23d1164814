"""Primitive solids as closed, outward-wound triangle meshes (the leaves of CSG).

Every primitive takes a ``resolution`` (segments around a full circle; cells along a box
edge; subdivision level for the icosphere) and an optional 4x4 ``transform`` (column-vector
convention, as shapekit.transform) placing it; a mirroring transform keeps the faces outward.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

from . import repair
from .mesh import Mesh
from .transform import apply, is_affine

_T = (1 + 5**0.5) / 2
_ICOSAHEDRON_VERTICES = np.array(
    [
        [-1, _T, 0],
        [1, _T, 0],
        [-1, -_T, 0],
        [1, -_T, 0],
        [0, -1, _T],
        [0, 1, _T],
        [0, -1, -_T],
        [0, 1, -_T],
        [_T, 0, -1],
        [_T, 0, 1],
        [-_T, 0, -1],
        [-_T, 0, 1],
    ]
)
_ICOSAHEDRON_FACES = np.array(
    [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ]
)


def icosphere(
    level: int = 2, radius: float = 1.0, center: Sequence[float] = (0.0, 0.0, 0.0), transform: Optional[Any] = None
) -> Mesh:
    """A sphere triangulated from the icosahedron: each level splits every triangle into four at
    its edge midpoints and pushes the new vertices onto the sphere.

    20 * 4**level triangles, 10 * 4**level + 2 vertices, all on the sphere of ``radius``
    (length units) around ``center``; wound outward. Level 0 is the regular icosahedron."""
    if level < 0:
        raise ValueError(f"level must be at least 0, got {level}")
    if not radius > 0:
        raise ValueError(f"radius must be positive, got {radius}")
    vertices = _ICOSAHEDRON_VERTICES / np.linalg.norm(_ICOSAHEDRON_VERTICES, axis=1, keepdims=True)
    faces = _ICOSAHEDRON_FACES
    for _ in range(level):
        m = len(faces)
        sides = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
        edges, side_edge = np.unique(sides, axis=0, return_inverse=True)
        midpoints = vertices[edges].sum(axis=1)
        midpoints /= np.linalg.norm(midpoints, axis=1, keepdims=True)
        ab, bc, ca = (side_edge.reshape(-1)[k * m : (k + 1) * m] + len(vertices) for k in range(3))
        a, b, c = faces.T
        faces = np.concatenate([np.stack(t, axis=1) for t in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))])
        vertices = np.vstack([vertices, midpoints])
    return _solid(radius * vertices + np.asarray(center, dtype=float), faces, transform)


def _positive(value: float, name: str) -> float:
    value = float(value)
    if not value > 0 or not np.isfinite(value):
        raise ValueError(f"{name} must be positive and finite, got {value}")
    return value


def _resolution(resolution: int, minimum: int) -> int:
    if int(resolution) != resolution or resolution < minimum:
        raise ValueError(f"resolution must be an integer of at least {minimum}, got {resolution}")
    return int(resolution)


def _solid(vertices: np.ndarray, faces: np.ndarray, transform: Optional[Any]) -> Mesh:
    """Places the solid by ``transform`` and winds it outward: a mirroring transform reverses
    the triangles, as a negative determinant turns the volume inside out."""
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces, dtype=np.int32)
    if transform is not None:
        matrix = np.asarray(transform, dtype=float)
        if matrix.shape != (4, 4) or not is_affine(matrix):
            raise ValueError(f"transform must be an affine 4x4 matrix, got shape {matrix.shape}")
        if not abs(np.linalg.det(matrix[:3, :3])) > 0:
            raise ValueError("transform is singular: it flattens the solid")
        vertices = apply(matrix, vertices)
        if np.linalg.det(matrix[:3, :3]) < 0:
            faces = faces[:, ::-1]
    return Mesh(vertices, np.ascontiguousarray(faces))


def _grid_faces(rows: int, columns: int, start: int = 0, wrap: bool = True) -> np.ndarray:
    """Two triangles per cell of a rows x columns grid of vertices ``start + r * columns + c``;
    ``wrap`` joins the last column to the first (a band around an axis)."""
    rows_grid, columns_grid = np.meshgrid(
        np.arange(rows - 1), np.arange(columns if wrap else columns - 1), indexing="ij"
    )
    r, c = rows_grid.ravel(), columns_grid.ravel()
    a = start + r * columns + c
    b = start + r * columns + (c + 1) % columns
    d, e = a + columns, b + columns
    return np.concatenate([np.stack([a, b, e], 1), np.stack([a, e, d], 1)])


def _fan(apex: int, ring: np.ndarray, outward_is_forward: bool) -> np.ndarray:
    """Triangles joining ``apex`` to each edge of a closed ``ring`` of vertex indices."""
    nxt = np.roll(ring, -1)
    apexes = np.full(len(ring), apex)
    return np.stack([apexes, ring, nxt] if outward_is_forward else [apexes, nxt, ring], 1)


def box(
    size: Any = (1.0, 1.0, 1.0),
    center: Sequence[float] = (0.0, 0.0, 0.0),
    resolution: int = 1,
    transform: Optional[Any] = None,
) -> Mesh:
    """An axis-aligned box of edge lengths ``size`` (a number for a cube) around ``center``.

    Each face is a ``resolution`` x ``resolution`` grid of squares, each split into two
    triangles: 12 * resolution**2 triangles, 6 * resolution**2 + 2 vertices."""
    n = _resolution(resolution, 1)
    size = np.broadcast_to(np.asarray(size, dtype=float), (3,))
    for s in size:
        _positive(s, "size")
    # Lattice points on the surface of the cube {0..n}^3, welded by their integer coordinates.
    i = np.arange(n + 1)
    lattice = np.stack(np.meshgrid(i, i, i, indexing="ij"), -1).reshape(-1, 3)
    on_surface = ((lattice == 0) | (lattice == n)).any(axis=1)
    number = np.full(len(lattice), -1)
    number[on_surface] = np.arange(on_surface.sum())
    faces = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, n):
            a_grid, b_grid = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
            a, b = a_grid.ravel(), b_grid.ravel()
            q = []
            for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):  # counter-clockwise about +axis
                p = np.zeros((len(a), 3), dtype=int)
                p[:, axis], p[:, u], p[:, v] = side, a + du, b + dv
                q.append(number[(p[:, 0] * (n + 1) + p[:, 1]) * (n + 1) + p[:, 2]])
            if side == 0:
                q = q[::-1]
            faces += [np.stack([q[0], q[1], q[2]], 1), np.stack([q[0], q[2], q[3]], 1)]
    vertices = (lattice[on_surface] / n - 0.5) * size + np.asarray(center, dtype=float)
    return _solid(vertices, np.concatenate(faces), transform)


def uv_sphere(
    radius: float = 1.0,
    center: Sequence[float] = (0.0, 0.0, 0.0),
    resolution: int = 32,
    transform: Optional[Any] = None,
) -> Mesh:
    """A sphere of ``radius`` around ``center`` by longitude and latitude: ``resolution``
    segments around the z axis, ``resolution // 2`` rings from pole to pole (one vertex at each
    pole). 2 * resolution * (resolution // 2 - 1) triangles."""
    n = _resolution(resolution, 3)
    radius = _positive(radius, "radius")
    rings = max(2, n // 2)
    theta = np.pi * np.arange(1, rings) / rings  # polar angle of the inner rings
    phi = 2 * np.pi * np.arange(n) / n
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring_points = np.stack([st * np.cos(phi), st * np.sin(phi), np.broadcast_to(ct, (rings - 1, n))], -1).reshape(-1, 3)
    vertices = np.vstack([ring_points, [[0, 0, 1], [0, 0, -1]]]) * radius + np.asarray(center, dtype=float)
    north, south = len(ring_points), len(ring_points) + 1
    faces = [
        _grid_faces(rings - 1, n)[:, ::-1],
        _fan(north, np.arange(n), True),
        _fan(south, np.arange(n) + (rings - 2) * n, False),
    ]
    return _solid(vertices, np.concatenate(faces), transform)


def _revolved_rings(profile: np.ndarray, n: int) -> Tuple[np.ndarray, np.ndarray]:
    """Sweeps a closed profile polygon of (r, z) points (r >= 0) around the z axis in ``n``
    steps. Profile points on the axis become one vertex each; edges along the axis sweep no
    surface. Returns (vertices, triangles), wound by the profile's direction."""
    phi = 2 * np.pi * np.arange(n) / n
    index: List[Any] = []
    vertices: List[Any] = []
    for r, z in profile:
        if r == 0:
            index.append(np.full(n, len(vertices)))
            vertices.append([0.0, 0.0, z])
        else:
            index.append(len(vertices) + np.arange(n))
            vertices.extend(np.stack([r * np.cos(phi), r * np.sin(phi), np.full(n, z)], 1))
    faces = []
    for k in range(len(profile)):
        a, b = index[k], index[(k + 1) % len(profile)]
        a2, b2 = np.roll(a, -1), np.roll(b, -1)
        if profile[k][0] == 0 and profile[(k + 1) % len(profile)][0] == 0:
            continue
        if profile[k][0] != 0:
            faces.append(np.stack([a, a2, b], 1))
        if profile[(k + 1) % len(profile)][0] != 0:
            faces.append(np.stack([a2, b2, b], 1))
    return np.asarray(vertices, dtype=float), np.concatenate(faces)


def _outward(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The faces reversed if they enclose a negative volume (divergence theorem)."""
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    return faces[:, ::-1] if np.einsum("ij,ij->i", a, np.cross(b, c)).sum() < 0 else faces


def revolve(profile: Any, resolution: int = 32, transform: Optional[Any] = None) -> Mesh:
    """The solid swept by a simple closed polygon ``profile`` ((k, 2) points (r, z), r >= 0,
    either winding) turning once around the z axis in ``resolution`` steps. Points with r = 0
    lie on the axis and become single vertices (a cone's apex, a sphere's pole)."""
    n = _resolution(resolution, 3)
    profile = np.asarray(profile, dtype=float)
    if profile.ndim != 2 or profile.shape[1] != 2 or len(profile) < 3:
        raise ValueError(f"profile must be (k, 2) points (r, z) with k >= 3, got shape {profile.shape}")
    if (profile[:, 0] < 0).any():
        bad = int(np.argmax(profile[:, 0] < 0))
        raise ValueError(
            f"profile point {bad} has r = {profile[bad, 0]} < 0: the profile must lie on one side of the axis"
        )
    vertices, faces = _revolved_rings(profile, n)
    return _solid(vertices, _outward(vertices, faces), transform)


def cylinder(radius: float = 1.0, height: float = 1.0, resolution: int = 32, transform: Optional[Any] = None) -> Mesh:
    """A cylinder of ``radius`` around the z axis, z in [-height/2, height/2], with
    ``resolution`` sides; the caps are fans around their centres. 4 * resolution triangles."""
    return cone(radius, height, resolution, top_radius=radius, transform=transform)


def cone(
    radius: float = 1.0,
    height: float = 1.0,
    resolution: int = 32,
    top_radius: float = 0.0,
    transform: Optional[Any] = None,
) -> Mesh:
    """A cone (``top_radius`` 0) or frustum around the z axis: base of ``radius`` at
    z = -height/2, top of ``top_radius`` at z = height/2, ``resolution`` sides."""
    radius, height = _positive(radius, "radius"), _positive(height, "height")
    top = float(top_radius)
    if top < 0:
        raise ValueError(f"top_radius must be at least 0, got {top}")
    h = height / 2
    profile = [(0, -h), (radius, -h), (top, h), (0, h)] if top > 0 else [(0, -h), (radius, -h), (0, h)]
    return revolve(profile, resolution, transform)


def torus(
    major_radius: float = 1.0, minor_radius: float = 0.25, resolution: int = 32, transform: Optional[Any] = None
) -> Mesh:
    """A torus around the z axis: tube of ``minor_radius`` whose centre circle has
    ``major_radius``; ``resolution`` segments around the axis, ``max(3, resolution // 2)``
    around the tube. Genus 1."""
    major, minor = _positive(major_radius, "major_radius"), _positive(minor_radius, "minor_radius")
    if not minor < major:
        raise ValueError(f"minor_radius {minor} must be less than major_radius {major}")
    tube = max(3, _resolution(resolution, 3) // 2)
    angle = 2 * np.pi * np.arange(tube) / tube
    return revolve(np.stack([major + minor * np.cos(angle), minor * np.sin(angle)], 1), resolution, transform)


def extrude(polygon: Any, height: float = 1.0, transform: Optional[Any] = None) -> Mesh:
    """The prism of a simple polygon ``polygon`` ((k, 2) points in the xy plane, either winding,
    convex or not) from z = 0 to z = ``height``. Caps are ear-clipped (shapekit.repair.triangulate)."""
    height = _positive(height, "height")
    polygon = np.asarray(polygon, dtype=float)
    if polygon.ndim != 2 or polygon.shape[1] != 2 or len(polygon) < 3:
        raise ValueError(f"polygon must be (k, 2) points with k >= 3, got shape {polygon.shape}")
    x, y = polygon.T
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    if area == 0:
        raise ValueError("polygon has zero area")
    if area < 0:
        polygon = polygon[::-1]
    k = len(polygon)
    vertices = np.vstack([np.column_stack([polygon, np.zeros(k)]), np.column_stack([polygon, np.full(k, height)])])
    ring = np.arange(k)
    sides = np.stack([ring, np.roll(ring, -1), np.roll(ring, -1) + k, ring + k], 1)
    caps = Mesh(vertices, [list(ring[::-1]), list(ring + k)] + sides.tolist())
    triangles, _ = repair.triangulate(caps, "ear")
    return _solid(triangles.vertices, triangles.faces, transform)
