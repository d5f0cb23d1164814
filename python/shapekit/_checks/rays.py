"""Checks of :mod:`shapekit.rays` against :mod:`shapekit.reference.rays`: the scene's shapes in
world space, its rays with their defaults, and the comparisons, which excuse rays the reference
finds within rounding of a triangle edge and points on a surface."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, List

import numpy as np

from ..checked import array_differences, is_checked, verify, within
from ..reference import rays as _reference

if TYPE_CHECKING:
    from ..rays import AllHits, ClosestPoints, RayHits, RayScene

_LIMIT = "rays.pairs"


def reference_shapes(scene: RayScene) -> List[Dict[str, Any]]:
    """The scene's shapes as the reference takes them: meshes as world-space vertex and CSR face
    arrays, quadrics as the dictionaries the scene keeps."""
    return [
        s
        if isinstance(s, dict)
        else {"kind": "mesh", "vertices": s.world_vertices(), "offsets": s.offsets, "indices": s.indices}
        for s in scene._shapes
    ]


def _size(scene: RayScene, n: int) -> int:
    """Rays (or points) times triangles: what a brute-force reference call costs."""
    triangles = sum(1 if isinstance(s, dict) else len(s.indices) - 2 * (len(s.offsets) - 1) for s in scene._shapes)
    return n * max(triangles, 1)


def _scale(scene: RayScene) -> float:
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for s in reference_shapes(scene):
        pts = s["vertices"] if s["kind"] == "mesh" else np.stack([s["lo"], s["hi"]])
        if len(pts):
            lo, hi = np.minimum(lo, pts.min(0)), np.maximum(hi, pts.max(0))
    return float(np.linalg.norm(hi - lo)) if np.all(np.isfinite(lo)) else 1.0


def _first_hits(scene: RayScene, origins: Any, directions: Any, tnear: Any, tfar: Any) -> Dict[str, np.ndarray]:
    return _reference.intersect(reference_shapes(scene), origins, directions, tnear, tfar)


def _selected(scene: RayScene, shape: int) -> List[Dict[str, Any]]:
    shapes = reference_shapes(scene)
    return shapes if shape < 0 else [shapes[shape]]


def _hit_differences(got: RayHits, ref: Dict[str, np.ndarray]) -> List[str]:
    out = []
    ok = ~ref["near_edge"]
    hit_ref = np.isfinite(ref["t"])
    bad = np.flatnonzero(ok & (got.hit != hit_ref))
    out += [f"ray {i}: hit {bool(got.hit[i])} != reference {bool(hit_ref[i])}" for i in bad[:10]]
    both = ok & got.hit & hit_ref
    unique = both & ~ref["tied"]  # on coincident faces any of them is the first hit
    if got.mesh_id is not None:
        bad = np.flatnonzero(unique & (got.mesh_id != ref["mesh_id"]))
        out += [f"ray {i}: mesh {got.mesh_id[i]} != reference {ref['mesh_id'][i]}" for i in bad[:10]]
    if got.face_id is not None:
        bad = np.flatnonzero(unique & (got.face_id != ref["face_id"]))
        out += [f"ray {i}: face {got.face_id[i]} != reference {ref['face_id'][i]}" for i in bad[:10]]
    tol = 1e-4 * np.maximum(1.0, np.abs(ref["t"]))
    with np.errstate(invalid="ignore"):
        bad = np.flatnonzero(both & ~(np.abs(got.t - ref["t"]) <= tol))
    out += [f"ray {i}: t {got.t[i]} != reference {ref['t'][i]}" for i in bad[:10]]
    return out


def _mask_differences(name: str, got: np.ndarray, ref: np.ndarray, near_edge: np.ndarray) -> List[str]:
    bad = np.flatnonzero(~near_edge & (np.asarray(got) != ref))
    return [f"{name}[{i}]: {bool(got[i])} != reference {bool(ref[i])}" for i in bad[:10]]


def _count_differences(got: np.ndarray, ref: np.ndarray, near_edge: np.ndarray) -> List[str]:
    bad = np.flatnonzero(~near_edge & (got != ref))
    return [f"ray {i}: {got[i]} hits != reference {ref[i]}" for i in bad[:10]]


def _contains_differences(got: np.ndarray, ref: np.ndarray, pts: np.ndarray, scene: RayScene) -> List[str]:
    bad = np.flatnonzero(got != ref)
    if not len(bad):
        return []
    # Points on (or within float32 rounding of) the surface may go either way.
    near = _reference.closest_point(reference_shapes(scene), pts[bad])["distance"] <= 1e-5 * _scale(scene)
    return [f"point {i}: inside {bool(got[i])} != reference {bool(ref[i])}" for i in bad[~near][:10]]


def _closest_differences(got: ClosestPoints, ref: Dict[str, np.ndarray], scale: float) -> List[str]:
    bad = np.flatnonzero(~np.isclose(got.distance, ref["distance"], rtol=1e-9, atol=1e-9 * scale, equal_nan=True))
    return [f"point {i}: distance {got.distance[i]} != reference {ref['distance'][i]}" for i in bad[:10]]


def intersect(hits: RayHits, scene: RayScene, origins: Any, directions: Any, tnear: Any, tfar: Any) -> RayHits:
    """:meth:`RayScene.intersect`'s first hits against the reference's, rays near an edge excused."""
    return verify(
        "RayScene.intersect",
        hits,
        lambda: _first_hits(scene, origins, directions, tnear, tfar),
        _hit_differences,
        _LIMIT,
        is_checked() and _size(scene, len(hits)),
    )


def occluded(result: np.ndarray, scene: RayScene, origins: Any, directions: Any, tnear: Any, tfar: Any) -> np.ndarray:
    """:meth:`RayScene.occluded` against the reference's first hits."""
    return verify(
        "RayScene.occluded",
        result,
        lambda: _first_hits(scene, origins, directions, tnear, tfar),
        lambda got, ref: _mask_differences("occluded", got, np.isfinite(ref["t"]), ref["near_edge"]),
        _LIMIT,
        is_checked() and _size(scene, len(result)),
    )


