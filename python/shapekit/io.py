"""Reading and writing mesh files: OBJ, OFF, STL (ascii and binary) and PLY (ascii and binary),
and through meshio (when installed) every other surface format meshio reads.

The parsers are shapekit's own C++ code. Every problem with a file's contents raises
:class:`shapekit.errors.MeshFormatError` carrying the path, the 1-based line (text formats) and
the byte offset; anything a reader skips (OBJ groups and materials, PLY properties it has no use
for, OFF face colours, ...) is reported once per kind as a :class:`MeshFormatWarning`. A missing
file raises ``FileNotFoundError``, a directory ``IsADirectoryError`` (both also MeshFormatErrors);
a FIFO, device or socket is refused at once with a MeshFormatError, never opened for reading.
Paths may be str, bytes or os.PathLike, and file names need not be UTF-8.

Vertices keep the file's numbering. OBJ texture coordinates and normals never split vertices:
they are separate tables (``texcoords``, ``normals``) indexed per face corner
(``corner_texcoords``, ``corner_normals``, ``-1`` where a corner has none). :func:`read_arrays`
gives an STL file as the triangle soup it stores (3 vertices per facet) unless ``weld=True``;
:func:`load` welds STL by default, so a closed STL loads closed.

Writing never truncates the old file: the new one is written beside it and renamed over it once
complete, so a failed save (disk full, a file-size limit) raises OSError naming the path and
leaves the previous file as it was.

>>> from shapekit import io
>>> data = io.read_arrays("bunny.off")            # doctest: +SKIP
>>> mesh = io.load("part.stl")                    # doctest: +SKIP
>>> io.save(mesh, "part.ply", binary=True)        # doctest: +SKIP
"""

from __future__ import annotations

import contextlib
import io as _io
import os
import warnings
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _core
from ._files import os_path, require_regular_file
from ._types import OnNonManifold, PathLike
from .errors import MeshFormatError
from .mesh import Mesh, _caller_stacklevel, mesh_arguments

__all__ = [
    "load",
    "save",
    "read_arrays",
    "write_arrays",
    "MeshFormatError",
    "MeshFormatWarning",
    "FORMATS",
    "ATTRIBUTE_KEYS",
]

FORMATS = ("obj", "off", "stl", "ply")

#: Keys of the optional per-file arrays; a Mesh keeps them in ``mesh.attributes``.
ATTRIBUTE_KEYS = (
    "vertex_normals",
    "vertex_colors",
    "texcoords",
    "corner_texcoords",
    "normals",
    "corner_normals",
    "tags",
)


# What each format cannot hold (save warns when these would be lost).
_NOT_STORED = {
    "obj": (),
    "off": ("texcoords", "corner_texcoords", "normals", "corner_normals", "tags"),
    "ply": ("texcoords", "corner_texcoords", "normals", "corner_normals", "tags"),
    "stl": ATTRIBUTE_KEYS,
}

_INT32_MAX = np.iinfo(np.int32).max


class MeshFormatWarning(UserWarning):
    """Part of a mesh file was skipped while reading, or cannot be stored in the format written."""


def _format(format: Optional[str]) -> str:
    if format is None:
        return ""
    if not isinstance(format, str):
        raise TypeError(f"format must be a str or None, not {type(format).__name__}")
    return format


def _mesh_dict(data: _core.io.MeshData) -> Dict[str, Any]:
    """read_arrays' dict of a core MeshData: its fields in read order, the absent ones left out."""
    fields = ("vertices", "face_offsets", "face_indices", *ATTRIBUTE_KEYS, "warnings")
    return {name: value for name in fields if (value := getattr(data, name)) is not None}


def _read(path: PathLike, format: Optional[str], weld: Optional[bool]) -> Dict[str, Any]:
    raw, shown = os_path(path)
    fmt = _format_for(shown, _format(format))
    if fmt in FORMATS or not fmt or (format and not _meshio_formats(fmt)):
        # shapekit's own readers; the core names a missing or unknown format
        data = _mesh_dict(_core.io.read_mesh(raw, _format(format), bool(fmt == "stl" if weld is None else weld)))
    else:
        data = _read_with_meshio(raw, shown, fmt, bool(weld))
    for w in data["warnings"]:
        warnings.warn(f"{shown}: {w}", MeshFormatWarning, stacklevel=_caller_stacklevel())
    return data


def _meshio_module() -> Any:
    try:
        import meshio
    except ImportError:
        return None
    return meshio


