"""Simple, readable reference readers for OBJ, OFF, PLY and STL.

These readers are the *reference* against which the C++ readers are tested.
They favour clarity over speed (plain Python line parsing plus numpy), but
are fast enough for meshes of a few hundred thousand faces.

Every reader returns a ``dict`` with at least

``'vertices'``
    ``(n, 3)`` float64 positions, in file order.
``'offsets'``, ``'indices'``
    int64 CSR of the faces, 0-based indices into ``'vertices'``: face ``f``
    is ``indices[offsets[f]:offsets[f + 1]]``.  Polygons are kept as stored
    (no triangulation, no welding, no removal of degenerate faces).

and, where the file has them,

``'vertex_normals'``
    ``(n, 3)`` float64 per-vertex normals (OFF ``NOFF``, PLY ``nx ny nz``).
``'vertex_colors'``
    ``(n, 3)`` or ``(n, 4)`` uint8 per-vertex colours (OFF ``COFF``, PLY
    ``red green blue [alpha]``, OBJ ``v x y z r g b``).  Floating-point
    colours in ``[0, 1]`` are scaled by 255 and rounded.
``'texcoords'``, ``'normals'``, ``'corner_texcoords'``, ``'corner_normals'``
    OBJ only: the ``vt`` array ``(t, 2)`` (or ``(t, 3)`` if any ``vt`` has a
    third component; missing ones are 0), the ``vn`` array ``(k, 3)``, and
    per-corner (aligned with ``'indices'``) int64 0-based indices into them,
    ``-1`` where a corner has none.  Present only if the file has any ``vt``
    / ``vn`` lines respectively.
``'tags'``
    OBJ only, present if the file has OpenSubdiv ``t`` lines: the list of
    those lines as raw strings (stripped, comments removed).
``'facet_normals'``
    STL only: ``(m, 3)`` float64 stored facet normals.

Malformed input raises ``ValueError("<path>:<line>: <what>")``.
"""

from __future__ import annotations

import os
import struct
from pathlib import Path
from typing import Any, BinaryIO, Callable, Dict, Iterator, List, NoReturn, Optional, Tuple, Union

import numpy as np

__all__ = ["read_obj", "read_off", "read_ply", "read_stl", "read_mesh"]

PathArg = Union[str, "os.PathLike[str]"]
FsPath = str  # os.fspath of a PathArg
MeshDict = Dict[str, Any]  # the arrays above (and the OBJ tags, a list of str)
PlyElement = List[Any]  # [name, count, [(prop_name, kind, types...)]]


def _csr_from_lengths(lengths: Any, flat: Any) -> Tuple[np.ndarray, np.ndarray]:
    offsets = np.zeros(len(lengths) + 1, dtype=np.int64)
    if len(lengths):
        np.cumsum(np.asarray(lengths, dtype=np.int64), out=offsets[1:])
    return offsets, np.asarray(flat, dtype=np.int64).reshape(-1)


def _colors_to_uint8(c: Any) -> np.ndarray:
    c = np.asarray(c)
    if c.size == 0:
        return np.asarray(c.astype(np.uint8))
    if np.issubdtype(c.dtype, np.floating):
        if np.nanmax(c) <= 1.0:
            c = np.rint(np.clip(c, 0.0, 1.0) * 255.0)
        else:
            c = np.rint(np.clip(c, 0.0, 255.0))
    else:
        c = np.clip(c, 0, 255)
    return np.asarray(c.astype(np.uint8))


# --------------------------------------------------------------------------- OBJ


def _obj_logical_lines(path: FsPath) -> Iterator[Tuple[int, str]]:
    """Yield (line_number, text) with comments removed and backslash
    continuation lines joined (the number is that of the first physical line)."""
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        pending: Optional[str] = None
        start = 0
        for lineno, raw in enumerate(fh, start=1):
            line = raw.rstrip("\r\n")
            hash_pos = line.find("#")
            if hash_pos >= 0:
                line = line[:hash_pos]
            cont = line.rstrip().endswith("\\")
            if cont:
                line = line.rstrip()[:-1]
            if pending is None:
                pending, start = line, lineno
            else:
                pending = pending + " " + line
            if not cont:
                yield start, pending
                pending = None
        if pending is not None:
            yield start, pending


