"""Checks of :mod:`shapekit.pointcloud` against :mod:`shapekit.reference.pointcloud`: neighbours
by brute force, normals by the reference's PCA and jet fits and its spanning-tree walk, and the
screened Poisson implicit function of a dense numpy solve at depth at most 4."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, Mapping, Tuple

import numpy as np

from .. import _core
from ..checked import array_differences, verify, within
from ..reference import pointcloud as _reference

if TYPE_CHECKING:
    from ..mesh import Csr


def knn(
    result: Tuple[np.ndarray, np.ndarray], points: np.ndarray, queries: np.ndarray, k: int
) -> Tuple[np.ndarray, np.ndarray]:
    """The k nearest distances against every query measured to every point."""
    return verify(
        "PointCloud.knn",
        result,
        lambda: _reference.knn(points, queries, k),
        lambda got, ref: array_differences("distances", got[1], ref[1], rtol=1e-9, atol=1e-12),
        "pointcloud.pairs",
        len(points) * len(queries),
    )


def radius_neighbors(result: Csr, points: np.ndarray, queries: np.ndarray, radius: float) -> Csr:
    """Each query's neighbour set against every point within ``radius`` by brute force."""
    return verify(
        "PointCloud.radius_neighbors",
        result,
        lambda: _reference.radius_neighbors(points, queries, radius),
        lambda got, ref: _reference.neighbor_set_differences([got.row(i) for i in range(len(queries))], ref),
        "pointcloud.pairs",
        len(points) * len(queries),
    )


def pca_normals(normals: np.ndarray, points: np.ndarray, k: int) -> np.ndarray:
    """PCA normals against the reference's, up to sign."""
    return verify(
        "PointCloud.estimate_normals(pca)",
        normals,
        lambda: _reference.pca_normals(points, k),
        _reference.normal_differences,
        "pointcloud.points",
        len(points),
    )


def jet_normals(normals: np.ndarray, points: np.ndarray, k: int, degree: int) -> np.ndarray:
    """Jet-fit normals against the reference's, up to sign."""
    return verify(
        "PointCloud.estimate_normals(jet)",
        normals,
        lambda: _reference.jet_normals(points, k, degree),
        _reference.normal_differences,
        "pointcloud.points",
        len(points),
    )


def oriented_normals(normals: np.ndarray, cloud: Any, k: int, method: str, degree: int) -> np.ndarray:
    """Normals estimated and oriented from one k-NN search against the estimate and the
    orientation called in turn (each checked against the reference in its own call)."""
    return verify(
        f"PointCloud.estimate_normals({method}, orient=True)",
        normals,
        lambda: cloud.estimate_normals(k, method, degree).orient_normals(k).normals,
        _reference.orientation_differences,
        "pointcloud.points",
        len(cloud),
    )


def orient_normals(normals: np.ndarray, points: np.ndarray, unoriented: np.ndarray, k: int) -> np.ndarray:
    """The spanning-tree orientation against the reference's walk."""
    return verify(
        "PointCloud.orient_normals",
        normals,
        lambda: _reference.orient_normals_mst(points, unoriented, k),
        _reference.orientation_differences,
        "pointcloud.points",
        len(points),
    )


def screened_poisson(result: Any, cloud: Any, settings: Mapping[str, Any]) -> Any:
    """The screened Poisson solve's implicit function (``cloud`` a PointCloud with normals),
    recomputed in C++ at depth at most 4, against the reference's dense numpy solve at that
    depth."""
    if within("reconstruct(poisson, screened)", "pointcloud.points", len(cloud)):
        coarse: Dict[str, Any] = dict(settings, depth=min(settings["depth"], 4))
        verify(
            "reconstruct(poisson, screened)",
            _core.pointcloud.screened_poisson_implicit(cloud.points, cloud.normals, **coarse),
            lambda: _reference.screened_poisson_implicit(
                cloud.points,
                cloud.normals,
                coarse["depth"],
                coarse["screening"],
                coarse["scale"],
                bool(coarse["density_weights"]),
                smoothing=coarse["smoothing"],
            ),
            _reference.implicit_differences,
        )
    return result