def _meshio_formats(fmt: str) -> List[str]:
    """The meshio file formats an extension (without its dot) or a format name may mean, most
    likely first; empty without meshio or for an unknown name."""
    meshio = _meshio_module()
    if meshio is None:
        return []
    types = meshio.extension_to_filetypes.get("." + fmt)
    if types:
        return list(types)
    known = {t for ts in meshio.extension_to_filetypes.values() for t in ts}
    return [fmt] if fmt in known else []


def _meshio_format(fmt: str) -> Optional[str]:
    """The meshio file format written for an extension or format name, or None."""
    formats = _meshio_formats(fmt)
    return formats[0] if formats else None


def _read_with_meshio(raw: bytes, shown: str, fmt: str, weld: bool) -> Dict[str, Any]:
    """read_arrays' dict for a format shapekit does not parse itself (``fmt``: the extension
    without its dot, or a meshio format name), read by meshio."""
    own = ", ".join("." + f for f in FORMATS)
    meshio = _meshio_module()
    if meshio is None:
        raise MeshFormatError(
            f"{shown}: cannot read '.{fmt}' files: shapekit reads {own} itself and other formats "
            "through meshio, which is not installed (pip install meshio)",
            shown,
        )
    candidates = _meshio_formats(fmt)
    if not candidates:
        others = ", ".join(sorted(set(meshio.extension_to_filetypes) - {"." + f for f in FORMATS}))
        raise MeshFormatError(
            f"{shown}: cannot tell the mesh format from the file name ('.{fmt}'): shapekit reads "
            f"{own} itself and through meshio {others}; pass format='obj', 'off', 'stl', 'ply' "
            "or a meshio format name",
            shown,
        )
    require_regular_file(raw)  # meshio would wait forever on a FIFO
    from .interop import meshio_arrays  # lazy: `import shapekit` need not load interop

    failures = []
    for file_format in candidates:  # e.g. .msh is ANSYS or Gmsh
        # meshio prints what went wrong and exits the interpreter (SystemExit) on files it cannot
        # read: both are caught here and become the message of one MeshFormatError.
        printed = _io.StringIO()
        try:
            with (
                warnings.catch_warnings(record=True) as caught,
                contextlib.redirect_stdout(printed),
                contextlib.redirect_stderr(printed),
            ):
                warnings.simplefilter("always")
                m = meshio.read(shown, file_format=file_format)
                vertices, offsets, indices, attributes = meshio_arrays(m)
                data = _mesh_dict(
                    _core.io.checked_mesh_dict(
                        {
                            "vertices": vertices,
                            "face_offsets": _as_index(offsets, "face offsets"),
                            "face_indices": _as_index(indices, "face indices"),
                            **attributes,
                        },
                        weld,
                    )
                )
        except OSError:
            raise
        except SystemExit:  # meshio's verdict, after printing its reader's error first
            reason = next((line.strip() for line in printed.getvalue().splitlines() if line.strip()), "unreadable")
            failures.append(f"as {file_format}: {reason}")
            continue
        except Exception as error:  # whatever meshio's parsers hit
            failures.append(f"as {file_format}: {type(error).__name__}: {error}")
            continue
        data["warnings"] = [str(w.message) for w in caught]
        return data
    reason = "meshio could not read it " + "; ".join(failures)
    raise MeshFormatError(f"{shown}: {reason}", shown, reason=reason)


def read_arrays(path: PathLike, format: Optional[str] = None, *, weld: bool = False) -> Dict[str, Any]:
    """Read a mesh file into a dict of numpy arrays, exactly as stored.

    ``format`` is ``'obj'``, ``'off'``, ``'stl'`` or ``'ply'`` (or, with meshio installed, any
    format meshio reads, e.g. ``'vtk'``, ``'vtu'``, ``'gmsh'``); ``None`` takes it from the
    extension. ``weld=True`` merges vertices with bit-identical positions (meant for STL soups;
    the first vertex's normal and colour are kept).

    Keys: ``'vertices'`` (n, 3) float64, ``'face_offsets'`` and ``'face_indices'`` int32 (face f is
    ``face_indices[face_offsets[f]:face_offsets[f + 1]]``), ``'warnings'`` (list of str), and where
    the file has them ``'vertex_normals'`` (n, 3), ``'vertex_colors'`` (n, 3 or 4) uint8,
    ``'texcoords'`` (t, 2 or 3) with ``'corner_texcoords'`` int32 per corner, ``'normals'`` (k, 3)
    with ``'corner_normals'``, and ``'tags'`` (OpenSubdiv ``t`` lines, list of str).

    Raises MeshFormatError for any problem with the file: FileNotFoundError and
    IsADirectoryError (both also MeshFormatErrors) for a missing path and a directory; ValueError
    for a path with a NUL byte.
    """
    return _read(path, format, weld)


