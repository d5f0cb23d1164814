"""Interactive views: meshes and point clouds drawn by WebGL 2 in one self-contained HTML page.

:func:`view` returns a :class:`Viewer`; in a Jupyter notebook it displays as an interactive
panel (drag to turn, shift-drag or right-drag to pan, the wheel to zoom, a double click to
reset), and :meth:`Viewer.save` writes the page as a file that any browser opens offline: the
geometry, the script and the styles are all inside it, nothing is loaded from anywhere else.

The geometry travels as float32 positions in a frame centred on the scene's bounding box and
scaled to unit size (the page shows the true extents), normals as signed bytes and triangles
as 32-bit indices: about 24 bytes of page per triangle of a closed mesh.
"""

from __future__ import annotations

import base64
import html as html_text
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._faces import fan_triangles
from ._files import write_bytes
from .mesh import Mesh, as_mesh
from .pointcloud import PointCloud
from .rendering import corner_normals
from .volume import Volume

__all__ = ["Viewer", "view", "PALETTE"]

# Colours given to the items of one view in turn (linear RGB in [0, 1]).
PALETTE: Tuple[Tuple[float, float, float], ...] = (
    (0.80, 0.80, 0.80),
    (0.90, 0.55, 0.35),
    (0.40, 0.65, 0.90),
    (0.55, 0.80, 0.45),
    (0.85, 0.75, 0.35),
    (0.70, 0.50, 0.85),
)


@dataclass(frozen=True)
class Viewer:
    """A self-contained interactive page (``html``) of ``width`` x ``height`` CSS pixels."""

    html: str
    width: int
    height: int

    def _repr_html_(self) -> str:
        # An iframe keeps the page's script and styles apart from the notebook's.
        # (In a div: IPython warns about HTML that starts with an iframe.)
        return (
            f'<div><iframe srcdoc="{html_text.escape(self.html, quote=True)}" width="{self.width + 4}" '
            f'height="{self.height + 4}" style="border:none" title="shapekit viewer"></iframe></div>'
        )

    def save(self, path: Union[str, Path]) -> None:
        """Write the page to ``path`` (UTF-8); the file is replaced only once it is complete."""
        write_bytes(path, self.html.encode("utf-8"))


def view(
    *items: Any,
    colors: Optional[Sequence[Any]] = None,
    feature_angle: float = 30.0,
    point_size: float = 3.0,
    width: int = 720,
    height: int = 480,
    title: Optional[str] = None,
) -> Viewer:
    """An interactive WebGL view of ``items``: meshes (a Mesh or ``(vertices, faces)``), point
    clouds (a PointCloud, or an (n, 3) array of points) and volumes (drawn as their surface,
    ``Volume.to_mesh()``). ``colors``: one RGB colour in [0, 1] per item (default
    :data:`PALETTE` in turn; a point cloud with colours of its own keeps them). Mesh normals
    are split at edges sharper than ``feature_angle`` degrees (as
    :func:`shapekit.rendering.corner_normals`), so hard edges stay hard; polygons are fanned into
    triangles. ``point_size`` is in CSS pixels, ``width`` x ``height`` the panel's size.
    ValueError for an empty view or an item without geometry, TypeError naming an item it
    cannot draw."""
    if not items:
        raise ValueError("view: nothing to draw; pass meshes, point clouds or volumes")
    if colors is not None and len(colors) != len(items):
        raise ValueError(f"view: {len(colors)} colours for {len(items)} items")
    for name, value in (("width", width), ("height", height)):
        if not (isinstance(value, (int, np.integer)) and 16 <= value <= 8192):
            raise ValueError(f"view: {name} must be an int in [16, 8192] pixels, got {value!r}")
    if not (np.isfinite(point_size) and point_size > 0):
        raise ValueError(f"view: point_size must be a positive number of pixels, got {point_size!r}")
    geometry = [_geometry(item, i, feature_angle) for i, item in enumerate(items)]
    lower = np.min([g["lower"] for g in geometry], axis=0)
    upper = np.max([g["upper"] for g in geometry], axis=0)
    center, size = (lower + upper) / 2, float(np.max(upper - lower))
    scale = 1.0 / size if size > 0 else 1.0
    entries: List[Dict[str, Any]] = []
    payload = {
        "extents": [float(x) for x in upper - lower],
        "center": [float(x) for x in center],
        "pointSize": float(point_size),
        "items": entries,
    }
    for i, g in enumerate(geometry):
        color = np.asarray(colors[i] if colors is not None else PALETTE[i % len(PALETTE)], dtype=float).reshape(-1)
        if color.shape != (3,) or not (np.all(color >= 0) and np.all(color <= 1)):
            raise ValueError(f"view: colour of item {i} must be 3 numbers in [0, 1], got {colors[i]!r}")  # type: ignore[index]
        entry: Dict[str, Any] = {
            "kind": g["kind"],
            "color": [float(c) for c in color],
            "positions": _base64(((g["positions"] - center) * scale).astype("<f4")),
        }
        for key in ("normals", "indices", "colors"):
            if g.get(key) is not None:
                entry[key] = _base64(g[key])
        entries.append(entry)
    counts = ", ".join(g["summary"] for g in geometry)
    return Viewer(_page(payload, title or counts, counts, int(width), int(height)), int(width), int(height))


