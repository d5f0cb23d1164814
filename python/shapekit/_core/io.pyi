"""
Mesh file readers and writers (shapekit.io).
"""
from __future__ import annotations
import typing
__all__: list[str] = ['checked_mesh_dict', 'read_mesh', 'read_mesh_bytes', 'require_regular_file', 'write_mesh']
def checked_mesh_dict(mesh: dict, weld: bool = False) -> dict:
    """
    A dict in read_mesh's layout, validated (ValueError naming the problem) and with weld, welded as read_mesh welds; for meshes read by other libraries.
    """
def read_mesh(path: bytes | str, format: str = '', weld: bool = False) -> dict:
    """
    Reads an OBJ, OFF, STL or PLY file into a dict of numpy arrays: vertices, face_offsets, face_indices, warnings, and where present vertex_normals, vertex_colors, texcoords + corner_texcoords, normals + corner_normals, tags. Raises shapekit.errors.MeshFormatError.
    """
def read_mesh_bytes(data: bytes, format: str, weld: bool = False, name: str = '<bytes>') -> dict:
    """
    read_mesh on bytes in memory; `name` stands for the path in error messages.
    """
def require_regular_file(path: bytes | str) -> None:
    """
    Raises MeshFormatError (FileNotFoundError, IsADirectoryError, ...) unless path is an existing regular file.
    """
def write_mesh(path: bytes | str, mesh: dict, format: str = '', binary: bool = True) -> None:
    """
    Writes a dict in read_mesh's layout as OBJ, OFF, STL or PLY (format from the extension if empty).
    """