def read_obj(path: PathArg) -> MeshDict:
    """Read a Wavefront OBJ file.

    Supports ``v`` (3, 4 (w ignored) or 6 (x y z r g b) numbers), ``vt``,
    ``vn``, ``f`` with ``v``, ``v/vt``, ``v//vn`` and ``v/vt/vn`` corners,
    1-based and negative (relative) indices, ``\\`` line continuation and
    ``#`` comments.  ``t`` lines (OpenSubdiv tags) are kept verbatim in
    ``'tags'``.  All other statements (``g``, ``o``, ``s``, ``usemtl``,
    ``mtllib``, ``l``, ``p``, ...) are ignored.  Face vertex indices are the
    file's own ``v`` indices: faces are never split at texture seams.
    """
    path = os.fspath(path)
    verts: List[List[float]] = []
    colors: List[Optional[List[float]]] = []
    n_color_lines = 0
    texcoords: List[List[float]] = []
    tex_dim = 2
    normals: List[List[float]] = []
    face_lengths: List[int] = []
    face_v: List[int] = []
    face_t: List[int] = []
    face_n: List[int] = []
    tags: List[str] = []

    def fail(lineno: int, msg: str) -> NoReturn:
        raise ValueError(f"{path}:{lineno}: {msg}")

    def parse_floats(lineno: int, toks: List[str], what: str) -> List[float]:
        try:
            return [float(t) for t in toks]
        except ValueError:
            fail(lineno, f"bad number in {what} line: {' '.join(toks)!r}")

    def resolve(lineno: int, tok: str, count: int, what: str) -> int:
        try:
            i = int(tok)
        except ValueError:
            fail(lineno, f"bad {what} index {tok!r}")
        if i > 0:
            j = i - 1
        elif i < 0:
            j = count + i
        else:
            fail(lineno, f"{what} index 0 is invalid (OBJ indices are 1-based)")
        if not 0 <= j < count:
            fail(lineno, f"{what} index {i} out of range ({count} defined so far)")
        return j

    for lineno, line in _obj_logical_lines(path):
        toks = line.split()
        if not toks:
            continue
        key = toks[0]
        if key == "v":
            vals = parse_floats(lineno, toks[1:], "v")
            if len(vals) in (3, 4):
                verts.append(vals[:3])
                colors.append(None)
            elif len(vals) == 6:
                verts.append(vals[:3])
                colors.append(vals[3:])
                n_color_lines += 1
            else:
                fail(lineno, f"'v' needs 3, 4 or 6 numbers, got {len(vals)}")
        elif key == "vt":
            vals = parse_floats(lineno, toks[1:], "vt")
            if not 1 <= len(vals) <= 3:
                fail(lineno, f"'vt' needs 1 to 3 numbers, got {len(vals)}")
            if len(vals) == 3:
                tex_dim = 3
            texcoords.append(vals)
        elif key == "vn":
            vals = parse_floats(lineno, toks[1:], "vn")
            if len(vals) != 3:
                fail(lineno, f"'vn' needs 3 numbers, got {len(vals)}")
            normals.append(vals)
        elif key == "f":
            corners = toks[1:]
            if len(corners) < 3:
                fail(lineno, f"face has {len(corners)} corners (at least 3 needed)")
            for c in corners:
                parts = c.split("/")
                if len(parts) > 3 or parts[0] == "":
                    fail(lineno, f"bad face corner {c!r}")
                face_v.append(resolve(lineno, parts[0], len(verts), "vertex"))
                if len(parts) >= 2 and parts[1] != "":
                    face_t.append(resolve(lineno, parts[1], len(texcoords), "texcoord"))
                else:
                    face_t.append(-1)
                if len(parts) == 3 and parts[2] != "":
                    face_n.append(resolve(lineno, parts[2], len(normals), "normal"))
                else:
                    face_n.append(-1)
            face_lengths.append(len(corners))
        elif key == "t":
            tags.append(" ".join(toks))
        # everything else (g, o, s, usemtl, mtllib, l, p, vp, ...) is ignored

    offsets, indices = _csr_from_lengths(face_lengths, face_v)
    out: MeshDict = {
        "vertices": np.asarray(verts, dtype=np.float64).reshape(-1, 3),
        "offsets": offsets,
        "indices": indices,
    }
    if verts and n_color_lines == len(verts):
        out["vertex_colors"] = _colors_to_uint8(np.asarray(colors, dtype=np.float64))
    if texcoords:
        tc = np.zeros((len(texcoords), tex_dim), dtype=np.float64)
        for i, t in enumerate(texcoords):
            tc[i, : len(t)] = t
        out["texcoords"] = tc
        out["corner_texcoords"] = np.asarray(face_t, dtype=np.int64)
    if normals:
        out["normals"] = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        out["corner_normals"] = np.asarray(face_n, dtype=np.int64)
    if tags:
        out["tags"] = tags
    return out


