"""Writes the documentation's animation pictures: docs/images/animation_systems.png, a cloth dropped on
a sphere (physically based), flock paths around a pillar seen from above (behavioural), a
rippling pond (procedural) and a leg skinned to three poses of a captured kick (performance
based), each frame rendered with shapekit.render or drawn with shapekit.raster; and
docs/images/image_morph.png, a rendered cube morphing into a rendered ball by feature lines.

    python examples/animation_pictures.py
"""

from pathlib import Path
from typing import Tuple

import numpy as np

import shapekit
from shapekit import animate, primitives, raster

OUT = Path(__file__).resolve().parents[1] / "docs" / "images"
SIZE = 260


def camera(position: Tuple[float, float, float], target: Tuple[float, float, float]) -> shapekit.Camera:
    return shapekit.Camera(
        position=position, target=target, up=(0, 0, 1), width=SIZE, height=SIZE, fov_y=np.radians(40)
    )


def cloth_picture() -> np.ndarray:
    scene = shapekit.RayScene()
    scene.add_sphere(0.5)
    grid = animate.grid_mesh(24, 24, (1.6, 1.6), center=(0, 0, 0.6))
    sheet = animate.cloth(
        grid,
        mass=1.0,
        stiffness=40.0,
        damping=0.05,
        gravity=animate.STANDARD_GRAVITY,
        colliders=scene,
        restitution=0.0,
        friction=0.4,
    )
    sheet.step(5e-4, 3000)
    both = shapekit.concatenate([sheet.mesh(grid), primitives.icosphere(3, 0.48)])
    return shapekit.render_mesh(
        both,
        camera((1.9, -1.9, 1.5), (0, 0, 0.05)),
        shading="gouraud",
        color=(0.85, 0.55, 0.35),
        cull_backfaces=False,
        feature_angle=None,  # cloth folds are not edges: smooth normals everywhere
    )


def flock_picture() -> np.ndarray:
    pillar = primitives.cylinder(1.0, 10.0, resolution=48, transform=shapekit.transform.translation([6, 0, 0]))
    scene = shapekit.RayScene(pillar)
    rng = np.random.default_rng(3)
    n = 40
    start = np.column_stack([rng.uniform(-0.5, 0.5, n), rng.uniform(-1.5, 1.5, n), np.zeros(n)])
    birds = animate.Flock(
        start,
        np.tile([1.0, 0, 0], (n, 1)),
        radius=0.6,
        separation_radius=0.25,
        separation=0.3,
        alignment=0.5,
        cohesion=0.1,
        obstacles=scene,
        lookahead=2.5,
        avoidance=6.0,
        min_speed=1.0,
        max_speed=1.0,
        max_force=2.0,
    )
    path = birds.run(0.05, 260)
    image = np.full((SIZE, SIZE, 3), 255, np.uint8)

    def to_pixel(p: np.ndarray) -> np.ndarray:
        return np.column_stack([(p[:, 0] + 0.5) / 13.0 * SIZE, SIZE / 2 - p[:, 1] / 13.0 * SIZE])

    ring = np.column_stack([6 + np.cos(np.linspace(0, 2 * np.pi, 64)), np.sin(np.linspace(0, 2 * np.pi, 64))])
    raster.polygon(image, to_pixel(ring), (170, 170, 170))
    for k in range(n):
        pts = to_pixel(path[:, k])
        for a, b in zip(pts[:-1], pts[1:]):
            raster.aa_line(image, a, b, (40, 70, 150))
    return image


def ripple_picture() -> np.ndarray:
    n = 61
    pond = animate.ripple(n, n, spacing=0.05, speed=0.6, damping=0.1, height=np.pad([[0.25]], 30))
    pond.step(0.02, 90)
    grid = animate.grid_mesh(n, n, (3.0, 3.0))
    surface = shapekit.Mesh(np.column_stack([grid.vertices[:, :2], 4 * pond.state["height"].ravel()]), grid.faces)
    return shapekit.render_mesh(
        surface,
        camera((2.6, -2.6, 2.2), (0, 0, -0.2)),
        shading="gouraud",
        color=(0.35, 0.55, 0.85),
        cull_backfaces=False,
        feature_angle=None,  # the steep wave fronts are not edges
    )


