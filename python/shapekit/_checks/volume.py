"""Checks of :mod:`shapekit.volume` against :mod:`shapekit.reference.volume`: dense copies of the
grid for sampling and marching cubes, and a few hundred voxels picked from a fixed seed for the
mesh conversions, measured by brute force (winding numbers, closest points, clipping)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, List, Tuple

import numpy as np

from ..checked import array_differences, is_checked, verify, within
from ..reference import volume as _reference

if TYPE_CHECKING:
    from ..volume import Volume

_VOXELS = 500  # voxels a mesh conversion's check measures
Triangles = Tuple[np.ndarray, np.ndarray]


def _n_triangles(offsets: np.ndarray) -> int:
    return int(np.sum(np.diff(offsets) - 2))


def _same_triangles(result: Triangles, expected: Triangles) -> List[str]:
    """Differences between two triangle meshes as oriented triangles of coordinates."""
    (p, t), (q, u) = result, expected
    if len(t) != len(u) or len(p) != len(q):
        return [f"{len(p)} vertices and {len(t)} triangles, reference {len(q)} and {len(u)}"]
    a, b = _reference.canonical_triangles(p, t, 5), _reference.canonical_triangles(q, u, 5)
    bad = np.argwhere(np.any(np.abs(a - b) > 2e-5, axis=1)).reshape(-1)
    return [f"triangle {a[i].reshape(3, 3).tolist()} vs reference {b[i].reshape(3, 3).tolist()}" for i in bad[:10]]


def sample(result: np.ndarray, volume: Volume, pts: np.ndarray) -> np.ndarray:
    """:meth:`Volume.sample` against trilinear interpolation of the dense grid."""

    def reference() -> np.ndarray:
        dense, origin = volume.to_dense(padding=1)
        return _reference.trilinear(dense, origin, volume.voxel_size, pts, volume.background)

    return verify(
        "Volume.sample",
        result,
        reference,
        lambda a, b: array_differences("sample", a, b, rtol=1e-5, atol=1e-5 * max(1.0, abs(volume.background))),
        "volume.dense_bytes",
        is_checked() and volume._grid.dense_bytes,
    )


def volume_marching_cubes(result: Triangles, volume: Volume, iso: float) -> Triangles:
    """:meth:`Volume.marching_cubes` against marching cubes of the dense grid (bool and uint8
    volumes as float, wound out of the occupied voxels)."""

    def reference() -> Triangles:
        dense, origin = (volume if volume.dtype == "float" else volume.astype("float")).to_dense(padding=8)
        p, t = _reference.marching_cubes(dense, iso, volume.voxel_size, origin)
        return p, (t if volume.dtype == "float" else t[:, ::-1])

    return verify(
        "Volume.marching_cubes",
        result,
        reference,
        _same_triangles,
        "volume.samples",
        is_checked() and volume._grid.dense_bytes / 4,
    )


def marching_cubes(
    result: Triangles, values: np.ndarray, iso: float, voxel_size: float, origin: Tuple[float, float, float]
) -> Triangles:
    """:func:`shapekit.volume.marching_cubes` of a dense float32 array against the reference's."""
    return verify(
        "marching_cubes",
        result,
        lambda: _reference.marching_cubes(values, iso, voxel_size, origin),
        _same_triangles,
        "volume.samples",
        values.size,
    )


def mesh_to_occupancy(volume: Volume, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray) -> Volume:
    """Occupancy of voxels around the mesh's box against the winding number at their centres
    (centres within rounding of the surface excused)."""
    if not within("mesh_to_occupancy", "volume.triangles", _n_triangles(offsets)) or volume.index_bbox is None:
        return volume
    b = volume.index_bbox
    ijk = np.random.default_rng(0).integers(b[0] - 2, b[1] + 3, size=(_VOXELS, 3))
    got = volume.values_at(ijk) != 0
    centres = volume.index_to_world(ijk)

    def differences(result: Volume, expected: Tuple[np.ndarray, np.ndarray]) -> List[str]:
        inside, distance = expected
        # The band is exact, but the interior mask thresholds its float32 values: centres within
        # float rounding of the surface may go either way.
        return [
            f"voxel {tuple(ijk[n])}: occupied {got[n]}, winding number says {inside[n]}"
            for n in range(len(ijk))
            if got[n] != inside[n] and distance[n] > 1e-4 * volume.voxel_size
        ]

    return verify(
        "mesh_to_occupancy",
        volume,
        lambda: (
            _reference.winding_number(centres, points, (offsets, indices)) > 0.5,
            _reference.point_triangle_distance(centres, points, (offsets, indices)),
        ),
        differences,
    )


