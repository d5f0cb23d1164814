"""The documentation's rendering pictures: a shared mesh under each shading mode, the classic
visible-surface algorithms side by side (with a map of where each differs from the z-buffer),
and the defaults (no camera, no lights) beside wireframes with hidden lines removed or dashed.

    python examples/rendering_pictures.py [path/to/mesh]   # writes docs/images/rendering_*.png

Labels are drawn with Pillow's default font when Pillow is installed."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

import shapekit
from shapekit.rendering import RenderOptions

ROOT = Path(__file__).resolve().parents[1]
MESH = ROOT.parent / "shared" / "data" / "meshes" / "bunny.off"


def label(image: np.ndarray, text: str) -> np.ndarray:
    try:
        from PIL import Image, ImageDraw
    except ImportError:
        return image
    picture = Image.fromarray(image[..., :3] if image.shape[2] == 3 else image)
    ImageDraw.Draw(picture).text((4, 2), text, fill=(20, 20, 20, 255))
    return np.asarray(picture)


def on_white(rgba: np.ndarray) -> np.ndarray:
    a = rgba[..., 3:4].astype(float) / 255.0
    rgb: np.ndarray = (rgba[..., :3] * a + 255 * (1 - a) + 0.5).astype(np.uint8)
    return rgb


def main() -> None:
    mesh = shapekit.load(sys.argv[1] if len(sys.argv) > 1 else MESH)
    size = 200
    camera = shapekit.Camera.framing(
        mesh.vertices, direction=(0.3, 0.25, 1.0), width=size, height=size, fov_y=math.radians(30)
    )
    lights: list[shapekit.rendering.Light] = [
        shapekit.DirectionalLight(direction=(-0.6, -0.8, -1.0)),
        shapekit.PointLight(position=camera.position + np.array([0.3, 0.3, 0]), intensity=0.35),
    ]
    style: RenderOptions = {"lights": lights, "color": (0.85, 0.7, 0.5), "specular": 0.35, "shininess": 40.0}
    panels = []
    for shading in shapekit.rendering.SHADINGS:
        shaded: RenderOptions = {**style, "shading": shading}
        panels.append(label(shapekit.render(mesh, camera, **shaded), shading))
    shapekit.save_png(ROOT / "docs" / "images" / "rendering_shading.png", np.concatenate(panels, axis=1))

    size = 150
    camera = shapekit.Camera.framing(
        mesh.vertices, direction=(0.3, 0.25, 1.0), width=size, height=size, fov_y=math.radians(30)
    )
    style["cull_backfaces"] = False
    ref = shapekit.render(mesh, camera, return_buffers=True, **style)
    tree = shapekit.BSPTree(mesh)
    panels, differs = [], np.zeros((size, size), bool)
    for algorithm in shapekit.rendering.ALGORITHMS:
        options: RenderOptions = {**style, "algorithm": algorithm}
        if algorithm == "bsp":
            options["bsp"] = tree
        if algorithm == "abuffer":  # a see-through bunny: opacity 0.5, anti-aliased edges
            options["shading"], options["opacity"] = "gouraud", 0.5
        out = shapekit.render(mesh, camera, return_buffers=True, **options)
        image = on_white(out.image) if algorithm == "abuffer" else out.image
        differs |= out.face_id != ref.face_id
        panels.append(label(image, algorithm))
    diff = np.full((size, size, 3), 255, np.uint8)
    diff[ref.face_id >= 0] = 200
    diff[differs] = (220, 30, 30)
    panels.append(label(diff, f"differs: {int(differs.sum())} px"))
    grid = np.concatenate([np.concatenate(panels[:4], axis=1), np.concatenate(panels[4:], axis=1)], axis=0)
    shapekit.save_png(ROOT / "docs" / "images" / "rendering_algorithms.png", grid)

    part = shapekit.primitives.cylinder(0.5, 1.2, resolution=24)
    block = shapekit.primitives.box((1.0, 0.6, 0.4))
    wire = shapekit.rendering.wireframe
    panels = [
        label(shapekit.render(block, samples=3), "defaults"),
        label(shapekit.render(part, samples=3), "defaults: hard caps"),
        label(wire(mesh), "hidden lines removed"),
        label(wire(part, hidden="dashed"), "hidden lines dashed"),
    ]
    shapekit.save_png(ROOT / "docs" / "images" / "rendering_defaults.png", np.concatenate(panels, axis=1))

    # Volumes ray-marched without meshing: a level set's surface and a density cloud.
    torus = shapekit.volume.mesh_to_level_set(shapekit.primitives.torus(1.0, 0.35, resolution=48), 0.03)
    x = np.linspace(-1.0, 1.0, 48)
    r2 = sum(c**2 for c in np.meshgrid(x, x, x, indexing="ij"))
    cloud = shapekit.volume.Volume.from_dense(
        3.0 * np.exp(-4.0 * r2) * (1 + 0.5 * np.cos(9 * x)[:, None, None]),
        voxel_size=2.0 / 47,
        origin=(-1, -1, -1),
        tolerance=1e-3,
    )
    panels = [
        label(shapekit.rendering.render_volume(torus), "level set, ray marched"),
        label(shapekit.rendering.render_volume(cloud, color=(0.9, 0.45, 0.15)), "density, emission-absorption"),
    ]
    shapekit.save_png(ROOT / "docs" / "images" / "volume_rendering.png", np.concatenate(panels, axis=1))


if __name__ == "__main__":
    main()