def kick_picture() -> np.ndarray:
    skeleton = animate.Skeleton(
        ["hip", "knee", "foot"],
        [-1, 0, 1],
        [[0, 0, 0], [0, 0, -1], [0, 0, -1]],
        [["Xposition", "Yposition", "Zposition", "Xrotation"], ["Xrotation"], []],
    )
    kick = animate.MotionCapture(skeleton, [[-0.8, 0, 2, -20, 0], [0, 0, 2, 30, -60], [0.8, 0, 2, 80, -10]], 1 / 30)
    z = np.linspace(0.0, -2.0, 41)  # many rings, so the skin can bend at the knee
    profile = np.vstack([[0.0, 0.0], np.column_stack([np.full(41, 0.15), z]), [0.0, -2.0]])
    leg = primitives.revolve(profile, 24)
    joints, weights = animate.skinning_weights(leg, skeleton)
    frames = animate.skin(leg, joints, weights, skeleton.global_transforms()[0], kick.global_transforms())
    assert isinstance(frames, list)  # one Mesh per frame of the capture
    return shapekit.render_mesh(
        shapekit.concatenate(frames), camera((7.5, 0.0, 1.2), (0, 0.3, 0.9)), shading="flat", color=(0.55, 0.75, 0.45)
    )


def morph_picture() -> np.ndarray:
    size = 200
    view = shapekit.Camera(
        position=(0, -4, 0), target=(0, 0, 0), up=(0, 0, 1), width=size, height=size, fov_y=np.radians(40)
    )
    cube = shapekit.render_mesh(primitives.box(1.2), view, color=(0.9, 0.5, 0.3))
    ball = shapekit.render_mesh(primitives.icosphere(4, 1.0), view, shading="phong", color=(0.3, 0.6, 0.9))
    # The cube's four silhouette edges, and the four tangents of the ball's outline they become.
    half = 0.6 / (4 - 0.6) / np.tan(np.radians(20)) * size / 2  # half the cube's front face, in pixels
    ball_r = 1.0 / np.sqrt(16 - 1) / np.tan(np.radians(20)) * size / 2
    c = (size - 1) / 2
    square = [
        [[c - half, c - half], [c + half, c - half]],
        [[c + half, c - half], [c + half, c + half]],
        [[c + half, c + half], [c - half, c + half]],
        [[c - half, c + half], [c - half, c - half]],
    ]
    k = ball_r * 0.7
    round_ = [
        [[c - k, c - ball_r], [c + k, c - ball_r]],
        [[c + ball_r, c - k], [c + ball_r, c + k]],
        [[c + k, c + ball_r], [c - k, c + ball_r]],
        [[c - ball_r, c + k], [c - ball_r, c - k]],
    ]
    frames = animate.morph_images(cube, ball, square, round_, np.linspace(0, 1, 5))
    gap = np.full((size, 6, 3), 255, np.uint8)
    return np.concatenate([f if i == 0 else np.concatenate([gap, f], axis=1) for i, f in enumerate(frames)], axis=1)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    panels = [cloth_picture(), flock_picture(), ripple_picture(), kick_picture()]
    gap = np.full((SIZE, 6, 3), 255, np.uint8)
    strip = np.concatenate([p if i == 0 else np.concatenate([gap, p], axis=1) for i, p in enumerate(panels)], axis=1)
    shapekit.save_png(OUT / "animation_systems.png", strip)
    print("wrote", OUT / "animation_systems.png", strip.shape)
    shapekit.save_png(OUT / "image_morph.png", morph_picture())
    print("wrote", OUT / "image_morph.png")


if __name__ == "__main__":
    main()