def load(
    path: PathLike,
    format: Optional[str] = None,
    *,
    weld: Optional[bool] = None,
    on_nonmanifold: OnNonManifold = "split",
    split_uv_seams: bool = False,
) -> Mesh:
    """Read a mesh file into a :class:`shapekit.Mesh`.

    The file's vertex numbering is kept (``mesh.stored_faces()`` gives the faces as stored); the
    optional arrays of :func:`read_arrays` go to ``mesh.attributes``. STL files are welded by
    exact position (``weld=None``, the default, welds STL and nothing else), so a closed STL
    surface loads closed; ``weld=False`` gives the triangle soup, ``weld=True`` welds any format.
    Formats other than OBJ, OFF, STL and PLY are read through meshio when it is installed.
    ``on_nonmanifold`` is passed to the Mesh constructor. OBJ texture coordinates stay per
    corner unless ``split_uv_seams=True``: then every distinct (vertex, vt) pair becomes a vertex
    of its own, in order of first use (as renderers and UV-splitting loaders see the mesh), with
    ``attributes['source_vertex']`` naming the file's vertex each one copies and
    ``attributes['vertex_texcoords']`` its texture coordinate. Raises as :func:`read_arrays` does.
    """
    data = _read(path, format, weld)
    if split_uv_seams and "corner_texcoords" in data:
        _split_at_uv_seams(data)
    attributes = {k: data[k] for k in (*ATTRIBUTE_KEYS, "source_vertex", "vertex_texcoords") if k in data}
    if on_nonmanifold not in ("split", "raise"):
        raise ValueError(f"on_nonmanifold must be 'split' or 'raise', got {on_nonmanifold!r}")
    # The readers check every value as they parse (file and line in each message): no second pass.
    return Mesh._from_arrays(
        data["vertices"], data["face_offsets"], data["face_indices"], attributes, on_nonmanifold=on_nonmanifold
    )


def _split_at_uv_seams(data: Dict[str, Any]) -> None:
    """Renumbers data in place so that each distinct (vertex, texcoord) corner pair is a vertex."""
    corners = np.stack([data["face_indices"].astype(np.int64), data["corner_texcoords"].astype(np.int64)], axis=1)
    unused = np.setdiff1d(np.arange(len(data["vertices"])), corners[:, 0])
    keys = np.concatenate([corners, np.stack([unused, np.full(len(unused), -1)], axis=1)])  # keep unused vertices
    unique, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    source = unique[order, 0]
    texcoord = unique[order, 1]
    data["face_indices"] = rank[inverse.reshape(-1)[: len(corners)]].astype(np.int32)
    for key in ("vertices", "vertex_normals", "vertex_colors"):
        if key in data:
            data[key] = data[key][source]
    data["source_vertex"] = source.astype(np.int32)
    texcoords = data["texcoords"]
    data["vertex_texcoords"] = np.where((texcoord >= 0)[:, None], texcoords[np.maximum(texcoord, 0)], np.nan)


def _as_index(a: Any, name: str) -> np.ndarray:
    a = np.asarray(a)
    if a.dtype == np.int32:
        return np.ascontiguousarray(a)
    if a.size and not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{name} must hold integers, got dtype {a.dtype}")
    if a.size and (a.max() > _INT32_MAX or a.min() < -1):
        raise ValueError(f"{name} has values outside [-1, 2^31 - 1]")
    return np.ascontiguousarray(a, dtype=np.int32)


def _as_colors(c: Any) -> np.ndarray:
    c = np.asarray(c)
    if c.dtype == np.uint8:
        return np.asarray(c)
    if np.issubdtype(c.dtype, np.floating):
        if not np.all(np.isfinite(c)):
            raise ValueError("vertex_colors has NaN or infinite values")
        if c.size and c.max() <= 1.0:
            c = np.rint(np.clip(c, 0.0, 1.0) * 255.0)
        else:
            c = np.rint(np.clip(c, 0.0, 255.0))
    else:
        c = np.clip(c, 0, 255)
    return np.asarray(c.astype(np.uint8))