# --------------------------------------------------------------------------- OFF


def read_off(path: PathArg) -> MeshDict:
    """Read an ASCII OFF file (``OFF``, ``COFF``, ``NOFF``, ``CNOFF`` headers).

    The counts may be on the header line or the next non-comment line.
    Vertices are ``x y z [nx ny nz] [r g b [a]]``, faces ``k i0 ... ik-1`` optionally followed
    by a colour, which is ignored; a record's coordinates or indices may continue on the
    following lines, its colour is the rest of the line where they end.
    Binary OFF is not supported (ValueError).
    """
    path = os.fspath(path)

    def fail(lineno: int, msg: str) -> NoReturn:
        raise ValueError(f"{path}:{lineno}: {msg}")

    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        lines: List[Tuple[int, str]] = []
        for lineno, raw in enumerate(fh, start=1):
            line = raw.split("#", 1)[0].strip()
            if line:
                lines.append((lineno, line))
    if not lines:
        raise ValueError(f"{path}: empty file")
    it = iter(lines)
    lineno, header = next(it)
    toks = header.split()
    kw = toks[0]
    if not kw.endswith("OFF"):
        fail(lineno, f"not an OFF file (header {kw!r})")
    prefix = kw[:-3]
    if any(ch not in "CN" for ch in prefix) or len(prefix) > 2:
        fail(lineno, f"unsupported OFF variant {kw!r}")
    if len(toks) > 1 and toks[1].upper() == "BINARY":
        fail(lineno, "binary OFF is not supported")
    has_n = "N" in prefix
    has_c = "C" in prefix
    counts = toks[1:]
    if not counts:
        try:
            lineno, cl = next(it)
        except StopIteration:
            raise ValueError(f"{path}: missing vertex/face counts") from None
        counts = cl.split()
    try:
        nv, nf = int(counts[0]), int(counts[1])
    except (ValueError, IndexError):
        fail(lineno, f"bad counts line {' '.join(counts)!r}")
    if nv < 0 or nf < 0:
        fail(lineno, "negative counts")

    ncols = 3 + (3 if has_n else 0)
    verts = np.empty((nv, 3), dtype=np.float64)
    vnormals = np.empty((nv, 3), dtype=np.float64) if has_n else None
    vcolors: Optional[List[List[float]]] = [] if has_c else None
    for i in range(nv):
        try:
            lineno, line = next(it)
        except StopIteration:
            raise ValueError(f"{path}: expected {nv} vertices, file ends after {i}") from None
        t = line.split()
        first = lineno
        while len(t) < ncols:  # the coordinates continue on the next line
            try:
                lineno, more = next(it)
            except StopIteration:
                fail(first, f"vertex {i} needs at least {ncols} numbers, got {len(t)}")
            t += more.split()
        try:
            vals = [float(x) for x in t]
        except ValueError:
            fail(lineno, f"bad number in vertex {i}: {line!r}")
        verts[i] = vals[:3]
        if vnormals is not None:  # has_n
            vnormals[i] = vals[3:6]
        if vcolors is not None:  # has_c
            c = vals[ncols:]
            if len(c) not in (3, 4):
                fail(lineno, f"vertex {i} needs 3 or 4 colour values, got {len(c)}")
            vcolors.append(c)

    # A face is k and k indices, which may continue on the following lines; the rest of the
    # line where they end is the face's colour. The next face starts on a new line.
    lengths: List[int] = []
    flat: List[int] = []
    for f in range(nf):
        try:
            lineno, line = next(it)
        except StopIteration:
            raise ValueError(f"{path}: expected {nf} faces, file ends after {f}") from None
        t = line.split()
        try:
            k = int(t[0])
        except ValueError:
            fail(lineno, f"bad integer in face {f}: {line!r}")
        if k < 3:
            fail(lineno, f"face {f} has {k} corners (at least 3 needed)")
        tokens = t[1:]
        while len(tokens) < k:
            try:
                _, more = next(it)
            except StopIteration:
                fail(lineno, f"face {f} announces {k} corners but the file ends after {len(tokens)} numbers")
            tokens += more.split()
        try:
            idx = [int(x) for x in tokens[:k]]
        except ValueError:
            fail(lineno, f"bad integer in face {f}: {tokens[:k]!r}")
        for j in idx:
            if not 0 <= j < nv:
                fail(lineno, f"face {f} refers to vertex {j} but there are only {nv} vertices")
        lengths.append(k)
        flat.extend(idx)
    offsets, indices = _csr_from_lengths(lengths, flat)
    out: MeshDict = {"vertices": verts, "offsets": offsets, "indices": indices}
    if has_n:
        out["vertex_normals"] = vnormals
    if vcolors is not None and nv:  # has_c
        width = max(len(c) for c in vcolors)
        arr = np.full((nv, width), 1.0)
        for i, c in enumerate(vcolors):
            arr[i, : len(c)] = c
        integral = all(float(x).is_integer() for c in vcolors for x in c)
        if integral and arr.max() > 1.0:
            out["vertex_colors"] = np.clip(arr, 0, 255).astype(np.uint8)
        else:
            out["vertex_colors"] = _colors_to_uint8(arr)
    return out


