"""Writes the documentation's pictures: docs/images/koch_snowflake.png (a depth-4 Koch snowflake drawn
with shapekit.raster's Bresenham and Wu lines, its inside scan-line filled) and
docs/images/terrain.png (a diamond-square terrain rendered with shapekit.render) and
docs/images/fractal_systems.png (the Mandelbrot set, a Julia set, Barnsley's fern by the chaos
game and a random pyramid-fractal mountain).

    python examples/fractal_pictures.py
"""

from pathlib import Path

import numpy as np

import shapekit
from shapekit import fractals, raster

OUT = Path(__file__).resolve().parents[1] / "docs" / "images"


def snowflake_picture(size: int = 320) -> np.ndarray:
    flake = fractals.koch_snowflake(4, side=size * 0.62, center=(size / 2, size / 2))
    flake[:, 1] = size - flake[:, 1]  # y up in the plane, rows down in the image
    image = np.full((size, size, 3), 255, np.uint8)
    raster.polygon(image, flake, (214, 234, 248))
    for a, b in zip(flake, np.roll(flake, -1, axis=0)):
        if a[0] < size / 2 and b[0] < size / 2:  # the left half: Bresenham lines
            raster.line(image, np.round(a), np.round(b), (20, 60, 140))
        else:  # the right half: Wu's anti-aliased lines
            raster.aa_line(image, a, b, (20, 60, 140))
    return image


def terrain_picture(size: int = 400) -> np.ndarray:
    heights = fractals.terrain(7, hurst=0.8, sigma=0.2, seed=7)
    mesh = fractals.heightfield_mesh(heights)
    z = (heights.ravel() - heights.min()) / np.ptp(heights)
    low, mid, high = np.array([0.25, 0.5, 0.2]), np.array([0.55, 0.45, 0.3]), np.array([0.95, 0.95, 0.95])
    colors = np.where(
        z[:, None] < 0.6, low + (mid - low) * (z[:, None] / 0.6), mid + (high - mid) * ((z[:, None] - 0.6) / 0.4)
    )
    mesh.attributes["vertex_colors"] = colors
    camera = shapekit.Camera(
        position=(1.45, -0.75, 0.95),
        target=(0.5, 0.45, 0.0),
        up=(0, 0, 1),
        width=size,
        height=int(size * 0.6),
        fov_y=np.radians(38),
    )
    sun = shapekit.DirectionalLight(direction=(-0.6, 0.8, -0.7))
    return shapekit.render(mesh, camera, shading="gouraud", lights=[sun], cull_backfaces=False)


def escape_colors(counts: np.ndarray, max_iter: int) -> np.ndarray:
    """Points in the set black; escaping points from dark blue to white by log count."""
    t = np.log1p(counts) / np.log1p(max_iter)
    ramp = np.stack([t**2, t**1.2, 0.35 + 0.65 * t], -1)
    image: np.ndarray = (255 * np.clip(ramp, 0, 1)).astype(np.uint8)
    image[counts == max_iter] = 0
    return image


def fern_picture(size: int) -> np.ndarray:
    points = fractals.chaos_game(fractals.BARNSLEY_FERN, 200_000, probabilities=[0.01, 0.85, 0.07, 0.07], seed=1)
    image = np.full((size, size, 3), 255, np.uint8)
    col = np.clip(((points[:, 0] + 2.75) / 5.5 * size).astype(int), 0, size - 1)
    row = np.clip(((10.2 - points[:, 1]) / 10.4 * size).astype(int), 0, size - 1)
    image[row, col] = (30, 120, 40)
    return image


def mountain_picture(size: int) -> np.ndarray:
    # a flat hexagon of six triangles; every step raises one random point over each triangle
    ring = np.array([[np.cos(a), np.sin(a), 0.0] for a in np.arange(6) * np.pi / 3])
    base = shapekit.Mesh(np.vstack([[0, 0, 0.0], ring]), [[0, 1 + k, 1 + (k + 1) % 6] for k in range(6)])
    mesh = fractals.mountain(6, base, height=0.3, roughness=0.25, seed=11)
    z = mesh.vertices[:, 2]
    t = (z - z.min()) / np.ptp(z)
    low, high = np.array([0.35, 0.45, 0.25]), np.array([0.95, 0.95, 0.95])
    mesh.attributes["vertex_colors"] = low + (high - low) * t[:, None] ** 1.5
    camera = shapekit.Camera(
        position=(0.0, -3.2, 1.9), target=(0.0, 0.0, 0.25), up=(0, 0, 1), width=size, height=size, fov_y=np.radians(40)
    )
    sun = shapekit.DirectionalLight(direction=(-0.5, 0.7, -0.8))
    image = shapekit.render(mesh, camera, shading="flat", lights=[sun], cull_backfaces=False)
    return np.asarray(image)[..., :3]


def systems_picture(size: int = 260) -> np.ndarray:
    mandelbrot = escape_colors(fractals.mandelbrot(size, (-2.2, 0.8, -1.5, 1.5), max_iter=200), 200)
    julia = escape_colors(fractals.julia(-0.8 + 0.156j, size, (-1.6, 1.6, -1.6, 1.6), max_iter=200), 200)
    gap = np.full((size, 6, 3), 255, np.uint8)
    return np.hstack([mandelbrot, gap, julia, gap, fern_picture(size), gap, mountain_picture(size)])


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    shapekit.save_png(OUT / "koch_snowflake.png", snowflake_picture())
    shapekit.save_png(OUT / "terrain.png", terrain_picture())
    shapekit.save_png(OUT / "fractal_systems.png", systems_picture())
    for name in ("koch_snowflake.png", "terrain.png", "fractal_systems.png"):
        print(OUT / name, (OUT / name).stat().st_size, "bytes")
