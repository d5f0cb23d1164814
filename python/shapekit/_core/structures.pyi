"""
Textbook mesh data structures converted from a HalfEdgeMesh.
"""
from __future__ import annotations
import numpy
import numpy.typing
import shapekit._core.mesh
import typing
__all__: list[str] = ['KernelStorage', 'corner_table', 'face_neighbors', 'fan_triangulation', 'kernel_storage', 'quad_edge', 'quad_strips', 'triangle_fans', 'triangle_soup', 'triangle_strips', 'vertex_first_faces', 'winged_edge']
class KernelStorage:
    """
    OpenMesh ArrayKernel storage in bytes: the size of one vertex, half-edge, edge and face item, the connectivity, each property as (name, bytes), and the total.
    """
    @property
    def connectivity_bytes(self) -> int:
        ...
    @property
    def edge_item(self) -> int:
        ...
    @property
    def face_item(self) -> int:
        ...
    @property
    def halfedge_item(self) -> int:
        ...
    @property
    def properties(self) -> list[tuple[str, int]]:
        ...
    @property
    def total_bytes(self) -> int:
        ...
    @property
    def vertex_item(self) -> int:
        ...
def corner_table(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
    """
    V (3m,) corner -> vertex and O (3m,) opposite corner (-1 on the boundary).
    """
def face_neighbors(mesh: shapekit._core.mesh.HalfEdgeMesh) -> numpy.typing.NDArray[numpy.int32]:
    """
    Per corner (faces' CSR layout): the face across the side from the next corner to the one after (a triangle's side opposite the corner), -1 on the boundary.
    """
def fan_triangulation(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
    """
    (t, 3) int32 triangles of the faces' fan triangulation and the (t,) face of each.
    """
def kernel_storage(mesh: shapekit._core.mesh.HalfEdgeMesh) -> KernelStorage:
    """
    OpenMesh ArrayKernel storage of the mesh: item sizes, connectivity and property bytes.
    """
def quad_edge(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
    """
    Quad-edge: (4e,) onext, (4e,) data (origin vertex or face), (n,) vertex_edge, (m,) face_edge.
    """
def quad_strips(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple:
    """
    Greedy quad strips of a quad mesh as CSR (offsets, rung vertex pairs).
    """
def triangle_fans(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple:
    """
    Greedy fan cover: fans as CSR (offsets, centre then rim vertices).
    """
def triangle_soup(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple[numpy.typing.NDArray[numpy.float64], typing.Any]:
    """
    (t, 3, 3) float64 corner positions, and the (t,) face of each triangle (None for triangle meshes).
    """
def triangle_strips(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple:
    """
    OpenMesh's stripifier: strips as CSR (offsets, vertex indices).
    """
def vertex_first_faces(mesh: shapekit._core.mesh.HalfEdgeMesh) -> numpy.typing.NDArray[numpy.int32]:
    """
    Per vertex: the smallest-numbered face using it, -1 if isolated.
    """
def winged_edge(mesh: shapekit._core.mesh.HalfEdgeMesh) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
    """
    (e, 8) int32 winged-edge rows, (n,) vertex_edge, (m,) face_edge.
    """