# --------------------------------------------------------------------------- PLY

_PLY_TYPES = {
    "char": "i1",
    "int8": "i1",
    "uchar": "u1",
    "uint8": "u1",
    "short": "i2",
    "int16": "i2",
    "ushort": "u2",
    "uint16": "u2",
    "int": "i4",
    "int32": "i4",
    "uint": "u4",
    "uint32": "u4",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
    "float64": "f8",
    "int64": "i8",
    "uint64": "u8",
}


def _ply_type(path: FsPath, lineno: int, name: str) -> str:
    try:
        return _PLY_TYPES[name]
    except KeyError:
        raise ValueError(f"{path}:{lineno}: unknown PLY property type {name!r}") from None


def _parse_ply_header(path: FsPath, fh: BinaryIO) -> Tuple[str, List[PlyElement], int]:
    """Return (format, elements, header_line_count); elements is a list of
    [name, count, [(prop_name, kind, types...)]] where kind is 'scalar' with
    (type,) or 'list' with (count_type, item_type)."""
    first = fh.readline()
    if first.rstrip(b"\r\n") != b"ply":
        raise ValueError(f"{path}:1: not a PLY file (missing 'ply' magic)")
    fmt: Optional[str] = None
    elements: List[PlyElement] = []
    lineno = 1
    while True:
        raw = fh.readline()
        lineno += 1
        if not raw:
            raise ValueError(f"{path}:{lineno}: PLY header has no 'end_header'")
        line = raw.decode("ascii", errors="replace").strip()
        toks = line.split()
        if not toks or toks[0] in ("comment", "obj_info"):
            continue
        if toks[0] == "format":
            if len(toks) < 2 or toks[1] not in ("ascii", "binary_little_endian", "binary_big_endian"):
                raise ValueError(f"{path}:{lineno}: unsupported PLY format {line!r}")
            fmt = toks[1]
        elif toks[0] == "element":
            if len(toks) != 3:
                raise ValueError(f"{path}:{lineno}: bad element line {line!r}")
            try:
                count = int(toks[2])
            except ValueError:
                raise ValueError(f"{path}:{lineno}: bad element count {toks[2]!r}") from None
            elements.append([toks[1], count, []])
        elif toks[0] == "property":
            if not elements:
                raise ValueError(f"{path}:{lineno}: property before any element")
            if len(toks) == 5 and toks[1] == "list":
                elements[-1][2].append(
                    (toks[4], "list", _ply_type(path, lineno, toks[2]), _ply_type(path, lineno, toks[3]))
                )
            elif len(toks) == 3:
                elements[-1][2].append((toks[2], "scalar", _ply_type(path, lineno, toks[1])))
            else:
                raise ValueError(f"{path}:{lineno}: bad property line {line!r}")
        elif toks[0] == "end_header":
            break
        else:
            raise ValueError(f"{path}:{lineno}: unexpected PLY header line {line!r}")
    if fmt is None:
        raise ValueError(f"{path}: PLY header has no 'format' line")
    return fmt, elements, lineno


