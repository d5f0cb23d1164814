"""The documentation's scan-to-mesh picture: a simulated scan of a shared mesh (positions only, with
noise), its estimated and oriented normals, the Poisson reconstruction, and a chain of levels of
detail decimated from it, each labelled with its size and its Hausdorff distance to the source.

    python examples/scan_to_mesh_pictures.py [path/to/mesh]   # writes docs/images/scan_to_mesh.png

Labels are drawn with Pillow's default font when Pillow is installed."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

import shapekit
from shapekit import pointcloud, processing
from shapekit.rendering import RenderOptions

ROOT = Path(__file__).resolve().parents[1]
MESH = ROOT.parent / "shared" / "data" / "meshes" / "bunny.off"
SIZE = 220


def label(image: np.ndarray, text: str) -> np.ndarray:
    try:
        from PIL import Image, ImageDraw
    except ImportError:
        return image
    picture = Image.fromarray(image)
    ImageDraw.Draw(picture).text((4, 2), text, fill=(20, 20, 20))
    return np.asarray(picture)


def splat(cloud: shapekit.PointCloud, camera: shapekit.Camera, light: np.ndarray) -> np.ndarray:
    """The points as one-pixel dots, nearest in front, shaded by their normals (Lambert)."""
    image = np.full((camera.height, camera.width, 3), 255, np.uint8)
    projected = camera.project(cloud.points)
    column, row = np.floor(projected[:, 0]).astype(int), np.floor(projected[:, 1]).astype(int)
    inside = (column >= 0) & (column < camera.width) & (row >= 0) & (row < camera.height)
    far_first = np.argsort(-projected[:, 2])  # later writes win: the nearest stays
    far_first = far_first[inside[far_first]]
    shade = 0.25 + 0.75 * np.clip(cloud.normals @ -light, 0, 1)
    colour = (np.array([0.2, 0.45, 0.85]) * shade[:, None] * 255).astype(np.uint8)
    image[row[far_first], column[far_first]] = colour[far_first]
    return image


def main() -> None:
    source = shapekit.load(sys.argv[1] if len(sys.argv) > 1 else MESH)
    diagonal = float(np.linalg.norm(np.ptp(source.vertices, axis=0)))
    rng = np.random.default_rng(3)
    scan = pointcloud.sample_mesh(source, 100_000, seed=3)
    noisy = shapekit.PointCloud(scan.points + rng.normal(scale=5e-4 * diagonal, size=scan.points.shape))

    started = time.perf_counter()
    oriented = noisy.estimate_normals(16, "jet").orient_normals(16)
    normals_seconds = time.perf_counter() - started
    started = time.perf_counter()
    surface = oriented.reconstruct("poisson")
    poisson_seconds = time.perf_counter() - started
    chain = processing.lod_chain(surface, [0.2, 0.04, 0.008, 0.0016])
    errors = [processing.hausdorff(source, level.mesh).max / diagonal for level in chain.levels]
    print(
        f"normals {normals_seconds:.2f} s, Poisson {poisson_seconds:.2f} s, "
        f"{surface.n_faces} triangles, genus {surface.topology().genus}"
    )

    camera = shapekit.Camera.framing(
        source.vertices, direction=(0.3, 0.25, 1.0), width=SIZE, height=SIZE, fov_y=math.radians(30)
    )
    light = np.array([-0.5, -0.7, -1.0]) / np.linalg.norm([-0.5, -0.7, -1.0])
    style: RenderOptions = {
        "lights": [shapekit.DirectionalLight(direction=tuple(light))],
        "color": (0.85, 0.7, 0.5),
        "shading": "flat",
    }
    panels = [label(splat(oriented, camera, light), f"scan: {len(noisy) // 1000}k points, oriented normals")]
    for level, error in zip(chain.levels, errors):
        picture = shapekit.render(level.mesh, camera, **style)
        name = "Poisson" if level is chain.levels[0] else "LOD"
        panels.append(label(picture, f"{name}: {level.n_faces} faces, {error:.2%} of diagonal"))
        print(f"{name}: {level.n_faces} faces, Hausdorff to the source {error:.3%} of the diagonal")
    grid = np.concatenate([np.concatenate(panels[:3], axis=1), np.concatenate(panels[3:6], axis=1)], axis=0)
    shapekit.save_png(ROOT / "docs" / "images" / "scan_to_mesh.png", grid)


if __name__ == "__main__":
    main()
