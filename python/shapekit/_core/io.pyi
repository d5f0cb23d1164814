"""
Mesh file readers and writers (shapekit.io).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['MeshData', 'checked_mesh_dict', 'read_mesh', 'read_mesh_bytes', 'require_regular_file', 'write_mesh']
class MeshData:
    """
    A mesh as read: vertices (n, 3) float64, face_offsets and face_indices int32, warnings (list of str); vertex_normals (n, 3), vertex_colors (n, 3 or 4) uint8, texcoords (t, 1 to 3) with corner_texcoords, normals (k, 3) with corner_normals, and tags (list of str) are None where the file has none.
    """
    @property
    def corner_normals(self) -> numpy.typing.NDArray[numpy.int32] | None:
        ...
    @property
    def corner_texcoords(self) -> numpy.typing.NDArray[numpy.int32] | None:
        ...
    @property
    def face_indices(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def face_offsets(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def normals(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def tags(self) -> list | None:
        ...
    @property
    def texcoords(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def vertex_colors(self) -> numpy.typing.NDArray[numpy.uint8] | None:
        ...
    @property
    def vertex_normals(self) -> numpy.typing.NDArray[numpy.float64] | None:
        ...
    @property
    def vertices(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def warnings(self) -> list:
        ...
def checked_mesh_dict(mesh: dict, weld: bool = False) -> MeshData:
    """
    A dict with MeshData's names, validated (ValueError naming the problem) and with weld, welded as read_mesh welds, as a MeshData; for meshes read by other libraries.
    """
def read_mesh(path: bytes | str, format: str = '', weld: bool = False) -> MeshData:
    """
    Reads an OBJ, OFF, STL or PLY file into a MeshData of numpy arrays. Raises shapekit.errors.MeshFormatError.
    """
def read_mesh_bytes(data: bytes, format: str, weld: bool = False, name: str = '<bytes>') -> MeshData:
    """
    read_mesh on bytes in memory; `name` stands for the path in error messages.
    """
def require_regular_file(path: bytes | str) -> None:
    """
    Raises MeshFormatError (FileNotFoundError, IsADirectoryError, ...) unless path is an existing regular file.
    """
def write_mesh(path: bytes | str, mesh: dict, format: str = '', binary: bool = True) -> None:
    """
    Writes a dict with MeshData's names as OBJ, OFF, STL or PLY (format from the extension if empty).
    """