def mesh_to_surface_voxels(
    ijk: np.ndarray,
    points: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    voxel_size: float,
    origin: Tuple[float, float, float],
) -> np.ndarray:
    """Surface voxels against the reference's clipping of every triangle."""
    return verify(
        "mesh_to_surface_voxels",
        ijk,
        lambda: _reference.surface_voxels(points, (offsets, indices), voxel_size, origin),
        lambda a, b: (
            []
            if a.shape == b.shape and np.array_equal(a, b)
            else [
                f"{len(a)} voxels, the clipping reference {len(b)}; "
                f"{len(set(map(tuple, a.tolist())) ^ set(map(tuple, b.tolist())))} differ"
            ]
        ),
        "volume.surface_triangles",
        is_checked() and _n_triangles(offsets),
    )


def mesh_to_coverage(
    volume: Volume, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray, supersample: int
) -> Volume:
    """Coverage of 100 partial voxels against the fraction of their sub-points inside by
    winding number, as a bound on the error's distribution."""
    if not within("mesh_to_coverage", "volume.triangles", _n_triangles(offsets)) or volume.active_voxel_count == 0:
        return volume
    ijk, values = volume.active_voxels()
    partial = np.flatnonzero(values < 255)
    pick = partial[np.random.default_rng(0).choice(len(partial), min(100, len(partial)), replace=False)]
    s = supersample
    offsets_sub = (np.arange(s) + 0.5) / s - 0.5
    sub = np.stack(np.meshgrid(offsets_sub, offsets_sub, offsets_sub, indexing="ij"), -1).reshape(-1, 3)
    samples = (volume.index_to_world(ijk[pick])[:, None, :] + volume.voxel_size * sub[None]).reshape(-1, 3)

    def differences(result: Volume, expected: np.ndarray) -> List[str]:
        error = np.abs(values[pick] / 255.0 - expected)
        # The C++ side interpolates the signed distance between voxel centres, so at creases and
        # thin parts some sub-points fall on the other side (bunny at 40 voxels: median error
        # 0.03, 90th percentile 0.10, worst 0.39 of a voxel): the check bounds the distribution.
        if np.median(error) <= 0.08 and np.mean(error > 0.25) <= 0.1:
            return []
        worst = np.argsort(error)[::-1][:5]
        return [f"median coverage error {np.median(error):.3f}, {np.mean(error > 0.25):.0%} above 0.25"] + [
            f"voxel {tuple(ijk[pick[n]])}: coverage {values[pick[n]] / 255:.3f}, brute-force sub-points "
            f"{expected[n]:.3f}"
            for n in worst
        ]

    return verify(
        "mesh_to_coverage",
        volume,
        lambda: np.mean(
            (_reference.winding_number(samples, points, (offsets, indices)) > 0.5).reshape(len(pick), -1), axis=1
        ),
        differences,
    )


def mesh_to_level_set(volume: Volume, points: np.ndarray, offsets: np.ndarray, indices: np.ndarray) -> Volume:
    """Band voxels' values against the brute-force signed distance, within half a voxel diagonal."""
    if not within("mesh_to_level_set", "volume.triangles", _n_triangles(offsets)):
        return volume
    ijk, values = volume.active_voxels()
    pick = np.random.default_rng(0).choice(len(ijk), size=min(_VOXELS, len(ijk)), replace=False)
    tolerance = 0.5 * math.sqrt(3) * volume.voxel_size  # half a voxel diagonal

    def differences(result: Volume, expected: np.ndarray) -> List[str]:
        got = values[pick]
        return [
            f"voxel {tuple(ijk[i])}: level set {got[n]:.6g}, brute force {expected[n]:.6g}"
            for n, i in enumerate(pick)
            if abs(got[n] - expected[n]) > tolerance
            or (abs(expected[n]) > tolerance and np.sign(got[n]) != np.sign(expected[n]))
        ]

    return verify(
        "mesh_to_level_set",
        volume,
        lambda: _reference.signed_distance(volume.index_to_world(ijk[pick]), points, (offsets, indices)),
        differences,
    )


def mesh_to_dense_sdf(
    result: Tuple[np.ndarray, np.ndarray],
    points: np.ndarray,
    offsets: np.ndarray,
    indices: np.ndarray,
    voxel_size: float,
    lo: np.ndarray,
) -> Tuple[np.ndarray, np.ndarray]:
    """The dense signed distance at voxels picked from a fixed seed against brute force."""
    array, origin = result
    if not within("mesh_to_dense_sdf", "volume.triangles", _n_triangles(offsets)):
        return result
    pick = np.random.default_rng(0).integers(0, array.shape, size=(min(_VOXELS, array.size), 3))
    tolerance = 1e-5 * max(1.0, float(np.abs(points).max()))

    def differences(result: Tuple[np.ndarray, np.ndarray], expected: np.ndarray) -> List[str]:
        got = result[0][tuple(pick.T)]
        return [
            f"voxel {tuple(lo + pick[n])}: dense SDF {got[n]:.7g}, brute force {expected[n]:.7g}"
            for n in range(len(pick))
            if abs(got[n] - expected[n]) > tolerance
        ]

    return verify(
        "mesh_to_dense_sdf",
        result,
        lambda: _reference.signed_distance(origin + voxel_size * pick, points, (offsets, indices)),
        differences,
    )