def all_hits(result: AllHits, scene: RayScene, origins: Any, directions: Any, tnear: Any, tfar: Any) -> AllHits:
    """:meth:`RayScene.all_hits`' hit counts against the reference's."""
    return verify(
        "RayScene.all_hits",
        result,
        lambda: _reference.all_hit_counts(reference_shapes(scene), origins, directions, tnear, tfar),
        lambda got, ref: _count_differences(got.counts, ref["counts"], ref["near_edge"]),
        _LIMIT,
        is_checked() and _size(scene, len(result.counts)),
    )


def contains(result: np.ndarray, scene: RayScene, pts: np.ndarray, shape: int, n_dirs: int, method: str) -> np.ndarray:
    """:meth:`RayScene.contains` (of shape ``shape``, or of all when -1) against the reference,
    points on a surface excused."""
    cost = len(pts) * (n_dirs if method != "winding" else 1)
    return verify(
        "RayScene.contains",
        result,
        lambda: _reference.contains(_selected(scene, shape), pts, n_dirs, method),
        lambda got, ref: _contains_differences(got, ref, pts, scene),
        _LIMIT,
        is_checked() and _size(scene, cost),
    )


def winding_number(result: np.ndarray, scene: RayScene, pts: np.ndarray, shape: int) -> np.ndarray:
    """:meth:`RayScene.winding_number` against the reference's solid angles."""
    return verify(
        "RayScene.winding_number",
        result,
        lambda: _reference.winding_number(_selected(scene, shape), pts),
        lambda got, ref: array_differences("winding number", got, ref, rtol=1e-9, atol=1e-9),
        _LIMIT,
        is_checked() and _size(scene, len(pts)),
    )


def closest_point(result: ClosestPoints, scene: RayScene, pts: np.ndarray) -> ClosestPoints:
    """:meth:`RayScene.closest_point`'s distances against the reference's; with general quadrics
    (sampled by the reference) also within the quadric limit."""
    quadrics = any(isinstance(s, dict) and s.get("sphere") is None for s in scene._shapes)
    if quadrics and not within("RayScene.closest_point", "rays.quadric_points", len(pts)):
        return result
    return verify(
        "RayScene.closest_point",
        result,
        lambda: _reference.closest_point(reference_shapes(scene), pts),
        lambda got, ref: _closest_differences(got, ref, _scale(scene)),
        _LIMIT,
        is_checked() and _size(scene, len(pts)),
    )
