"""Mesh repair: orientation, welding, unreferenced vertices, degenerate faces, triangulation.

Every function takes a :class:`~shapekit.Mesh`, works on the mesh *as stored* (its
constructor's vertices ``mesh.vertices[:mesh.n_stored_vertices]`` and ``mesh.stored_faces()``,
so non-manifold input is repaired as given, not as split) and returns ``(new_mesh, report)``:
a new Mesh and a frozen report of numpy arrays (int32 indices, read-only) and counts saying
exactly what changed; ``str(report)`` is a one-line summary. The work is done in C++
(``shapekit/repair.hpp``); in checked mode (:func:`shapekit.checked`) each result is compared
with the plain-numpy reference in :mod:`shapekit.reference.repair`.

Attributes (``mesh.attributes``) are carried over: per-vertex rows (``vertex_normals``,
``vertex_colors``) follow the vertex renumbering, per-face rows (``facet_normals``) follow the
faces (negated for flipped faces). Per-corner attributes (``corner_*``) are kept while every
corner stays where it was and dropped as soon as faces change (flipped, collapsed, removed,
triangulated); OpenSubdiv ``tags`` (which hold vertex and face indices) are dropped when either
numbering changes (welding, removing vertices or faces, triangulating). What was dropped is listed in ``report.dropped_attributes``. Other
attributes (``texcoords``, ``normals`` pools, ...) are kept unchanged.

If the result cannot be held as a manifold, the new Mesh splits it (with a warning) like any
Mesh; pass ``on_nonmanifold="raise"`` to get :class:`shapekit.NonManifoldError` instead.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _checks, _core
from ._types import OnNonManifold
from .mesh import _PER_VERTEX_ATTRIBUTES, Mesh, MeshLike, as_mesh, mesh_arguments

__all__ = [
    "CleanReport",
    "DegenerateFacesReport",
    "OrientReport",
    "OutwardReport",
    "TriangulateReport",
    "UnreferencedReport",
    "WeldReport",
    "orient_consistently",
    "orient_outward",
    "remove_degenerate_faces",
    "remove_unreferenced_vertices",
    "triangulate",
    "weld_vertices",
    "clean",
]

_PER_FACE_ATTRIBUTES = ("facet_normals",)
_INDEX_ATTRIBUTES = ("tags",)  # refer to vertex / face numbers we cannot rewrite


def _frozen_arrays(obj: Any) -> None:
    for f in fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, np.ndarray):
            value.setflags(write=False)


def _count(n: int, what: str, plural: str = "") -> str:
    return f"{n} {what if n == 1 else (plural or what + 's')}"


def _dropped_text(dropped: Tuple[str, ...]) -> str:
    return f"; dropped attributes {', '.join(dropped)}" if dropped else ""


@dataclass(frozen=True)
class OrientReport:
    """What :func:`orient_consistently` changed.

    ``flipped_faces`` (k,) faces whose corner order was reversed (first corner kept first).
    ``face_component`` (m,) the orientation component of each face: faces joined across edges
    with exactly two face corners, numbered in order of their lowest face. ``nonorientable_components``
    components no flipping makes consistent (a Möbius strip, a Klein bottle); their faces are
    flipped along a BFS tree and ``inconsistent_edges`` (e, 2) lists the two-face edges (lo, hi)
    still traversed the same way (always empty on orientable meshes)."""

    flipped_faces: np.ndarray
    face_component: np.ndarray
    nonorientable_components: np.ndarray
    inconsistent_edges: np.ndarray
    n_faces: int
    n_flipped: int
    n_components: int
    n_nonorientable: int
    dropped_attributes: Tuple[str, ...]

    def __post_init__(self) -> None:
        _frozen_arrays(self)

    def __str__(self) -> str:
        if self.n_nonorientable:
            state = (
                f"{self.n_nonorientable} not orientable ({_count(len(self.inconsistent_edges), 'edge')} "
                "left inconsistent)"
            )
        else:
            state = "all orientable, now consistent"
        return (
            f"orient_consistently: flipped {self.n_flipped} of {_count(self.n_faces, 'face')}; "
            f"{_count(self.n_components, 'component')}, {state}{_dropped_text(self.dropped_attributes)}"
        )


@dataclass(frozen=True)
class OutwardReport(OrientReport):
    """What :func:`orient_outward` changed: the fields of :class:`OrientReport` (``flipped_faces``
    relative to the input, after both steps) and, per component, ``component_volumes`` (signed
    volume after the operation; NaN for open or non-orientable components, whose "volume"
    would depend on the origin), ``closed_components`` (bool: every edge has two face corners)
    and ``reversed_components`` (closed orientable components that had negative volume and were
    flipped as a whole)."""

    component_volumes: np.ndarray
    closed_components: np.ndarray
    reversed_components: np.ndarray
    n_reversed: int

    def __str__(self) -> str:
        n_closed = int(np.count_nonzero(self.closed_components))
        bad = f", {self.n_nonorientable} not orientable" if self.n_nonorientable else ""
        return (
            f"orient_outward: flipped {self.n_flipped} of {_count(self.n_faces, 'face')}; "
            f"{_count(self.n_components, 'component')} ({n_closed} closed{bad}), "
            f"{self.n_reversed} turned inside out{_dropped_text(self.dropped_attributes)}"
        )


@dataclass(frozen=True)
class WeldReport:
    """What :func:`weld_vertices` changed.

    ``vertex_map`` (n,) old vertex -> new vertex; ``source_vertex`` (n_new,) the old vertex each
    new vertex keeps (the lowest index of its cluster, with its position); ``n_merged`` =
    n - n_new. ``degenerate_faces`` input faces left with fewer than 3 distinct vertices;
    ``removed_faces`` those of them dropped (only with ``remove_degenerate=True``);
    ``face_map`` (m_new,) new face -> input face."""

    vertex_map: np.ndarray
    source_vertex: np.ndarray
    degenerate_faces: np.ndarray
    removed_faces: np.ndarray
    face_map: np.ndarray
    tolerance: float
    n_vertices_before: int
    n_vertices_after: int
    n_merged: int
    n_degenerate: int
    dropped_attributes: Tuple[str, ...]

    def __post_init__(self) -> None:
        _frozen_arrays(self)

    def __str__(self) -> str:
        removed = f", {len(self.removed_faces)} removed" if len(self.removed_faces) else ""
        return (
            f"weld_vertices (tolerance {self.tolerance:g}): {self.n_vertices_before} -> "
            f"{_count(self.n_vertices_after, 'vertex', 'vertices')} ({self.n_merged} merged); "
            f"{_count(self.n_degenerate, 'degenerate face')}{removed}{_dropped_text(self.dropped_attributes)}"
        )


@dataclass(frozen=True)
class UnreferencedReport:
    """What :func:`remove_unreferenced_vertices` changed: ``removed_vertices`` (k,) and
    ``vertex_map`` (n,) old -> new, -1 for removed vertices."""

    removed_vertices: np.ndarray
    vertex_map: np.ndarray
    n_removed: int
    dropped_attributes: Tuple[str, ...]

    def __post_init__(self) -> None:
        _frozen_arrays(self)

    def __str__(self) -> str:
        return (
            f"remove_unreferenced_vertices: removed {self.n_removed} of {len(self.vertex_map)} vertices"
            f"{_dropped_text(self.dropped_attributes)}"
        )


@dataclass(frozen=True)
class DegenerateFacesReport:
    """What :func:`remove_degenerate_faces` changed: ``removed_faces`` (input faces with fewer
    than 3 distinct vertices once consecutive repeats collapse, or with area <= the tolerance),
    ``repaired_faces`` (input faces kept with repeated consecutive corners collapsed) and
    ``face_map`` (m_new,) new face -> input face."""

    removed_faces: np.ndarray
    repaired_faces: np.ndarray
    face_map: np.ndarray
    area_tolerance: float
    n_removed: int
    n_repaired: int
    dropped_attributes: Tuple[str, ...]

    def __post_init__(self) -> None:
        _frozen_arrays(self)

    def __str__(self) -> str:
        return (
            f"remove_degenerate_faces (area tolerance {self.area_tolerance:g}): removed {self.n_removed}, "
            f"repaired {self.n_repaired} of {_count(self.n_removed + len(self.face_map), 'face')}"
            f"{_dropped_text(self.dropped_attributes)}"
        )


@dataclass(frozen=True)
class TriangulateReport:
    """What :func:`triangulate` changed: ``face_map`` (t,) triangle -> input face;
    ``fallback_faces`` polygons for which ear clipping found no clean ear at some step
    (self-intersecting or degenerate polygons; their triangles may overlap or be wound
    against the polygon); ``n_triangulated`` polygons of more than 3 corners split."""

    face_map: np.ndarray
    fallback_faces: np.ndarray
    method: str
    n_triangles: int
    n_triangulated: int
    dropped_attributes: Tuple[str, ...]

    def __post_init__(self) -> None:
        _frozen_arrays(self)

    def __str__(self) -> str:
        fallback = f", {len(self.fallback_faces)} by fallback" if len(self.fallback_faces) else ""
        return (
            f"triangulate ({self.method}): {_count(self.n_triangulated, 'polygon')} split{fallback}, "
            f"{_count(self.n_triangles, 'triangle')} in all{_dropped_text(self.dropped_attributes)}"
        )


# ------------------------------------------------------------------------------ helpers


def _stored(mesh: MeshLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    return as_mesh(mesh)._stored_arrays()


def _carry_attributes(
    mesh: Mesh,
    *,
    vertex_source: Optional[np.ndarray] = None,
    faces_changed: bool = False,
    face_source: Optional[np.ndarray] = None,
    flipped: Optional[np.ndarray] = None,
    renumbered: bool = False,
) -> Tuple[Dict[str, Any], Tuple[str, ...]]:
    """The attributes of the new mesh and the names of those dropped.

    vertex_source: new vertex -> old (None: vertices unchanged). face_source: new face -> old
    (None: faces unchanged in number and order). faces_changed: some face's corners changed.
    flipped: faces (old numbering) whose winding was reversed. renumbered: vertex or face
    numbers changed."""
    n = mesh.n_stored_vertices
    kept: Dict[str, Any] = {}
    dropped: List[str] = []
    for key, value in mesh.attributes.items():
        if value is None:
            kept[key] = value
        elif key in _PER_VERTEX_ATTRIBUTES and len(value) >= n:
            array = np.asarray(value)[:n]
            kept[key] = array[vertex_source] if vertex_source is not None else array.copy()
        elif key.startswith("corner_"):
            if faces_changed:
                dropped.append(key)
            else:
                kept[key] = value
        elif key in _PER_FACE_ATTRIBUTES and len(value) == mesh.n_faces:
            array = np.array(value, copy=True)
            if flipped is not None and len(flipped):
                array[flipped] = -array[flipped]
            kept[key] = array[face_source] if face_source is not None else array
        elif key in _INDEX_ATTRIBUTES and renumbered:
            dropped.append(key)
        else:
            kept[key] = value
    return kept, tuple(dropped)


def _new_mesh(
    vertices: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    on_nonmanifold: OnNonManifold,
    attributes: Dict[str, Any],
) -> Mesh:
    if on_nonmanifold not in ("split", "raise"):
        raise ValueError(f"on_nonmanifold must be 'split' or 'raise', got {on_nonmanifold!r}")
    return Mesh._from_arrays(vertices, offsets, indices, attributes, on_nonmanifold=on_nonmanifold)


# ------------------------------------------------------------------------------ orientation


def _orient_report_fields(r: _core.repair.Orientation, m: int, dropped: Tuple[str, ...]) -> Dict[str, Any]:
    return dict(
        flipped_faces=r.flipped_faces,
        face_component=r.face_component,
        nonorientable_components=r.nonorientable_components,
        inconsistent_edges=r.inconsistent_edges,
        n_faces=m,
        n_flipped=len(r.flipped_faces),
        n_components=int(r.n_components),
        n_nonorientable=len(r.nonorientable_components),
        dropped_attributes=dropped,
    )


@mesh_arguments("mesh")
def orient_consistently(mesh: Mesh, *, on_nonmanifold: OnNonManifold = "split") -> Tuple[Mesh, OrientReport]:
    """Flip faces so that every edge shared by exactly two faces is traversed in opposite
    directions.

    Per component (faces joined across two-face edges; edges of one face or of three or more
    are ignored) a BFS from the lowest-index face, which keeps its winding, decides every other
    face. Non-orientable components (Möbius strips) are reported with the edges left
    inconsistent. A flipped face keeps its first corner: ``[a, b, c, d] -> [a, d, c, b]``."""
    points, offsets, indices = _stored(mesh)
    n = len(points)
    r = _checks.repair.orient_consistently(_core.repair.orient_consistently(offsets, indices, n), offsets, indices, n)
    flipped = r.flipped_faces
    attributes, dropped = _carry_attributes(mesh, faces_changed=len(flipped) > 0, flipped=flipped)
    new = _new_mesh(points, r.offsets, r.indices, on_nonmanifold, attributes)
    return new, OrientReport(**_orient_report_fields(r, len(offsets) - 1, dropped))


@mesh_arguments("mesh")
def orient_outward(mesh: Mesh, *, on_nonmanifold: OnNonManifold = "split") -> Tuple[Mesh, OutwardReport]:
    """:func:`orient_consistently`, then every closed, orientable component with negative
    signed volume is flipped as a whole, so that closed surfaces face outward (positive
    volume). Open and non-orientable components are only made consistent."""
    points, offsets, indices = _stored(mesh)
    r = _checks.repair.orient_outward(_core.repair.orient_outward(points, offsets, indices), points, offsets, indices)
    flipped = r.flipped_faces
    attributes, dropped = _carry_attributes(mesh, faces_changed=len(flipped) > 0, flipped=flipped)
    new = _new_mesh(points, r.offsets, r.indices, on_nonmanifold, attributes)
    report = OutwardReport(
        **_orient_report_fields(r, len(offsets) - 1, dropped),
        component_volumes=r.component_volumes,
        closed_components=r.closed_components,
        reversed_components=r.reversed_components,
        n_reversed=len(r.reversed_components),
    )
    return new, report


# ------------------------------------------------------------------------------ vertices


@mesh_arguments("mesh")
def weld_vertices(
    mesh: Mesh, tolerance: float = 0.0, *, remove_degenerate: bool = False, on_nonmanifold: OnNonManifold = "split"
) -> Tuple[Mesh, WeldReport]:
    """Merge vertices at distance ``<= tolerance`` (0: exactly equal positions).

    Clusters are formed by *single linkage*: vertices joined by a chain of vertices each within
    ``tolerance`` of the next end up in one cluster (so a cluster may be wider than the
    tolerance; the result does not depend on the vertex order). The lowest index of each cluster
    survives with its own position and survivors keep their relative order. Candidate pairs
    come from a grid hash (cells of size ``tolerance``, neighbouring cells checked) in C++.
    Faces are renumbered; faces left with fewer than 3 distinct vertices are reported in
    ``degenerate_faces`` and kept unless ``remove_degenerate=True`` (faces that merely repeat a
    vertex are kept; see :func:`remove_degenerate_faces`)."""
    tolerance = float(tolerance)
    points, offsets, indices = _stored(mesh)
    r = _core.repair.weld_vertices(points, offsets, indices, tolerance, bool(remove_degenerate))
    r = _checks.repair.weld_vertices(r, points, offsets, indices, tolerance, bool(remove_degenerate))
    removed = r.degenerate_faces if remove_degenerate else np.zeros(0, dtype=np.int32)
    attributes, dropped = _carry_attributes(
        mesh,
        vertex_source=r.source_vertex,
        faces_changed=len(removed) > 0,
        face_source=r.face_source,
        renumbered=int(r.n_merged) > 0 or len(removed) > 0,
    )
    new = _new_mesh(r.vertices, r.offsets, r.indices, on_nonmanifold, attributes)
    report = WeldReport(
        vertex_map=r.vertex_map,
        source_vertex=r.source_vertex,
        degenerate_faces=r.degenerate_faces,
        removed_faces=removed,
        face_map=r.face_source,
        tolerance=tolerance,
        n_vertices_before=len(points),
        n_vertices_after=len(r.source_vertex),
        n_merged=int(r.n_merged),
        n_degenerate=len(r.degenerate_faces),
        dropped_attributes=dropped,
    )
    return new, report


@mesh_arguments("mesh")
def remove_unreferenced_vertices(
    mesh: Mesh, *, on_nonmanifold: OnNonManifold = "split"
) -> Tuple[Mesh, UnreferencedReport]:
    """Drop the stored vertices no face refers to; the others keep their relative order."""
    points, offsets, indices = _stored(mesh)
    r = _core.repair.remove_unreferenced_vertices(points, offsets, indices)
    r = _checks.repair.remove_unreferenced_vertices(r, len(points), offsets, indices)
    removed = np.flatnonzero(r.vertex_map < 0).astype(np.int32)
    attributes, dropped = _carry_attributes(mesh, vertex_source=r.source_vertex, renumbered=len(removed) > 0)
    new = _new_mesh(r.vertices, r.offsets, r.indices, on_nonmanifold, attributes)
    return new, UnreferencedReport(
        removed_vertices=removed, vertex_map=r.vertex_map, n_removed=len(removed), dropped_attributes=dropped
    )


# ------------------------------------------------------------------------------ faces


@mesh_arguments("mesh")
def remove_degenerate_faces(
    mesh: Mesh, area_tolerance: float = 0.0, *, on_nonmanifold: OnNonManifold = "split"
) -> Tuple[Mesh, DegenerateFacesReport]:
    """Remove degenerate faces and repair faces with repeated consecutive corners.

    Consecutive repeats of a vertex index (cyclically) are collapsed first. A face then left
    with fewer than 3 distinct vertices, or whose area (half the norm of its Newell vector) is
    ``<= area_tolerance``, is removed; a face that had a repeat collapsed and survives is
    repaired (``[a, b, b, c] -> [a, b, c]``). Vertices are not touched (run
    :func:`remove_unreferenced_vertices` afterwards to drop those left unused)."""
    area_tolerance = float(area_tolerance)
    points, offsets, indices = _stored(mesh)
    r = _core.repair.remove_degenerate_faces(points, offsets, indices, area_tolerance)
    r = _checks.repair.remove_degenerate_faces(r, points, offsets, indices, area_tolerance)
    removed, repaired = r.removed_faces, r.repaired_faces
    changed = len(removed) > 0 or len(repaired) > 0
    attributes, dropped = _carry_attributes(
        mesh, faces_changed=changed, face_source=r.face_source, renumbered=len(removed) > 0
    )
    new = _new_mesh(points, r.offsets, r.indices, on_nonmanifold, attributes)
    return new, DegenerateFacesReport(
        removed_faces=removed,
        repaired_faces=repaired,
        face_map=r.face_source,
        area_tolerance=area_tolerance,
        n_removed=len(removed),
        n_repaired=len(repaired),
        dropped_attributes=dropped,
    )


@mesh_arguments("mesh")
def triangulate(
    mesh: Mesh, method: str = "ear", *, on_nonmanifold: OnNonManifold = "split"
) -> Tuple[Mesh, TriangulateReport]:
    """Split polygons into triangles; triangles pass through unchanged.

    ``method="fan"``: ``[v0, vj, vj+1]`` from each polygon's first corner. ``method="ear"``
    (default): ear clipping in the polygon's best-fit plane (Newell normal), correct for
    non-convex simple polygons, every triangle wound like its polygon. Among the ears it
    prefers those whose new diagonal is not already an edge of the mesh, which avoids
    creating edges with three faces where a fan would (beast, suzanne); for a convex polygon
    whose fan diagonals are all new it gives the fan."""
    if method not in ("ear", "fan"):
        raise ValueError(f"method must be 'ear' or 'fan', got {method!r}")
    points, offsets, indices = _stored(mesh)
    r = _checks.repair.triangulate(
        _core.repair.triangulate(points, offsets, indices, method), points, offsets, indices, method
    )
    changed = int(r.n_triangulated) > 0
    attributes, dropped = _carry_attributes(mesh, faces_changed=changed, face_source=r.face_source, renumbered=changed)
    new = _new_mesh(points, r.offsets, r.indices, on_nonmanifold, attributes)
    return new, TriangulateReport(
        face_map=r.face_source,
        fallback_faces=r.fallback_faces,
        method=method,
        n_triangles=len(r.face_source),
        n_triangulated=int(r.n_triangulated),
        dropped_attributes=dropped,
    )


# ------------------------------------------------------------------------------ all steps


@dataclass(frozen=True)
class CleanReport:
    """What :func:`clean` changed, step by step: the reports of :func:`weld_vertices`,
    :func:`remove_degenerate_faces`, :func:`remove_unreferenced_vertices` and
    :func:`orient_outward`, in that order."""

    weld: WeldReport
    degenerate: DegenerateFacesReport
    unreferenced: UnreferencedReport
    orient: OutwardReport

    def __str__(self) -> str:
        return "; ".join(str(r) for r in (self.weld, self.degenerate, self.unreferenced, self.orient))


@mesh_arguments("mesh")
def clean(
    mesh: MeshLike, weld_tolerance: float = 0.0, *, area_tolerance: float = 0.0, on_nonmanifold: OnNonManifold = "split"
) -> Tuple[Mesh, CleanReport]:
    """The everyday repair in one call: vertices within ``weld_tolerance`` (length units; 0
    merges equal positions) welded, faces of area ``<= area_tolerance`` or fewer than 3 distinct
    corners removed, vertices no face uses dropped, every component oriented consistently and
    closed ones outward. Returns the new mesh and a :class:`CleanReport`."""
    welded, weld = weld_vertices(mesh, weld_tolerance)
    kept, degenerate = remove_degenerate_faces(welded, area_tolerance)
    used, unreferenced = remove_unreferenced_vertices(kept)
    oriented, orient = orient_outward(used, on_nonmanifold=on_nonmanifold)
    return oriented, CleanReport(weld, degenerate, unreferenced, orient)