def _read_ply_ascii(
    path: FsPath, fh: BinaryIO, elements: List[PlyElement], header_lines: int
) -> Dict[str, Dict[str, Any]]:
    """Return {element: {prop: array or list-of-lists}}."""
    data: Dict[str, Dict[str, Any]] = {}
    text = fh.read().decode("ascii", errors="replace").splitlines()
    pos = 0
    lineno = header_lines
    for name, count, props in elements:
        cols: Dict[str, List[Any]] = {p[0]: [] for p in props}
        for row in range(count):
            # skip blank lines
            while pos < len(text) and not text[pos].strip():
                pos += 1
            if pos >= len(text):
                raise ValueError(f"{path}: file ends in element '{name}' after {row} of {count} rows")
            lineno = header_lines + pos + 1
            toks = text[pos].split()
            pos += 1
            k = 0
            try:
                for p in props:
                    if p[1] == "scalar":
                        cols[p[0]].append(float(toks[k]) if p[2][0] == "f" else int(toks[k]))
                        k += 1
                    else:
                        n = int(toks[k])
                        k += 1
                        items = toks[k : k + n]
                        if len(items) != n:
                            raise IndexError
                        cols[p[0]].append([float(x) if p[3][0] == "f" else int(x) for x in items])
                        k += n
            except (IndexError, ValueError):
                raise ValueError(f"{path}:{lineno}: bad '{name}' row {row}: {text[pos - 1]!r}") from None
        data[name] = {p[0]: (np.asarray(cols[p[0]], dtype=p[2]) if p[1] == "scalar" else cols[p[0]]) for p in props}
    return data


def _read_ply_binary(
    path: FsPath, fh: BinaryIO, elements: List[PlyElement], big_endian: bool
) -> Dict[str, Dict[str, Any]]:
    bo = ">" if big_endian else "<"
    buf = fh.read()
    pos = 0
    data: Dict[str, Dict[str, Any]] = {}
    for name, count, props in elements:
        if all(p[1] == "scalar" for p in props):
            dt = np.dtype([(p[0], bo + p[2]) for p in props])
            nbytes = dt.itemsize * count
            if pos + nbytes > len(buf):
                raise ValueError(f"{path}: file ends inside element '{name}'")
            arr = np.frombuffer(buf, dtype=dt, count=count, offset=pos)
            pos += nbytes
            data[name] = {p[0]: arr[p[0]].astype(p[2]) for p in props}
            continue
        # fast path: a single list property with a constant count
        if len(props) == 1 and count > 0:
            pname, _, ct, it = props[0]
            ctd, itd = np.dtype(bo + ct), np.dtype(bo + it)
            if pos + ctd.itemsize > len(buf):
                raise ValueError(f"{path}: file ends inside element '{name}'")
            k = int(np.frombuffer(buf, dtype=ctd, count=1, offset=pos)[0])
            dt = np.dtype([("n", ctd), ("i", itd, (k,))])
            if pos + dt.itemsize * count <= len(buf):
                arr = np.frombuffer(buf, dtype=dt, count=count, offset=pos)
                if np.all(arr["n"] == k):
                    pos += dt.itemsize * count
                    data[name] = {pname: arr["i"].astype(it)}
                    continue
        # general path: row by row
        cols: Dict[str, List[Any]] = {p[0]: [] for p in props}
        for row in range(count):
            try:
                for p in props:
                    if p[1] == "scalar":
                        d = np.dtype(bo + p[2])
                        cols[p[0]].append(np.frombuffer(buf, dtype=d, count=1, offset=pos)[0])
                        pos += d.itemsize
                    else:
                        cd, idt = np.dtype(bo + p[2]), np.dtype(bo + p[3])
                        n = int(np.frombuffer(buf, dtype=cd, count=1, offset=pos)[0])
                        pos += cd.itemsize
                        cols[p[0]].append(np.frombuffer(buf, dtype=idt, count=n, offset=pos).astype(p[3]))
                        pos += idt.itemsize * n
            except ValueError:
                raise ValueError(f"{path}: file ends inside element '{name}' row {row}") from None
        data[name] = {p[0]: (np.asarray(cols[p[0]], dtype=p[2]) if p[1] == "scalar" else cols[p[0]]) for p in props}
    return data


