"""The C++ rasterizers (z-buffer, scan-line, Warnock, painter's, A-buffer) and their buffers:
:func:`rasterize`, :class:`RasterBuffers`, :func:`unit_depth`, :func:`visibility_differences`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Optional, Tuple

import numpy as np

from .. import _checks, _core
from .camera import Camera
from .helpers import _check_vertices


def unit_depth(depth: Any) -> np.ndarray:
    """A depth buffer in the course text's convention: (H, W) float32 in [0, 1], 1 on the near
    (front) clipping plane, 0 on the far (back) one and where nothing was drawn, so that a
    larger depth is nearer (the text's "if z > depthbuffer(x, y)"). ``depth`` is shapekit's NDC
    depth buffer (-1 near, +1 far, ``inf`` empty), as in :class:`RenderResult` and
    :class:`RasterBuffers`; the map is ``(1 - z) / 2``, so it keeps the NDC's spacing (not linear
    in distance for a perspective camera: see :meth:`Camera.linear_depth`)."""
    z = np.asarray(depth, dtype=np.float64)
    return np.where(np.isfinite(z), (1.0 - z) * 0.5, 0.0).astype(np.float32)


# The counts of _core.render.Stats, in the order of RasterBuffers.stats: every algorithm's, the
# painter's, the A-buffer's.
_STATS = (
    "input_triangles",
    "clipped_away",
    "clipped_pieces",
    "culled",
    "degenerate",
    "rasterized",
    "tested_pairs",
    "reordered",
    "splits",
    "unresolved",
    "painted",
    "fragments",
    "max_fragments",
)


@dataclass
class RasterBuffers:
    """Raw z-buffer output: ``depth`` (H, W) float32 NDC (inf empty), ``face`` (H, W) int32
    (-1 empty), ``attributes`` (H, W, k) float32, ``coverage`` (H, W) int32 or None, ``stats``,
    ``rgba`` (H, W, 4) float32 from the A-buffer (else None)."""

    depth: np.ndarray
    face: np.ndarray
    attributes: np.ndarray
    coverage: Optional[np.ndarray]
    stats: Dict[str, int]
    rgba: Optional[np.ndarray] = None

    @classmethod
    def from_core(cls, out: _core.render.Buffers) -> "RasterBuffers":
        """The buffers of a core rasterization, its counts as the ``stats`` dict (the counts an
        algorithm does not keep left out)."""
        stats = {name: value for name in _STATS if (value := getattr(out.stats, name)) is not None}
        return cls(out.depth, out.face, out.attributes, out.coverage, stats, out.rgba)

    @property
    def unit_depth(self) -> np.ndarray:
        """The depth buffer in the course text's convention (0 back .. 1 front, larger wins, 0
        empty): see :func:`unit_depth`."""
        return unit_depth(self.depth)


def rasterize(
    camera: Camera,
    vertices: Any,
    triangles: Any,
    face_id: Any = None,
    attributes: Any = None,
    *,
    cull_backfaces: bool = True,
    depth_test: bool = True,
    count_coverage: bool = False,
    algorithm: str = "zbuffer",
    quads: Optional[Tuple[Any, Any, Any]] = None,
) -> RasterBuffers:
    """Rasterize (n, 3) world ``vertices`` / (m, 3) ``triangles`` through ``camera`` in C++.

    ``face_id`` (m,) labels each triangle in the face buffer (default: its index);
    ``attributes`` (n, k) per-vertex values interpolated perspective-correctly. With
    ``depth_test=False`` the z-buffer simply draws triangles in order.
    ``count_coverage`` also counts every triangle covering each pixel (fill-rule checks).
    ``algorithm`` picks the visible-surface algorithm: ``"zbuffer"``, ``"scanline"``,
    ``"warnock"``, ``"painter"`` (depth sort with splitting) or ``"abuffer"`` (then the first
    four attributes are r, g, b, opacity and ``rgba`` holds the (H, W, 4) float32 result).
    ``quads`` (A-buffer only) shades quad faces bilinearly: ``(face_quad, corners, rgba)`` with
    face_quad (F,) the row of each face id in corners (q, 4, 3) world corners in winding order and
    rgba (q, 4, 4) their colours and opacities, or -1 for faces shaded over their triangles;
    attributes 4..6 must then be the vertices' world x, y, z.

    Checked mode compares with the numpy reference z-buffer (``shapekit.reference.rendering``)
    when the image has at most 128 x 128 pixels and there are at most 5000 triangles (the limits
    ``rendering.pixels`` and ``rendering.triangles`` of :data:`shapekit.checked.LIMITS`): identical face buffers (other algorithms: face
    ids may differ only where depths tie within 1e-5, painter's also on at most 0.2% of the
    covered pixels along split lines), depth within 1e-6; the A-buffer's colours with
    ``reference.rendering.abuffer`` within 1e-5."""
    if algorithm not in _RASTER_ALGORITHMS:
        raise ValueError(f"algorithm must be one of {', '.join(_RASTER_ALGORITHMS)}, got {algorithm!r}")
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    _check_vertices(v)
    tris = np.ascontiguousarray(triangles, dtype=np.int32).reshape(-1, 3)
    fid = None if face_id is None else np.ascontiguousarray(face_id, dtype=np.int32)
    attr = None if attributes is None else np.ascontiguousarray(attributes, dtype=np.float32).reshape(len(v), -1)
    clip = np.ascontiguousarray(camera.to_clip(v))
    if quads is not None:
        if algorithm != "abuffer" or not depth_test or count_coverage:
            raise ValueError("quads shade bilinearly in the A-buffer only (algorithm='abuffer', depth_test=True)")
        quads = (
            np.ascontiguousarray(quads[0], dtype=np.int32),
            np.ascontiguousarray(quads[1], dtype=np.float64),
            np.ascontiguousarray(quads[2], dtype=np.float32),
        )
    if algorithm == "zbuffer" or not depth_test or count_coverage:
        out = _core.render.rasterize(
            clip, tris, fid, attr, camera.width, camera.height, cull_backfaces, depth_test, count_coverage
        )
    else:
        out = _core.render.visible_surface(
            algorithm, clip, tris, fid, attr, camera.width, camera.height, cull_backfaces, quads
        )
    result = RasterBuffers.from_core(out)
    return _checks.rendering.rasterize(
        result, algorithm, clip, tris, fid, attr, camera.width, camera.height, cull_backfaces, depth_test, quads
    )


_RASTER_ALGORITHMS = ("zbuffer", "scanline", "warnock", "painter", "abuffer")


# Algorithms that split polygons: the pieces' new edges are snapped anew, so a few pixels
# along split lines may show the surface behind (bounded in checked mode and the tests).
SPLIT_PIXEL_FRACTION = 0.002


TIE_DEPTH = 1e-5


def visibility_differences(
    face: np.ndarray,
    depth: np.ndarray,
    ref_face: np.ndarray,
    ref_depth: np.ndarray,
) -> Tuple[int, int]:
    """(ties, others): pixels whose face id differs from the reference z-buffer's, split into
    depth ties (|depth - reference depth| <= TIE_DEPTH, either surface is right) and the rest."""
    differ = face != ref_face
    both = differ & np.isfinite(depth) & np.isfinite(ref_depth)
    with np.errstate(invalid="ignore"):
        ties = both & (np.abs(depth.astype(np.float64) - ref_depth) <= TIE_DEPTH)
    return int(ties.sum()), int(differ.sum() - ties.sum())