def _arrays(mesh: Any) -> Dict[str, Any]:
    """The dict write_mesh takes, from a Mesh (its stored vertices and faces) or a dict."""
    if isinstance(mesh, dict):
        src = mesh
        vertices = src["vertices"]
        if "face_offsets" in src:
            offsets, indices = src["face_offsets"], src["face_indices"]
        else:
            offsets, indices = _faces_to_csr(src.get("faces"))
        attributes = {k: src[k] for k in ATTRIBUTE_KEYS if k in src and src[k] is not None}
    else:
        n = int(mesh.n_stored_vertices)
        vertices = np.asarray(mesh.vertices)[:n]
        offsets, indices = mesh.stored_faces()
        attributes = {
            k: v for k, v in (getattr(mesh, "attributes", None) or {}).items() if k in ATTRIBUTE_KEYS and v is not None
        }
        # A split mesh extends per-vertex attributes to its vertex copies; write the stored rows.
        for key in ("vertex_normals", "vertex_colors"):
            if key in attributes and len(attributes[key]) > n:
                attributes[key] = np.asarray(attributes[key])[:n]
    out: Dict[str, Any] = {
        "vertices": np.ascontiguousarray(vertices, dtype=np.float64),
        "face_offsets": _as_index(offsets, "face offsets"),
        "face_indices": _as_index(indices, "face indices"),
    }
    for key, value in attributes.items():
        if key == "tags":
            out[key] = [str(t) for t in value]
        elif key == "vertex_colors":
            out[key] = _as_colors(value)
        elif key.startswith("corner_"):
            out[key] = _as_index(value, key)
        elif key == "texcoords":
            t = np.asarray(value, dtype=np.float64)
            out[key] = np.ascontiguousarray(t.reshape(-1, 1) if t.ndim == 1 else t)
        else:
            out[key] = np.ascontiguousarray(value, dtype=np.float64)
    return out


def _faces_to_csr(faces: Any) -> Tuple[np.ndarray, np.ndarray]:
    if faces is None:
        return np.zeros(1, np.int32), np.zeros(0, np.int32)
    if isinstance(faces, tuple) and len(faces) == 2:
        return faces
    f = np.asarray(faces)
    if f.ndim != 2:
        raise ValueError("faces must be an (m, k) array or an (offsets, indices) tuple")
    return np.arange(0, f.size + 1, max(f.shape[1], 1), dtype=np.int64)[: f.shape[0] + 1], f.reshape(-1)


def _format_for(path: str, format: Optional[str]) -> str:
    if format:
        return format.lower().lstrip(".")
    return os.path.splitext(path)[1].lower().lstrip(".")


def write_arrays(data: Dict[str, Any], path: PathLike, format: Optional[str] = None, *, binary: bool = True) -> None:
    """Write a dict in :func:`read_arrays`' layout (``'faces'`` may replace the two face keys,
    as an (m, k) array or an (offsets, indices) tuple)."""
    _write(data, path, format, binary)


@mesh_arguments("mesh")
def save(mesh: Any, path: PathLike, format: Optional[str] = None, *, binary: bool = True) -> None:
    """Write a :class:`shapekit.Mesh` (or a dict as returned by :func:`read_arrays`).

    The stored vertices and faces are written (``mesh.vertices[:mesh.n_stored_vertices]`` and
    ``mesh.stored_faces()``), so a load/save round trip keeps the file's numbering, together with
    the arrays in ``mesh.attributes`` the format can hold; a MeshFormatWarning names any it
    cannot. ``binary`` selects binary STL / binary little-endian PLY (OBJ and OFF are text). Text
    formats print the shortest decimal form that reads back to the same double, so text round
    trips are exact too; binary STL stores 32-bit floats. STL needs triangles (ValueError names the
    first other face). The file is replaced only once the new one is complete: a failed write
    (disk full, a file-size limit) raises OSError naming the path and leaves the old file intact.
    """
    _write(mesh, path, format, binary)


def _write(mesh: Any, path: PathLike, format: Optional[str], binary: bool) -> None:
    raw, p = os_path(path)
    data = _arrays(mesh)
    fmt = _format_for(p, _format(format))
    lost = [k for k in _NOT_STORED.get(fmt, ()) if k in data and len(data[k])]
    if fmt == "obj" and "vertex_colors" in data and data["vertex_colors"].shape[1:] == (4,):
        lost.append("the alpha channel of vertex_colors")
    if fmt == "obj" and "vertex_normals" in data and "normals" in data:
        lost.append("vertex_normals (the vn table is written instead)")
    if lost:
        warnings.warn(
            f"{p}: {fmt.upper()} cannot store {', '.join(lost)}; not written",
            MeshFormatWarning,
            stacklevel=_caller_stacklevel(),
        )
    _core.io.write_mesh(raw, data, _format(format), bool(binary))