def read_ply(path: PathArg) -> MeshDict:
    """Read a PLY file (ascii, binary_little_endian or binary_big_endian).

    Uses element ``vertex`` (``x y z``, optional ``nx ny nz``, optional
    ``red green blue [alpha]``) and element ``face`` with a list property
    named ``vertex_indices`` or ``vertex_index`` (any count/index types).
    Other elements and properties are read past and ignored.
    """
    path = os.fspath(path)
    with open(path, "rb") as fh:
        fmt, elements, header_lines = _parse_ply_header(path, fh)
        if fmt == "ascii":
            data = _read_ply_ascii(path, fh, elements, header_lines)
        else:
            data = _read_ply_binary(path, fh, elements, fmt == "binary_big_endian")

    vert = data.get("vertex")
    if vert is None:
        raise ValueError(f"{path}: PLY file has no 'vertex' element")
    for c in "xyz":
        if c not in vert:
            raise ValueError(f"{path}: PLY vertex element has no '{c}' property")
    nv = len(vert["x"])
    out: MeshDict = {"vertices": np.stack([vert[c].astype(np.float64) for c in "xyz"], axis=1).reshape(nv, 3)}
    if all(c in vert for c in ("nx", "ny", "nz")):
        out["vertex_normals"] = np.stack([vert[c].astype(np.float64) for c in ("nx", "ny", "nz")], axis=1)
    chans = [c for c in ("red", "green", "blue", "alpha") if c in vert]
    if chans[:3] == ["red", "green", "blue"]:
        out["vertex_colors"] = _colors_to_uint8(np.stack([vert[c] for c in chans], axis=1))

    face = data.get("face", {})
    plist = face.get("vertex_indices", face.get("vertex_index"))
    if plist is None:
        if "face" in data and len(next(iter(face.values()), [])) > 0:
            raise ValueError(f"{path}: PLY face element has no 'vertex_indices' list property")
        plist = []
    lengths: Union[np.ndarray, List[int]]
    flat: Union[np.ndarray, List[int]]
    if isinstance(plist, np.ndarray):  # fixed-count fast path, (m, k)
        lengths = np.full(plist.shape[0], plist.shape[1], dtype=np.int64)
        flat = plist.reshape(-1)
    else:
        lengths = [len(p) for p in plist]
        flat = np.concatenate([np.asarray(p, dtype=np.int64) for p in plist]) if plist else []
    offsets, indices = _csr_from_lengths(lengths, flat)
    bad = np.flatnonzero(np.diff(offsets) < 3)
    if bad.size:
        raise ValueError(f"{path}: face {bad[0]} has {int(np.diff(offsets)[bad[0]])} corners (at least 3 needed)")
    badi = np.flatnonzero((indices < 0) | (indices >= nv))
    if badi.size:
        f = int(np.searchsorted(offsets, badi[0], side="right") - 1)
        raise ValueError(f"{path}: face {f} refers to vertex {indices[badi[0]]} but there are only {nv} vertices")
    out["offsets"], out["indices"] = offsets, indices
    return out


# --------------------------------------------------------------------------- STL


def _stl_is_binary(path: FsPath, data: bytes) -> bool:
    if len(data) < 84:
        return False
    n = struct.unpack_from("<I", data, 80)[0]
    if 84 + 50 * n == len(data):
        return True
    return data.lstrip()[:5].lower() != b"solid"


