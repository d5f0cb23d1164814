"""shapekit demo (`make demo`): load meshes, print their topology reports, write files.

Loads a few meshes from ../shared/data/meshes when that folder exists (else the public-domain
Spot control mesh in tests/data and two meshes built here), prints each topology report, then
writes into out/demo/: the first mesh as binary PLY, a Phong-shaded PNG of it from the C++
z-buffer, and an SVG line drawing of it seen through a perspective camera with back faces
culled (shapekit.transform for the camera).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path
from typing import Iterator, Tuple

import numpy as np

import shapekit
from shapekit import transform

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data" / "meshes"
OUT = ROOT / "out" / "demo"


def demo_meshes() -> Iterator[Tuple[str, shapekit.Mesh]]:
    names = ["bunny.off", "fertility.off", "cow.obj", "cube-minimal.ply", "truck.obj"]
    if SHARED.is_dir():
        for name in names:
            if (SHARED / name).is_file():
                yield name, shapekit.load(SHARED / name)
        return
    yield "spot_control_mesh.obj", shapekit.load(ROOT / "tests" / "data" / "spot_control_mesh.obj")
    yield (
        "tetrahedron",
        shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]),
    )


def svg_wireframe(mesh: shapekit.Mesh, path: Path, size: int = 640) -> int:
    """Writes the front-facing faces' outlines as an SVG; returns how many faces were drawn."""
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    centre, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    eye = centre + radius * np.array([0.9, 0.6, 2.6])
    view = transform.look_at(eye, centre, up=(0, 1, 0))
    camera = transform.compose(
        transform.viewport(size, size), transform.perspective(np.radians(40), 1.0, radius * 0.5, radius * 6), view
    )
    pixels = transform.project(mesh.vertices, camera)[:, :2]
    # Back-face test: a face is drawn when its normal points towards the eye.
    to_eye = eye - np.add.reduceat(mesh.vertices[mesh.face_indices], mesh.face_offsets[:-1]) / mesh.face_sizes[:, None]
    front = np.einsum("ij,ij->i", mesh.face_normals(), to_eye) > 0
    polygons = []
    for f in np.flatnonzero(front):
        corners = pixels[mesh.face_indices[mesh.face_offsets[f] : mesh.face_offsets[f + 1]]]
        polygons.append(" ".join(f"{x:.1f},{y:.1f}" for x, y in corners))
    body = "\n".join(f'<polygon points="{p}"/>' for p in polygons)
    path.write_text(
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" viewBox="0 0 {size} {size}">\n'
        f'<rect width="100%" height="100%" fill="white"/>\n'
        f'<g fill="none" stroke="#1f4e79" stroke-width="0.4">\n{body}\n</g>\n</svg>\n'
    )
    return len(polygons)


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    print(f"shapekit {shapekit.__version__} on", ", ".join(f"{k} {v}" for k, v in shapekit.library_versions()))
    first = None
    for name, mesh in demo_meshes():
        print(f"\n== {name}: {mesh!r}")
        if mesh.split:
            print(f"   half-edge build split it: {mesh.split.summary()}")
        print(mesh.topology().table())
        first = first or (name, mesh)
    assert first is not None, "demo_meshes yielded no mesh"
    name, mesh = first
    stem = Path(name).stem
    mesh.save(OUT / f"{stem}.ply")
    drawn = svg_wireframe(mesh, OUT / f"{stem}.svg")
    camera = shapekit.Camera.framing(mesh.vertices, direction=(0.9, 0.6, 2.6), width=640, height=640)
    shapekit.save_png(OUT / f"{stem}.png", shapekit.render(mesh, camera, shading="phong", specular=0.3))
    print(
        f"\nwrote {OUT / (stem + '.ply')}, {OUT / (stem + '.png')} and {OUT / (stem + '.svg')} "
        f"({drawn} front faces drawn)"
    )
    return 0


if __name__ == "__main__":
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sys.exit(main())