def _base64(array: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")


def _signed_bytes(unit: np.ndarray) -> np.ndarray:
    """Unit vectors as signed bytes (x 127), the form WebGL reads as normalized attributes."""
    signed: np.ndarray = np.clip(np.rint(np.asarray(unit, dtype=float) * 127), -127, 127).astype(np.int8)
    return signed


def _geometry(item: Any, index: int, feature_angle: float) -> Dict[str, Any]:
    """The arrays the page draws for one item, in world coordinates."""
    if isinstance(item, Volume):
        item = item.to_mesh()
    if isinstance(item, PointCloud) or (isinstance(item, np.ndarray) and item.ndim == 2 and item.shape[1:] == (3,)):
        cloud = item if isinstance(item, PointCloud) else PointCloud(item)
        points = np.asarray(cloud.points, dtype=np.float64)
        if not len(points):
            raise ValueError(f"view: item {index} is a point cloud without points")
        colors = cloud.colors
        return {
            "kind": "points",
            "positions": points,
            "lower": points.min(axis=0),
            "upper": points.max(axis=0),
            "normals": None if cloud.normals is None else _signed_bytes(cloud.normals),
            "colors": None if colors is None else np.ascontiguousarray(colors[:, :3], dtype=np.uint8),
            "summary": f"{len(points):,} points",
        }
    try:
        mesh = item if isinstance(item, Mesh) else as_mesh(item)
    except (TypeError, ValueError) as error:
        raise TypeError(
            f"view: item {index} ({type(item).__name__}) is not a mesh, point cloud or volume: {error}"
        ) from None
    if mesh.n_faces == 0:
        raise ValueError(f"view: item {index} is a mesh without faces")
    return _mesh_arrays(mesh, feature_angle)


def _mesh_arrays(mesh: Any, feature_angle: float) -> Dict[str, Any]:
    """Triangles over vertices split where corner normals differ: each (vertex, normal) pair
    becomes one vertex of the page, so a smooth surface keeps its vertex count and a box gets
    three vertices per corner."""
    offsets = np.asarray(mesh.face_offsets, dtype=np.int64)
    indices = np.asarray(mesh.face_indices, dtype=np.int64)
    normals = _signed_bytes(corner_normals(mesh, feature_angle))
    corner_triangles, _ = fan_triangles(offsets, np.arange(len(indices)))
    keys = np.concatenate([indices[:, None], normals.astype(np.int64)], axis=1)
    unique, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    points = np.asarray(mesh.vertices, dtype=np.float64)
    used = points[indices]
    return {
        "kind": "mesh",
        "positions": points[unique[:, 0]],
        "normals": normals[first],
        "indices": inverse.reshape(-1)[corner_triangles].astype("<u4"),
        "lower": used.min(axis=0),
        "upper": used.max(axis=0),
        "summary": f"{mesh.n_vertices:,} vertices, {mesh.n_faces:,} faces",
    }


def decode(page: str) -> Dict[str, Any]:
    """The data a page of :func:`view` carries, decoded: ``extents`` and ``center`` (world
    units), and per item its ``kind``, ``color``, world ``positions`` (k, 3) float64 and, where
    present, unit ``normals`` (k, 3), ``triangles`` (t, 3) int64 and ``colors`` (k, 3) uint8."""
    start = page.index('<script type="application/json" id="shapekit-data">') + len(
        '<script type="application/json" id="shapekit-data">'
    )
    payload = json.loads(page[start : page.index("</script>", start)])
    center, size = np.array(payload["center"]), float(np.max(payload["extents"]))
    scale = size if size > 0 else 1.0
    items: List[Dict[str, Any]] = []
    for entry in payload["items"]:
        data = {
            key: base64.b64decode(entry[key]) for key in ("positions", "normals", "indices", "colors") if key in entry
        }
        item: Dict[str, Any] = {
            "kind": entry["kind"],
            "color": entry["color"],
            "positions": np.frombuffer(data["positions"], "<f4").reshape(-1, 3) * scale + center,
        }
        if "normals" in data:
            item["normals"] = np.frombuffer(data["normals"], np.int8).reshape(-1, 3) / 127.0
        if "indices" in data:
            item["triangles"] = np.frombuffer(data["indices"], "<u4").reshape(-1, 3).astype(np.int64)
        if "colors" in data:
            item["colors"] = np.frombuffer(data["colors"], np.uint8).reshape(-1, 3)
        items.append(item)
    return {"extents": payload["extents"], "center": payload["center"], "items": items}


def _page(payload: Dict[str, Any], title: str, counts: str, width: int, height: int) -> str:
    # "</" cannot appear inside a script element; JSON allows it escaped.
    data = json.dumps(payload, separators=(",", ":")).replace("</", "<\\/")
    script = (Path(__file__).parent / "_viewer.js").read_text(encoding="utf-8")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html_text.escape(title)}</title>
<style>
html, body {{ margin: 0; background: #fff; font: 12px system-ui, sans-serif; color: #333; }}
#shapekit-view {{ position: relative; width: {width}px; height: {height}px; }}
#shapekit-view canvas {{ width: {width}px; height: {height}px; display: block; touch-action: none; cursor: grab; }}
#shapekit-view .label {{ position: absolute; left: 8px; bottom: 6px; pointer-events: none; opacity: 0.8; }}
</style></head><body>
<div id="shapekit-view"><canvas width="{width}" height="{height}"></canvas>
<div class="label">{html_text.escape(counts)} · <span class="extents"></span><br>
drag: turn · shift-drag: pan · wheel: zoom · double-click: reset</div></div>
<script type="application/json" id="shapekit-data">{data}</script>
<script>
{script}
</script></body></html>
"""
