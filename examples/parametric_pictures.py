"""Writes the documentation's pictures of shapekit.curves and shapekit.surfaces to docs/images/:
curves.png (a degree-5 Bezier curve and the cubic B-spline on the same control polygon, a
Catmull-Rom spline through its points, the interpolating cubic and an exact NURBS circle, drawn
as tubes) and teapot.png (the Utah teapot's 32 Bezier patches tessellated to a 2e-3 chordal
error). Run from the checkout's root: python examples/parametric_pictures.py"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, List, Sequence, Tuple

import numpy as np

import shapekit
from shapekit import curves, surfaces
from shapekit.primitives import icosphere

OUT = Path(__file__).resolve().parents[1] / "docs" / "images"
# Vertices (n, 3), faces and per-vertex colours (n, 3) of one piece of a picture.
Part = Tuple[np.ndarray, Any, np.ndarray]


def tube(points: np.ndarray, radius: float, color: Sequence[float], sides: int = 10) -> Part:
    """A tube around a polyline in the z = 0 plane: rings in the plane of the in-plane normal
    and z (vertices, quads, colours)."""
    t = np.gradient(points, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    n = np.stack([-t[:, 1], t[:, 0], np.zeros(len(t))], 1)
    z = np.array([0.0, 0.0, 1.0])
    a = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    ring = points[:, None] + radius * (np.cos(a)[None, :, None] * n[:, None] + np.sin(a)[None, :, None] * z)
    i, j = np.meshgrid(np.arange(len(points) - 1), np.arange(sides), indexing="ij")
    a0 = i * sides + j
    a1 = i * sides + (j + 1) % sides
    quads = np.stack([a0, a1, a1 + sides, a0 + sides], -1).reshape(-1, 4)
    vertices = ring.reshape(-1, 3)
    return vertices, quads, np.tile(color, (len(vertices), 1))


def balls(points: np.ndarray, radius: float, color: Sequence[float]) -> List[Part]:
    parts: List[Part] = []
    for p in points:
        s = icosphere(1, radius, center=(p[0], p[1], 0.0))
        parts.append((np.asarray(s.vertices), s.faces, np.tile(color, (s.n_vertices, 1))))
    return parts


def combine(parts: List[Part]) -> shapekit.Mesh:
    vertices: List[np.ndarray] = []
    faces: List[np.ndarray] = []
    colors: List[np.ndarray] = []
    base = 0
    for v, f, c in parts:
        vertices.append(v)
        faces.append(np.asarray(f) + base)
        colors.append(c)
        base += len(v)
    rows = [row for block in faces for row in block.tolist()]
    return shapekit.Mesh(np.concatenate(vertices), rows, attributes={"vertex_colors": np.concatenate(colors)})


def curves_picture(path: Path) -> None:
    control = np.array([[0, 0], [0.6, 1.6], [1.6, 1.8], [2.0, 0.2], [3.0, 0.0], [3.4, 1.4]])
    bezier = curves.BezierCurve(control)
    bspline = curves.BSplineCurve(control, 3)
    through = np.array([[4.4, 0.2], [5.0, 1.5], [5.8, 0.6], [6.6, 1.7], [7.4, 0.3], [8.0, 1.2]])
    catmull = curves.CubicCurve.spline(through, "catmull-rom")
    four = np.array([[4.6, -2.2], [5.4, -0.8], [6.2, -2.0], [7.2, -0.9]])
    interpolating = curves.CubicCurve(four, "interpolating")
    circle = curves.nurbs_circle(0.9, (1.7, -1.5))

    def with_z(p: np.ndarray) -> np.ndarray:
        return np.column_stack([p, np.zeros(len(p))])

    s = np.linspace(0, 1, 200)
    polygon = np.concatenate([np.linspace(a, b, 12)[:-1] for a, b in zip(control[:-1], control[1:])] + [control[-1:]])
    parts = [
        tube(with_z(polygon), 0.012, (0.6, 0.6, 0.6)),
        tube(with_z(bezier(s)), 0.045, (0.85, 0.2, 0.15)),
        tube(with_z(bspline(s)), 0.045, (0.15, 0.35, 0.85)),
        tube(with_z(catmull(np.linspace(*catmull.domain, 300))), 0.045, (0.1, 0.65, 0.3)),
        tube(with_z(interpolating(s)), 0.045, (0.55, 0.2, 0.7)),
        tube(with_z(circle(np.linspace(0, 1, 200))), 0.045, (0.95, 0.55, 0.1)),
    ]
    parts += balls(control, 0.08, (0.3, 0.3, 0.3)) + balls(through, 0.08, (0.1, 0.45, 0.2))
    parts += balls(four, 0.08, (0.4, 0.1, 0.5))
    mesh = combine(parts)
    camera = shapekit.Camera(
        position=(4.0, -0.3, 7.4), target=(4.0, -0.3, 0.0), up=(0, 1, 0), fov_y=math.radians(40), width=480, height=280
    )
    image = shapekit.render(mesh, camera, shading="gouraud", cull_backfaces=False)
    shapekit.save_png(path, image)


def teapot_picture(path: Path) -> None:
    tess = surfaces.teapot().tessellate(tolerance=2e-3)
    camera = shapekit.Camera.framing(
        tess.mesh.vertices, direction=(1.0, -1.6, 0.9), up=(0, 0, 1), width=400, height=280
    )
    image = shapekit.render(
        tess.mesh, camera, shading="phong", specular=0.4, color=(0.75, 0.35, 0.25), cull_backfaces=False
    )
    shapekit.save_png(path, image)
    print(tess.mesh, f"max chordal error {tess.max_error:.2g}")


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    curves_picture(OUT / "curves.png")
    teapot_picture(OUT / "teapot.png")
    for name in ("curves.png", "teapot.png"):
        print(OUT / name, (OUT / name).stat().st_size, "bytes")
