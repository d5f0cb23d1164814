"""Writes docs/images/csg_tree.png: a CSG tree evaluated exactly (flat shading) beside the same tree ray cast
without meshing (depth shading). Run from the repository root."""

import math

import numpy as np

import shapekit
from shapekit import csg, transform

drill = csg.Primitive("cylinder", radius=0.45, height=3.0, resolution=48)
tree = csg.Tree(
    (
        csg.Primitive("box", size=2.0, resolution=1)
        - drill
        - csg.Transform(transform.rotation_x(math.pi / 2), drill)
        - csg.Transform(transform.rotation_y(math.pi / 2), drill)
    )
    | csg.Primitive("icosphere", level=4, radius=0.55)
)
mesh = tree.evaluate()
camera = shapekit.Camera.three_point(target=(0, 0, 0), distance=6, width=320, height=240, fov_y=math.radians(35))
lights: list[shapekit.rendering.Light] = [
    shapekit.DirectionalLight(direction=(-0.5, -1.0, -0.3)),
    shapekit.PointLight((4, 5, 6)),
]
left = shapekit.render(mesh, camera, shading="flat", lights=lights, color=(0.85, 0.55, 0.25))

# One ray per pixel through the camera's inverse view-projection.
inverse = np.linalg.inv(camera.projection_matrix @ camera.view_matrix)
ys, xs = np.mgrid[0 : camera.height, 0 : camera.width]
ndc = np.stack([(xs + 0.5) / camera.width * 2 - 1, 1 - (ys + 0.5) / camera.height * 2], -1).reshape(-1, 2)
near = transform.project(np.column_stack([ndc, -np.ones(len(ndc))]), inverse)
far = transform.project(np.column_stack([ndc, np.ones(len(ndc))]), inverse)
t, leaf = tree.ray_cast(near, far - near)
depth = np.where(np.isfinite(t), t, np.nan).reshape(camera.height, camera.width)
shade = 1 - (depth - np.nanmin(depth)) / (np.nanmax(depth) - np.nanmin(depth))
colours = np.array([[0.85, 0.55, 0.25], [0.3, 0.6, 0.9], [0.3, 0.6, 0.9], [0.3, 0.6, 0.9], [0.5, 0.8, 0.4]])
right = np.where(
    np.isfinite(depth)[..., None], colours[leaf.reshape(depth.shape)] * (0.35 + 0.65 * shade[..., None]), 1.0
)
image = np.concatenate([np.asarray(left, float) / 255, right], axis=1)
shapekit.save_png("docs/images/csg_tree.png", np.clip(image, 0, 1))
print(mesh.topology().genus, "genus;", mesh.n_faces, "triangles")
