"""Mesh processing: decimation, levels of detail, smoothing, remeshing, hole filling, Hausdorff distance.

Every operation takes a :class:`~shapekit.Mesh` (the half-edge mesh as it stands, copies made by
a split included) and returns ``(new_mesh, report)``; each report carries the
:class:`HausdorffDistance` between input and result (``measure=False`` skips it). Decimation
(Garland-Heckbert quadrics: our own edge collapses with optimal placement by default, OpenMesh's
Decimater on request) and smoothing (Laplacian and Taubin,
uniform or cotangent weights) run in the C++ core with the GIL released; isotropic remeshing and
hole filling run CGAL's Polygon Mesh Processing in the ``shapekit._cgal`` module, which is
GPL-3.0-or-later and imported only when those two functions are called. Distances are in the
mesh's units of length. In checked mode (:func:`shapekit.checked`) smoothing and Hausdorff
distances are compared with :mod:`shapekit.reference.processing`, decimation's topology with
:mod:`shapekit.reference.topology`, and the quadric decimator's first collapses with the
brute-force quadric reference.
"""

from __future__ import annotations

# One module per operation, each importing only those before it in this order: common (report
# values measured on first read, triangle input, the CGAL module), distance, decimation, lod,
# smoothing, remeshing, holes.
from .decimation import DecimateReport, decimate, quadric_collapse_trace, quadric_trace_differences
from .distance import HausdorffDistance, hausdorff, sample_surface
from .holes import HoleFillReport, fill_holes
from .lod import LodChain, LodLevel, lod_chain, select_lod
from .remeshing import RemeshReport, remesh_isotropic
from .smoothing import SmoothReport, smooth_laplacian, smooth_taubin

__all__ = [
    "DecimateReport",
    "HausdorffDistance",
    "HoleFillReport",
    "LodChain",
    "LodLevel",
    "RemeshReport",
    "SmoothReport",
    "decimate",
    "fill_holes",
    "hausdorff",
    "lod_chain",
    "quadric_collapse_trace",
    "quadric_trace_differences",
    "remesh_isotropic",
    "sample_surface",
    "select_lod",
    "smooth_laplacian",
    "smooth_taubin",
]
