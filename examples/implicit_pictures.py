"""Writes the documentation's picture of the course text's two example implicit surfaces to
docs/images/implicit_examples.png: the heart-shaped sextic (implicit.heart) and the three-fold
quintic of genus 2 (implicit.genus_two), each sampled into a level set, meshed and rendered with Phong
shading. Run from the checkout's root: python examples/implicit_pictures.py"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike

import shapekit
from shapekit import implicit, volume
from shapekit.rendering import Camera, DirectionalLight, render_mesh, save_png

OUT = Path(__file__).resolve().parents[1] / "docs" / "images"


def mesh_of(
    f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray], bounds: ArrayLike, voxel_size: float = 0.02
) -> shapekit.Mesh:
    # The normalised function is a first-order distance only; re-solving the band to a true
    # signed distance keeps the mesher's vertex spacing even (no terracing in the shading).
    return volume.from_function(f, bounds, voxel_size=voxel_size, half_width=6).renormalized().to_mesh()


def main() -> None:
    heart = mesh_of(implicit.heart(normalized=True), implicit.HEART_BOUNDS)
    genus_two = mesh_of(implicit.genus_two(normalized=True), implicit.GENUS_TWO_BOUNDS)
    front = [DirectionalLight(direction=(-0.4, 0.8, -0.6)), DirectionalLight(direction=(0.6, 0.3, 0.4), intensity=0.3)]
    back = [DirectionalLight(direction=(-0.4, -0.8, -0.6)), DirectionalLight(direction=(0.6, -0.3, 0.4), intensity=0.3)]
    # z is up in both formulas; the cameras look at the heart's front (from -y) and at the genus-2
    # surface from +y, between two of its three lobes, into the tunnel that joins their gaps.
    panels = [
        render_mesh(
            heart,
            Camera(position=(0.8, -4.2, 1.0), target=(0, 0, 0.1), up=(0, 0, 1), width=360, height=320),
            shading="phong",
            color=(0.85, 0.2, 0.25),
            specular=0.35,
            lights=front,
        ),
        render_mesh(
            genus_two,
            Camera(position=(0.9, 4.4, 1.6), target=(0, -0.35, 0), up=(0, 0, 1), width=360, height=320),
            shading="phong",
            color=(0.3, 0.55, 0.85),
            specular=0.35,
            lights=back,
        ),
    ]
    OUT.mkdir(parents=True, exist_ok=True)
    save_png(OUT / "implicit_examples.png", np.concatenate(panels, axis=1))


if __name__ == "__main__":
    main()
