"""Primitive solids against their known counts, the sphere they approximate, and trimesh's."""

import math

import numpy as np
import pytest

from shapekit.primitives import icosphere


@pytest.mark.parametrize("level", [0, 1, 3])
def test_icosphere_counts_and_topology(level):
    mesh = icosphere(level, radius=2.0, center=(1, 2, 3))
    assert (mesh.n_faces, mesh.n_vertices) == (20 * 4**level, 10 * 4**level + 2)
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices - [1, 2, 3], axis=1), 2.0)
    report = mesh.topology()
    assert report.is_closed and report.genus == 0 and report.is_consistently_oriented
    assert 0 < report.signed_volume < 4 / 3 * math.pi * 8  # inscribed: outward and below the sphere's


def test_icosphere_converges_to_the_sphere_like_trimesh():
    trimesh = pytest.importorskip("trimesh")
    for level in (2, 4):
        ours, peer = icosphere(level).topology(), trimesh.creation.icosphere(subdivisions=level)
        assert math.isclose(ours.signed_volume, peer.volume, rel_tol=1e-9)
        assert math.isclose(ours.area, peer.area, rel_tol=1e-9)
    assert abs(icosphere(4).topology().signed_volume / (4 / 3 * math.pi) - 1) < 0.01


def test_icosphere_rejects_bad_arguments():
    with pytest.raises(ValueError, match="level must be at least 0"):
        icosphere(-1)
    with pytest.raises(ValueError, match="radius must be positive"):
        icosphere(1, radius=0)