def read_stl(path: PathArg) -> MeshDict:
    """Read an ASCII or binary STL file as an unwelded triangle soup.

    Returns 3 vertices per facet (vertex ``3*i + j`` is corner ``j`` of facet
    ``i``), faces ``[3i, 3i+1, 3i+2]`` and the stored ``'facet_normals'``.
    A file is binary if its size is exactly ``84 + 50 * n`` with ``n`` the
    uint32 at byte 80, or if it does not start with ``solid``.  ASCII facets
    with more than 3 vertices in their ``outer loop`` are kept as polygons.
    """
    path = os.fspath(path)
    with open(path, "rb") as fh:
        data = fh.read()
    if _stl_is_binary(path, data):
        if len(data) < 84:
            raise ValueError(f"{path}: binary STL shorter than its 84-byte header")
        n = struct.unpack_from("<I", data, 80)[0]
        if 84 + 50 * n > len(data):
            raise ValueError(f"{path}: binary STL announces {n} facets but holds {(len(data) - 84) // 50}")
        dt = np.dtype([("n", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])
        rec = np.frombuffer(data, dtype=dt, count=n, offset=84)
        offsets = np.arange(0, 3 * n + 1, 3, dtype=np.int64)
        return {
            "vertices": rec["v"].reshape(-1, 3).astype(np.float64),
            "offsets": offsets,
            "indices": np.arange(3 * n, dtype=np.int64),
            "facet_normals": rec["n"].astype(np.float64),
        }

    text = data.decode("ascii", errors="replace").splitlines()
    verts: List[List[float]] = []
    normals: List[List[float]] = []
    lengths: List[int] = []
    cur: Optional[List[List[float]]] = None  # vertices of the facet being read
    for lineno, raw in enumerate(text, start=1):
        toks = raw.split()
        if not toks:
            continue
        key = toks[0].lower()
        try:
            if key == "facet":
                if cur is not None:
                    raise ValueError("'facet' inside a facet")
                if len(toks) != 5 or toks[1].lower() != "normal":
                    raise ValueError(f"bad facet line {raw.strip()!r}")
                normals.append([float(t) for t in toks[2:5]])
                cur = []
            elif key == "vertex":
                if cur is None:
                    raise ValueError("'vertex' outside a facet")
                if len(toks) != 4:
                    raise ValueError(f"bad vertex line {raw.strip()!r}")
                cur.append([float(t) for t in toks[1:4]])
            elif key == "endfacet":
                if cur is None:
                    raise ValueError("'endfacet' without 'facet'")
                if len(cur) < 3:
                    raise ValueError(f"facet {len(lengths)} has {len(cur)} vertices")
                verts.extend(cur)
                lengths.append(len(cur))
                cur = None
            elif key in ("solid", "endsolid", "outer", "endloop"):
                pass
            else:
                raise ValueError(f"unexpected {toks[0]!r}")
        except ValueError as exc:
            raise ValueError(f"{path}:{lineno}: {exc}") from None
    if cur is not None:
        raise ValueError(f"{path}: file ends inside a facet")
    offsets, _ = _csr_from_lengths(lengths, [])
    return {
        "vertices": np.asarray(verts, dtype=np.float64).reshape(-1, 3),
        "offsets": offsets,
        "indices": np.arange(len(verts), dtype=np.int64),
        "facet_normals": np.asarray(normals, dtype=np.float64).reshape(-1, 3),
    }


# --------------------------------------------------------------------------- dispatch

_READERS: Dict[str, Callable[[PathArg], MeshDict]] = {
    ".obj": read_obj,
    ".off": read_off,
    ".ply": read_ply,
    ".stl": read_stl,
}


def read_mesh(path: PathArg) -> MeshDict:
    """Read a mesh, choosing the reader from the file extension
    (``.obj``, ``.off``, ``.ply``, ``.stl``, case-insensitive)."""
    ext = Path(path).suffix.lower()
    try:
        reader = _READERS[ext]
    except KeyError:
        raise ValueError(f"{os.fspath(path)}: unsupported mesh file extension {ext!r}") from None
    return reader(path)
