# Past 800 lines for a reason: one module, shapekit.io, over the readers and writers of
# cpp/src/io/; each section (references, round trips, what each reader understands, bad files,
# error types, atomic writes) runs the same contract over every format through shared tables,
# which a split by format would repeat.
"""Mesh file I/O (shapekit.io): the C++ readers against the reference readers, the README's counts
and trimesh; round trips through every writer; precise errors for bad files."""

import errno
import os
import re
import struct
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import shapekit
from conftest import SHARED, shared_files, shared_path
from shapekit import _core, io
from shapekit.errors import MeshFormatError
from shapekit.io import MeshFormatWarning
from shapekit.reference import io as reference

DATA = Path(__file__).resolve().parent / "data"
OWN_FILES = sorted(DATA.glob("io_*"))
SHARED_FILES = shared_files("meshes") + shared_files("osd-shapes")
ALL_FILES = SHARED_FILES + OWN_FILES
OPTIONAL = ("vertex_normals", "vertex_colors", "texcoords", "corner_texcoords", "normals", "corner_normals", "tags")

pytestmark = pytest.mark.filterwarnings("ignore::shapekit.io.MeshFormatWarning")


def ids(paths):
    return [p.name for p in paths]


def read(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshFormatWarning)
        return io.read_arrays(path, **kw)


def readme_counts():
    readme = SHARED / "README.md"
    if not readme.exists():
        return {}
    counts = {}
    for line in readme.read_text().splitlines():
        m = re.match(r"^\| (\S+) \| .*\bV=(\d+).*?\bF=(\d+)", line)
        if m:
            counts[m.group(1)] = (int(m.group(2)), int(m.group(3)))
    return counts


def is_triangles(d):
    return bool(np.all(np.diff(d["face_offsets"]) == 3))


# ------------------------------------------------------------------ every file vs the references


@pytest.mark.parametrize("path", ALL_FILES, ids=ids(ALL_FILES))
def test_matches_reference_reader(path):
    got = read(path)
    ref = reference.read_mesh(path)
    assert got["vertices"].dtype == np.float64 and got["vertices"].shape == ref["vertices"].shape
    assert got["face_offsets"].dtype == np.int32 and got["face_indices"].dtype == np.int32
    assert_array_equal(got["vertices"], ref["vertices"])  # exactly
    assert_array_equal(got["face_offsets"], ref["offsets"])
    assert_array_equal(got["face_indices"], ref["indices"])
    for key in OPTIONAL:
        assert (key in got) == (key in ref), key
        if key == "tags" and key in got:
            assert got[key] == ref[key]
        elif key in got:
            assert_array_equal(got[key], ref[key], err_msg=key)
            assert got[key].dtype == (
                np.uint8 if key == "vertex_colors" else np.int32 if key.startswith("corner") else np.float64
            )


@pytest.mark.parametrize("path", SHARED_FILES, ids=ids(SHARED_FILES))
def test_counts_match_readme(path):
    counts = readme_counts()
    if path.name not in counts:
        pytest.skip("no V/F in the README for this file")
    d = read(path)
    n_vertices, n_faces = counts[path.name]
    assert len(d["face_offsets"]) - 1 == n_faces
    if path.suffix.lower() == ".stl":
        assert len(d["vertices"]) == 3 * n_faces  # the soup
        assert len(read(path, weld=True)["vertices"]) == n_vertices
    else:
        assert len(d["vertices"]) == n_vertices


def trimesh_comparable():
    out = []
    for p in ALL_FILES:
        if p.name in ("io_mixed_be.ply", "io_colored.ply"):
            continue  # trimesh fails on lists in the vertex element and on ragged face lists

        if p.suffix.lower() in (".off", ".ply", ".stl"):
            out.append(p)
        elif p.suffix.lower() == ".obj" and b"\nvt " not in b"\n" + p.read_bytes():
            out.append(p)  # trimesh splits vertices at UV seams
    return out


TRIMESH_FILES = trimesh_comparable()


@pytest.mark.parametrize("path", TRIMESH_FILES, ids=ids(TRIMESH_FILES))
def test_matches_trimesh(path):
    trimesh = pytest.importorskip("trimesh")
    d = read(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = trimesh.load(path, process=False, maintain_order=True)
    assert_array_equal(np.asarray(t.vertices), d["vertices"])
    if is_triangles(d):  # trimesh triangulates polygons
        assert_array_equal(np.asarray(t.faces).ravel(), d["face_indices"])
    if "vertex_colors" in d and getattr(t.visual, "kind", None) == "vertex":
        c = np.asarray(t.visual.vertex_colors)
        assert_array_equal(c[:, : d["vertex_colors"].shape[1]], d["vertex_colors"])


def test_stl_weld_cube1():
    path = shared_path("meshes", "cube1Binary.stl")
    soup = read(path)
    assert soup["vertices"].shape == (45144, 3)
    assert_array_equal(soup["face_indices"], np.arange(45144))
    welded = read(path, weld=True)
    assert welded["vertices"].shape == (7526, 3) and len(welded["face_offsets"]) == 15049
    # same triangles, position by position; vertices numbered by first appearance
    assert_array_equal(welded["vertices"][welded["face_indices"]], soup["vertices"])
    first = np.unique(welded["face_indices"], return_index=True)[1]
    assert np.all(np.diff(first) > 0)
    # and the same vertex set as the indexed OFF of the same surface (to float32 precision)
    off = read(shared_path("meshes", "cube1.off"))
    a = np.unique(welded["vertices"].astype(np.float32), axis=0)
    b = np.unique(off["vertices"].astype(np.float32), axis=0)
    assert_array_equal(a, b)


# ------------------------------------------------------------------ round trips


WRITERS = [("obj", True), ("off", True), ("ply", False), ("ply", True), ("stl", False), ("stl", True)]


def check_round_trip(src, back, fmt, binary):
    if fmt == "stl":
        soup = src["vertices"][src["face_indices"]]
        expected = soup.astype(np.float32).astype(np.float64) if binary else soup
        assert_array_equal(back["vertices"], expected)
        assert_array_equal(back["face_offsets"], src["face_offsets"])
        assert_array_equal(back["face_indices"], np.arange(len(soup)))
        return
    assert_array_equal(back["vertices"], src["vertices"])  # exact, also through text
    assert_array_equal(back["face_offsets"], src["face_offsets"])
    assert_array_equal(back["face_indices"], src["face_indices"])
    if "vertex_colors" in src:
        expected = src["vertex_colors"][:, :3] if fmt == "obj" else src["vertex_colors"]
        assert_array_equal(back["vertex_colors"], expected)
    else:
        assert "vertex_colors" not in back
    if fmt == "obj":
        for key in ("texcoords", "corner_texcoords", "normals", "corner_normals", "tags"):
            if key in src:
                if key == "tags":
                    assert back[key] == src[key]
                else:
                    assert_array_equal(back[key], src[key], err_msg=key)
        if "vertex_normals" in src and "normals" not in src:  # written as one vn per vertex
            assert_array_equal(back["normals"][back["corner_normals"]], src["vertex_normals"][src["face_indices"]])
    elif "vertex_normals" in src:
        assert_array_equal(back["vertex_normals"], src["vertex_normals"])


@pytest.mark.parametrize("fmt,binary", WRITERS, ids=[f"{f}-{'bin' if b else 'ascii'}" for f, b in WRITERS])
@pytest.mark.parametrize("path", ALL_FILES, ids=ids(ALL_FILES))
def test_round_trip(path, fmt, binary, tmp_path):
    src = read(path)
    if fmt == "stl" and not is_triangles(src):
        with pytest.raises(ValueError, match=r"STL holds only triangles, but face \d+ has \d+ corners"):
            io.write_arrays(src, tmp_path / "out.stl", binary=binary)
        return
    out = tmp_path / f"out.{fmt}"
    io.write_arrays(src, out, binary=binary)
    back = read(out)
    check_round_trip(src, back, fmt, binary)
    if fmt == "stl":
        welded = read(out, weld=True)
        assert_array_equal(welded["vertices"][welded["face_indices"]], back["vertices"])


def test_writers_output_format(tmp_path):
    d = read(DATA / "io_colored.ply")
    io.write_arrays(d, tmp_path / "a.ply", binary=True)
    head = (tmp_path / "a.ply").read_bytes()[:400]
    assert head.startswith(b"ply\nformat binary_little_endian 1.0\n")
    assert b"property float x\n" in head and b"property uchar alpha\n" in head  # float values stay float
    assert b"property list uchar int vertex_indices\n" in head
    io.write_arrays(d, tmp_path / "a.off")
    lines = (tmp_path / "a.off").read_text().splitlines()
    assert lines[0] == "CNOFF" and lines[1] == "4 2 0"
    assert lines[2] == "0 0 0 0 0 1 255 0 0 255"
    io.write_arrays(d, tmp_path / "a.stl", binary=True)
    stl = (tmp_path / "a.stl").read_bytes()
    assert len(stl) == 84 + 50 * 2 and not stl.startswith(b"solid")
    normal = struct.unpack_from("<3f", stl, 84)
    assert normal == (0.0, 0.0, 1.0)
    io.write_arrays(d, tmp_path / "a.stl", binary=False)
    assert (tmp_path / "a.stl").read_text().startswith("solid shapekit\n  facet normal 0 0 1\n    outer loop\n")
    # doubles are printed in their shortest round-trip form
    v = np.array([[0.1, 1 / 3, 1e-300], [2.0**60, -0.0, 5e-324], [1, 2, 3]])
    io.write_arrays({"vertices": v, "faces": np.array([[0, 1, 2]])}, tmp_path / "b.obj")
    text = (tmp_path / "b.obj").read_text()
    assert "v 0.1 0.3333333333333333 1e-300\n" in text and "f 1 2 3\n" in text
    assert_array_equal(read(tmp_path / "b.obj")["vertices"], v)


def test_ply_large_polygons_and_double_precision(tmp_path):
    n = 300
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.stack([np.cos(angles), np.sin(angles), np.zeros(n)], 1)
    d = {"vertices": v, "face_offsets": np.array([0, n]), "face_indices": np.arange(n)}
    for binary in (True, False):
        io.write_arrays(d, tmp_path / "big.ply", binary=binary)
        head = (tmp_path / "big.ply").read_bytes()[:300]
        assert b"property double x" in head and b"property list int int vertex_indices" in head
        back = read(tmp_path / "big.ply")
        assert_array_equal(back["vertices"], v)
        assert_array_equal(back["face_indices"], np.arange(n))


# ------------------------------------------------------------------ what each reader understands


def test_obj_features():
    with pytest.warns(MeshFormatWarning) as record:
        d = io.read_arrays(DATA / "io_features.obj")
    assert record[0].filename == __file__  # attributed to the caller
    messages = [str(w.message) for w in record]
    assert any("ignored 1 group (g) line" in m for m in messages)
    assert any("ignored 1 material (usemtl) line" in m for m in messages)
    assert d["warnings"] == [
        "ignored 1 material library (mtllib) line",
        "ignored 1 object (o) line",
        "ignored 1 group (g) line",
        "ignored 1 smoothing group (s) line",
        "ignored 1 material (usemtl) line",
        "ignored 1 polyline (l) line",
        "ignored 1 point (p) line",
    ]
    assert_array_equal(d["vertices"], [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]])
    assert_array_equal(d["vertex_colors"], [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0], [128, 128, 128]])
    assert_array_equal(d["face_offsets"], [0, 4, 7, 10, 13, 16])
    assert_array_equal(d["face_indices"], [0, 3, 2, 1, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4])
    assert_array_equal(d["texcoords"], [[0, 0, 0], [1, 0, 0.5], [1, 1, 0], [0, 1, 0]])
    assert_array_equal(d["corner_texcoords"], [0, 3, 2, 1, -1, -1, -1, 1, 2, 3, -1, -1, -1, -1, -1, -1])
    assert_array_equal(d["normals"], [[0, 0, -1], [0, -1, 1], [1, 0, 1]])
    assert_array_equal(d["corner_normals"], [0, 0, 0, 0, 1, 1, 1] + [-1] * 9)
    assert d["tags"] == ["t crease 2/1/0 0 1 1.5", "t interpolateboundary 1/0/0 2"]


def test_obj_line_endings_and_bom(tmp_path):
    body = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    expected = read_bytes(body.encode(), "obj")
    for variant in (body.replace("\n", "\r\n"), body.replace("\n", "\r"), "\ufeff" + body, body.rstrip("\n")):
        d = read_bytes(variant.encode(), "obj")
        assert_array_equal(d["vertices"], expected["vertices"])
        assert_array_equal(d["face_indices"], [0, 1, 2])


def read_bytes(data, fmt, weld=False):
    return io._mesh_dict(_core.io.read_mesh_bytes(data, fmt, weld, "mem." + fmt))


def test_obj_w_and_partial_colours():
    d = read_bytes(b"v 0 0 0 1\nv 1 0 0 0.5\nv 0 1 0 1 0 0\nf 1 2 3\n", "obj")
    assert "vertex_colors" not in d
    assert d["warnings"] == [
        "ignored the colours of 1 of 3 'v' lines (colours are kept only when every vertex has one)"
    ]
    d = read_bytes(b"v 0 0 0 10 20 300\nv 1 0 0 1 2 3\nv 0 1 0 0 0 0\nf 1 2 3\n", "obj")
    assert_array_equal(d["vertex_colors"], [[10, 20, 255], [1, 2, 3], [0, 0, 0]])  # > 1: 0-255 values


def test_off_features():
    d = read(DATA / "io_colored.off")
    assert_array_equal(d["vertex_colors"][:, 3], [255, 128, 0, 40, 4])
    assert d["warnings"] == ["ignored the colours of 2 faces"]
    d = read(DATA / "io_normals.off")
    assert_array_equal(d["vertex_normals"][3], [0.6, 0, 0.8])
    # float colours in [0, 1], counts on the header line, trailing content
    d = read_bytes(b"COFF 3 1 0\n0 0 0 1 0 0\n1 0 0 0 0.5 0\n0 1 0 0 0 1\n3 0 1 2\n\n1 2 3\n", "off")
    assert_array_equal(d["vertex_colors"], [[255, 0, 0], [0, 128, 0], [0, 0, 255]])
    assert d["warnings"] == ["ignored 1 line after the last face"]


def test_ply_features():
    d = read(DATA / "io_colored.ply")
    assert_array_equal(d["vertices"][3], [np.float32(0.1), np.float32(0.7), 0])  # float32 as declared
    assert_array_equal(d["vertex_colors"], [[255, 0, 0, 255], [0, 255, 0, 128], [0, 0, 255, 64], [7, 8, 9, 0]])
    assert d["warnings"] == [
        "ignored PLY element 'edge' (1 row)",
        "ignored PLY vertex properties 'quality'",
        "ignored PLY face properties 'flags', 'texcoord'",
    ]
    d = read(DATA / "io_mixed_be.ply")
    assert_array_equal(
        d["vertices"], [[0.1, 0.25, -3], [1, -0.5, 2], [2.5, 1.5, 0], [-1e-300, 3, 32767], [1e300, -2, -32768]]
    )
    assert_array_equal(np.diff(d["face_offsets"]), [3, 4, 5])
    assert_array_equal(d["face_indices"], [0, 1, 2, 0, 2, 3, 4, 4, 3, 2, 1, 0])
    assert_array_equal(d["vertex_colors"][3], [1, 2, 3])


@pytest.mark.parametrize(
    "ply_type,fmt",
    [
        (t, f)
        for t in (
            "char",
            "uchar",
            "short",
            "ushort",
            "int",
            "uint",
            "float",
            "double",
            "int8",
            "uint8",
            "int16",
            "uint16",
            "int32",
            "uint32",
            "float32",
            "float64",
        )
        for f in ("<", ">", "ascii")
    ],
)
def test_ply_every_scalar_type(ply_type, fmt):
    code = {
        "char": "b",
        "uchar": "B",
        "short": "h",
        "ushort": "H",
        "int": "i",
        "uint": "I",
        "float": "f",
        "double": "d",
    }
    alias = {
        "int8": "char",
        "uint8": "uchar",
        "int16": "short",
        "uint16": "ushort",
        "int32": "int",
        "uint32": "uint",
        "float32": "float",
        "float64": "double",
    }
    c = code[alias.get(ply_type, ply_type)]
    verts = [(0, 1, 2), (3, 4, 5), (6, 7, 100)]
    name = "ascii" if fmt == "ascii" else ("binary_little_endian" if fmt == "<" else "binary_big_endian")
    header = (
        f"ply\nformat {name} 1.0\nelement vertex 3\nproperty {ply_type} x\nproperty {ply_type} y\n"
        f"property {ply_type} z\nproperty {ply_type} extra\nelement face 1\n"
        f"property list {ply_type if c not in 'fd' else 'uchar'} {ply_type} vertex_indices\nend_header\n"
    )
    if fmt == "ascii":
        body = "".join(f"{x} {y} {z} 9\n" for x, y, z in verts) + "3 2 1 0\n"
        data = header.encode() + body.encode()
    else:
        cc = c if c not in "fd" else "B"
        body = b"".join(struct.pack(fmt + c * 4, x, y, z, 9) for x, y, z in verts)
        body += struct.pack(fmt + cc + c * 3, 3, 2, 1, 0)
        data = header.encode() + body
    d = read_bytes(data, "ply")
    assert_array_equal(d["vertices"], verts)
    assert_array_equal(d["face_indices"], [2, 1, 0])
    assert d["warnings"] == ["ignored PLY vertex properties 'extra'"]


def test_stl_detection(tmp_path):
    d = read(DATA / "io_solid_header_binary.stl")  # binary with a header starting "solid"
    assert d["vertices"].shape == (6, 3)
    d = read(DATA / "io_tetra_ascii.stl")
    assert d["vertices"].shape == (12, 3) and len(d["face_offsets"]) == 5
    # binary with trailing bytes
    data = (DATA / "io_solid_header_binary.stl").read_bytes()
    d = read_bytes(data[:80].replace(b"solid", b"SOLID") + data[80:] + b"\0\0\0", "stl")
    assert d["warnings"] == ["ignored 3 bytes after the last facet"]
    # ascii facets with more than 3 vertices stay polygons
    quad = (
        b"solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\n"
        b"endloop\nendfacet\nendsolid q\n"
    )
    d = read_bytes(quad, "stl")
    assert_array_equal(d["face_offsets"], [0, 4])


def test_weld_merges_negative_zero_and_keeps_first_attributes():
    data = (
        b"ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
        b"property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 1\n"
        b"property list uchar int vertex_indices\nend_header\n"
        b"0 0 0 1 1 1\n-0 0 -0 2 2 2\n1 0 0 3 3 3\n0 1 0 4 4 4\n3 1 2 3\n"
    )
    d = read_bytes(data, "ply", weld=True)
    assert_array_equal(d["vertices"], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert_array_equal(d["face_indices"], [0, 1, 2])
    assert_array_equal(d["vertex_colors"], [[1, 1, 1], [3, 3, 3], [4, 4, 4]])


def test_read_bytes_equals_read_file():
    for path in OWN_FILES:
        a, b = read(path), read_bytes(path.read_bytes(), path.suffix[1:])
        assert_array_equal(a["vertices"], b["vertices"]) and assert_array_equal(a["face_indices"], b["face_indices"])


def test_format_argument(tmp_path):
    src = DATA / "io_normals.off"
    p = tmp_path / "mesh.data"
    p.write_bytes(src.read_bytes())
    with pytest.raises(MeshFormatError, match=r"mesh\.data: cannot tell the mesh format from the file name"):
        io.read_arrays(p)
    assert read(p, format="OFF")["vertices"].shape == (4, 3)
    with pytest.raises(ValueError, match=r"unknown mesh format 'xyz'"):
        io.read_arrays(p, format="xyz")
    with pytest.raises(MeshFormatError, match=r"cannot read: it is a directory"):
        io.read_arrays(tmp_path, format="obj")


# ------------------------------------------------------------------ bad files


def expect_error(tmp_path, name, content, reason, line=None, byte=None):
    """Reading `content` as file `name` raises MeshFormatError naming the file, the position and the reason."""
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    where = re.escape(name)
    if line is not None:
        where += f":{line}"
    if byte is not None:
        where += rf" \(byte {byte}\)"
    with pytest.raises(MeshFormatError, match=where + ": " + reason) as info:
        io.read_arrays(path)
    e = info.value
    assert e.path == str(path) and e.line == line and e.byte_offset == byte
    assert re.search(reason, e.reason)
    return e


def test_missing_file(tmp_path):
    with pytest.raises(MeshFormatError, match=r"nope\.obj: cannot open file: No such file or directory") as info:
        io.read_arrays(tmp_path / "nope.obj")
    assert info.value.line is None and info.value.byte_offset is None


@pytest.mark.parametrize("ext", ["obj", "off", "ply", "stl"])
def test_empty_file(tmp_path, ext):
    expect_error(tmp_path, f"empty.{ext}", b"", "empty file", byte=0)


def test_truncated_binary_stl(tmp_path):
    good = (DATA / "io_solid_header_binary.stl").read_bytes()
    head = b"binary".ljust(80) + struct.pack("<I", 10)
    expect_error(
        tmp_path,
        "trunc.stl",
        head + good[84:],
        re.escape(
            "truncated binary STL: the header declares 10 facets, which need 84 + 50 * 10 = 584 bytes, "
            "but the file has 184 bytes (room for 2 complete facets)"
        ),
        byte=80,
    )
    # the same with a header that starts with "solid"
    expect_error(
        tmp_path, "trunc2.stl", good[:-7], re.escape("truncated binary STL: the header declares 2 facets"), byte=80
    )
    expect_error(
        tmp_path,
        "short.stl",
        b"\x01" * 40,
        re.escape("truncated binary STL: the file has 40 bytes, less than the 84-byte header"),
        byte=40,
    )


def test_truncated_binary_ply(tmp_path):
    src = read(DATA / "io_colored.ply")
    io.write_arrays(src, tmp_path / "full.ply", binary=True)
    data = (tmp_path / "full.ply").read_bytes()
    header_end = data.index(b"end_header\n") + len(b"end_header\n")
    vertex_line = data[:header_end].count(b"\n", 0, data.index(b"element vertex")) + 1
    row = 3 * 4 + 3 * 4 + 4  # float xyz, float normals, rgba
    expect_error(
        tmp_path,
        "cut_vertices.ply",
        data[: header_end + 2 * row + 5],
        re.escape(
            f"truncated binary PLY: element 'vertex' declares 4 rows of {row} bytes "
            f"({4 * row} bytes from byte {header_end}), but the file has {header_end + 2 * row + 5} "
            "bytes, room for 2 rows"
        ),
        line=vertex_line,
        byte=header_end,
    )
    cut = len(data) - 3
    last_row = len(data) - (1 + 3 * 4)
    expect_error(
        tmp_path,
        "cut_faces.ply",
        data[:cut],
        re.escape(
            f"truncated binary PLY: element 'face' row 1 lists 3 values of 4 bytes from byte "
            f"{last_row + 1} but the file ends at byte {cut}"
        ),
        byte=last_row,
    )


def test_face_index_out_of_range(tmp_path):
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n# a comment\nf 1 2 9\n"
    expect_error(
        tmp_path,
        "bad.obj",
        obj,
        re.escape("face refers to vertex 9 but only 3 are defined up to this line"),
        line=5,
        byte=obj.index("9"),
    )
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n"
    expect_error(
        tmp_path,
        "bad_rel.obj",
        obj,
        re.escape("face refers to relative vertex -4 but only 3 are defined"),
        line=4,
        byte=obj.index("-4"),
    )
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n"
    expect_error(
        tmp_path,
        "bad_vt.obj",
        obj,
        re.escape("face refers to texture coordinate 1 but only 0 are defined"),
        line=4,
        byte=obj.index("/1") + 1,
    )
    expect_error(
        tmp_path,
        "zero.obj",
        "v 0 0 0\nf 0 1 1\n",
        re.escape("vertex index 0 is invalid (OBJ indices start at 1)"),
        line=2,
        byte=10,
    )
    off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"
    expect_error(
        tmp_path,
        "bad.off",
        off,
        re.escape("face 0 refers to vertex 7 but there are only 3 vertices"),
        line=6,
        byte=off.index("7"),
    )
    ply = (
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"
    )
    expect_error(
        tmp_path,
        "bad.ply",
        ply,
        re.escape("face 0 refers to vertex -1 but there are only 3 vertices"),
        line=13,
        byte=ply.index("-1"),
    )
    header = ply[: ply.index("end_header\n") + 11].replace("ascii", "binary_little_endian").encode()
    body = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 3)
    expect_error(
        tmp_path,
        "bad_bin.ply",
        header + body,
        re.escape("face 0 refers to vertex 3 but there are only 3 vertices"),
        byte=len(header) + 36 + 1 + 8,
    )


def test_nan_and_inf_coordinates(tmp_path):
    obj = "v 0 0 0\nv 0 nan 0\n"
    expect_error(
        tmp_path, "nan.obj", obj, re.escape("vertex 1 has a non-finite coordinate 'nan'"), line=2, byte=obj.index("nan")
    )
    expect_error(
        tmp_path, "inf.obj", "v 1e999 0 0\n", re.escape("vertex 0 has a non-finite coordinate '1e999'"), line=1, byte=2
    )
    off = "OFF\n3 0 0\n0 0 0\n1 -inf 0\n0 1 0\n"
    expect_error(
        tmp_path,
        "inf.off",
        off,
        re.escape("vertex 1 has a non-finite coordinate '-inf'"),
        line=4,
        byte=off.index("-inf"),
    )
    ply = (
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
        "end_header\n0 0 NaN\n"
    )
    expect_error(
        tmp_path, "nan.ply", ply, re.escape("vertex 0 has a non-finite coordinate 'NaN'"), line=8, byte=ply.index("NaN")
    )
    header = ply[: ply.index("end_header\n") + 11].replace("ascii", "binary_big_endian").encode()
    expect_error(
        tmp_path,
        "nan_bin.ply",
        header + struct.pack(">3f", 0, float("inf"), 0),
        re.escape("vertex 0 has a non-finite coordinate inf"),
        byte=len(header) + 4,
    )
    stl = b"x".ljust(80) + struct.pack("<I", 1) + struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, float("nan"), 0, 0)
    expect_error(
        tmp_path, "nan.stl", stl, re.escape("facet 0 vertex 2 has a non-finite coordinate nan"), byte=84 + 12 + 28
    )
    stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 inf 0\n"
    expect_error(
        tmp_path,
        "nan_ascii.stl",
        stl,
        re.escape("facet 0 has a non-finite coordinate 'inf'"),
        line=4,
        byte=stl.index("inf"),
    )


def test_non_numeric_token(tmp_path):
    obj = "v 0 0 0\nv 1 0x 0\n"
    expect_error(
        tmp_path, "token.obj", obj, re.escape("non-numeric token '0x' in a 'v' line"), line=2, byte=obj.index("0x")
    )
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 three\n"
    expect_error(
        tmp_path,
        "token_f.obj",
        obj,
        re.escape("non-numeric vertex index 'three' in face corner 'three'"),
        line=4,
        byte=obj.index("three"),
    )
    off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 zero\n3 0 1 2\n"
    expect_error(
        tmp_path, "token.off", off, re.escape("non-numeric token 'zero' in vertex 2"), line=5, byte=off.index("zero")
    )
    off = "OFF\nthree 1 0\n"
    expect_error(tmp_path, "count.off", off, re.escape("bad vertex count 'three'"), line=2, byte=4)
    ply = (
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
        "end_header\n0 0 1,5\n"
    )
    expect_error(
        tmp_path, "token.ply", ply, re.escape("non-numeric token '1,5' for property 'z'"), line=8, byte=ply.index("1,5")
    )
    stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 1 two\n"
    expect_error(
        tmp_path, "token.stl", stl, re.escape("non-numeric token 'two' in a vertex line"), line=4, byte=stl.index("two")
    )
    expect_error(
        tmp_path,
        "header.ply",
        "ply\nformat ascii 1.0\nelement vertex many\n",
        re.escape("bad element count 'many' for element 'vertex'"),
        line=3,
        byte=36,
    )
    expect_error(
        tmp_path,
        "binary.obj",
        "v 0 0 0\n\x01\x02garbage\n",
        re.escape(r"not an OBJ file: binary data '\x01\x02garbage'"),
        line=2,
        byte=8,
    )


def test_header_declares_more_than_present(tmp_path):
    off = "OFF\n# counts\n10 0 0\n0 0 0\n1 0 0\n0 1 0\n"
    expect_error(
        tmp_path,
        "lies.off",
        off,
        re.escape("the header declares 10 vertices but the file holds only 3"),
        line=3,
        byte=off.index("10"),
    )
    off = "OFF 3 5 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    expect_error(
        tmp_path,
        "lies_faces.off",
        off,
        re.escape("the header declares 5 faces but the file holds only 1"),
        line=1,
        byte=0,
    )
    ply = (
        "ply\nformat ascii 1.0\nelement vertex 10\nproperty float x\nproperty float y\nproperty float z\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n"
    )
    expect_error(
        tmp_path,
        "lies.ply",
        ply,
        re.escape("element 'vertex' declares 10 rows but the file ends after 3"),
        line=3,
        byte=ply.index("element vertex"),
    )
    header = ply[: ply.index("end_header\n") + 11].replace("ascii", "binary_little_endian")
    header = header.replace("vertex 10", "vertex 4000000000")
    body = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    expect_error(
        tmp_path,
        "huge.ply",
        header.encode() + body,
        re.escape("element 'vertex' declares 4000000000 rows, more than 2^31 - 1"),
        line=3,
        byte=header.index("element vertex"),
    )
    header = header.replace("vertex 4000000000", "vertex 2000000000")
    expect_error(
        tmp_path,
        "big.ply",
        header.encode() + body,
        re.escape(
            "truncated binary PLY: element 'vertex' declares 2000000000 rows of 12 bytes "
            f"(24000000000 bytes from byte {len(header)}), but the file has {len(header) + 36} bytes, "
            "room for 3 rows"
        ),
        line=3,
        byte=len(header),
    )


def test_faces_with_fewer_than_three_corners(tmp_path):
    obj = "v 0 0 0\nv 1 0 0\nf 1 2\n"
    expect_error(tmp_path, "two.obj", obj, re.escape("face 0 has 2 corners (at least 3 needed)"), line=3, byte=16)
    off = "OFF\n2 1 0\n0 0 0\n1 0 0\n2 0 1\n"
    expect_error(
        tmp_path,
        "two.off",
        off,
        re.escape("face 0 has 2 corners (at least 3 needed)"),
        line=5,
        byte=off.rindex("2 0 1"),
    )
    ply = (
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n2 0 1\n"
    )
    expect_error(
        tmp_path,
        "two.ply",
        ply,
        re.escape("face 0 has 2 corners (at least 3 needed)"),
        line=12,
        byte=ply.rindex("2 0 1"),
    )
    expect_error(
        tmp_path,
        "two.stl",
        "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n",
        re.escape("facet 0 has 2 vertices (at least 3 needed)"),
        line=2,
        byte=8,
    )


def test_write_errors(tmp_path):
    v = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"STL holds only triangles, but face 1 has 4 corners"):
        io.write_arrays(
            {"vertices": np.zeros((4, 3)), "face_offsets": [0, 3, 7], "face_indices": [0, 1, 2, 0, 1, 2, 3]},
            tmp_path / "q.stl",
        )
    with pytest.raises(ValueError, match=r"face 0 refers to vertex 5 but there are only 3 vertices"):
        io.write_arrays({"vertices": v, "faces": np.array([[0, 1, 5]])}, tmp_path / "x.obj")
    with pytest.raises(ValueError, match=r"vertex 1 has a non-finite coordinate"):
        io.write_arrays({"vertices": [[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]]}, tmp_path / "x.off")
    with pytest.raises(ValueError, match=r"beyond the range of binary STL's 32-bit floats"):
        io.write_arrays(
            {"vertices": [[0, 0, 0], [1e300, 0, 0], [0, 1, 0]], "faces": np.array([[0, 1, 2]])}, tmp_path / "x.stl"
        )
    with pytest.raises(MeshFormatError, match=r"cannot open for writing"):
        io.write_arrays({"vertices": v, "faces": np.array([[0, 1, 2]])}, tmp_path / "no" / "such" / "dir.obj")


# ------------------------------------------------------------------ Mesh level


def test_load_and_save_mesh(tmp_path):
    mesh = io.load(DATA / "io_features.obj")
    assert isinstance(mesh, shapekit.Mesh)
    assert mesh.n_vertices == 5 and mesh.n_faces == 5
    assert mesh.attributes["tags"] == ["t crease 2/1/0 0 1 1.5", "t interpolateboundary 1/0/0 2"]
    io.save(mesh, tmp_path / "out.obj")
    back = read(tmp_path / "out.obj")
    assert_array_equal(back["corner_texcoords"], mesh.attributes["corner_texcoords"])
    mesh.save(tmp_path / "out.ply")
    assert_array_equal(read(tmp_path / "out.ply")["vertices"], mesh.vertices)


@pytest.mark.parametrize("name", ["truck.obj", "cow.obj", "teapot.obj"])
def test_save_keeps_file_numbering_of_split_meshes(name, tmp_path):
    path = shared_path("meshes", name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mesh = io.load(path)
    src = read(path)
    io.save(mesh, tmp_path / "out.ply")
    back = read(tmp_path / "out.ply")
    assert_array_equal(back["vertices"], src["vertices"])
    assert_array_equal(back["face_indices"], src["face_indices"])


def test_load_weld_and_nonmanifold(tmp_path):
    mesh = io.load(shared_path("meshes", "cube1Binary.stl"), weld=True, on_nonmanifold="raise")
    assert mesh.n_vertices == 7526 and mesh.n_faces == 15048
    with pytest.raises(shapekit.NonManifoldError):
        io.load(shared_path("meshes", "truck.obj"), on_nonmanifold="raise")


def test_save_warns_about_what_the_format_cannot_hold(tmp_path):
    mesh = io.load(DATA / "io_colored.ply")
    with pytest.warns(
        MeshFormatWarning, match=r"STL cannot store vertex_normals, vertex_colors; not written"
    ) as record:
        io.save(mesh, tmp_path / "out.stl")
    assert record[0].filename == __file__
    mesh = io.load(DATA / "io_features.obj")
    with pytest.warns(
        MeshFormatWarning,
        match=r"PLY cannot store texcoords, corner_texcoords, normals, "
        r"corner_normals, tags; not written",
    ):
        io.save(mesh, tmp_path / "out.ply")
    with pytest.warns(MeshFormatWarning, match=r"OBJ cannot store the alpha channel of vertex_colors"):
        io.save(io.load(DATA / "io_colored.ply"), tmp_path / "out.obj")


# ------------------------------------------------------------------ speed


@pytest.mark.slow
def test_load_speed():
    path = shared_path("meshes", "armadillo.obj")
    best = min(_timed(lambda: _core.io.read_mesh(str(path), "", False)) for _ in range(5))
    assert best < 0.25, f"armadillo.obj took {best * 1000:.0f} ms"  # ~20 ms on one core; generous for busy machines


def _timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def test_split_uv_seams_matches_a_uv_splitting_loader():
    trimesh = pytest.importorskip("trimesh")
    path = Path(__file__).parent / "data" / "spot_control_mesh.obj"
    stored = shapekit.load(path)
    split = shapekit.load(path, split_uv_seams=True)
    with pytest.warns(UserWarning, match="split"):  # seams leave a few pinch vertices
        split.halfedges
    peer = trimesh.load(path, process=False)
    assert stored.n_vertices == 188 and split.n_stored_vertices == len(peer.vertices) == 267
    n = split.n_stored_vertices
    np.testing.assert_array_equal(split.vertices[:n], stored.vertices[split.attributes["source_vertex"][:n]])
    np.testing.assert_array_equal(split.vertices, stored.vertices[split.attributes["source_vertex"]])  # copies too
    assert {tuple(p) for p in split.vertices[:n]} == {tuple(p) for p in peer.vertices}
    # Each corner's vertex now carries exactly that corner's texture coordinate.
    corner_uv = stored.attributes["texcoords"][stored.attributes["corner_texcoords"]]
    np.testing.assert_array_equal(split.attributes["vertex_texcoords"][split.stored_faces().indices], corner_uv)
    assert split.topology().n_faces == stored.topology().n_faces


# ------------------------------------------------------------------ STL welding on load


@pytest.mark.parametrize("binary", [True, False], ids=["binary", "ascii"])
def test_closed_stl_loads_closed(tmp_path, binary):
    from shapekit.primitives import icosphere, torus

    for original in (icosphere(3), torus(1.0, 0.3, 24)):
        path = tmp_path / "part.stl"
        io.save(original, path, binary=binary)
        loaded = io.load(path)
        want, got = original.topology(), loaded.topology()
        assert got.is_closed and got.is_edge_manifold and got.is_vertex_manifold
        for field in ("n_vertices", "n_edges", "n_faces", "n_components", "genus", "n_boundary_loops"):
            assert getattr(got, field) == getattr(want, field), field
        # the same positions (to float32 for binary STL) and the same triangles, by position
        expected = original.vertices.astype(np.float32).astype(np.float64) if binary else original.vertices
        assert_array_equal(np.sort(loaded.vertices, axis=0), np.sort(expected, axis=0))
        soup = io.load(path, weld=False)
        assert soup.n_vertices == 3 * original.n_faces and not soup.topology().is_closed
        assert read(path)["vertices"].shape == (3 * original.n_faces, 3)  # read_arrays: as stored
        assert_array_equal(loaded.vertices[loaded.stored_faces().indices], soup.vertices)


def test_weld_default_only_welds_stl(tmp_path):
    # two bit-identical vertices in an OBJ stay two: only STL is welded unless weld=True
    path = tmp_path / "twice.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 0\nf 1 2 3\nf 4 3 2\n")
    assert io.load(path).n_vertices == 4
    assert io.load(path, weld=True).n_vertices == 3


# ------------------------------------------------------------------ error types


def test_missing_file_and_directory_error_types(tmp_path):
    for reader in (io.read_arrays, io.load):
        with pytest.raises(FileNotFoundError, match=r"nope\.obj: cannot open file: No such file or directory") as info:
            reader(tmp_path / "nope.obj")
        e = info.value
        assert isinstance(e, MeshFormatError) and e.errno == errno.ENOENT and e.filename == str(tmp_path / "nope.obj")
        assert e.path == str(tmp_path / "nope.obj") and e.line is None and e.byte_offset is None
        folder = tmp_path / "folder.obj"
        folder.mkdir(exist_ok=True)
        with pytest.raises(IsADirectoryError, match=r"folder\.obj: cannot read: it is a directory") as info:
            reader(folder)
        assert isinstance(info.value, MeshFormatError)
    bad = tmp_path / "bad.off"
    bad.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(MeshFormatError) as info:
        io.load(bad)
    assert not isinstance(info.value, OSError)  # a bad file is not an operating-system error
    # the errors survive pickling (batch workers send them between processes)
    import pickle

    with pytest.raises(FileNotFoundError) as info:
        io.load(tmp_path / "nope.obj")
    again = pickle.loads(pickle.dumps(info.value))
    assert type(again) is type(info.value) and str(again) == str(info.value) and again.errno == errno.ENOENT


def test_volume_and_point_cloud_readers_share_the_file_checks(tmp_path):
    from shapekit import pointcloud, volume

    with pytest.raises(FileNotFoundError, match="cannot open file"):
        volume.load(tmp_path / "nope.vdb")
    with pytest.raises(FileNotFoundError, match="cannot open file"):
        pointcloud.load(tmp_path / "nope.xyz")
    with pytest.raises(IsADirectoryError):
        volume.load(tmp_path)
    (tmp_path / "d.xyz").mkdir()
    with pytest.raises(IsADirectoryError):
        pointcloud.load(tmp_path / "d.xyz")


# ------------------------------------------------------------------ formats through meshio

# A square pyramid (a quad and four triangles) and a separate triangle.
MIXED_VERTICES = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1], [3, 0, 0], [4, 0, 0], [3, 1, 0.25]], float
)
MIXED_FACES = [[0, 3, 2, 1], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [5, 6, 7]]


@pytest.mark.parametrize(
    "ext,file_format,reader", [(".vtk", "vtk", "vtk"), (".vtu", "vtu", "vtu"), (".msh", "gmsh22", "gmsh")]
)
def test_meshio_formats_load_to_the_same_arrays(tmp_path, ext, file_format, reader):
    meshio = pytest.importorskip("meshio")
    path = tmp_path / f"mixed{ext}"
    triangles = np.array([f for f in MIXED_FACES if len(f) == 3])
    quads = np.array([f for f in MIXED_FACES if len(f) == 4])
    kwargs = {"binary": False} if file_format == "gmsh22" else {}
    meshio.write(
        path, meshio.Mesh(MIXED_VERTICES, [("quad", quads), ("triangle", triangles)]), file_format=file_format, **kwargs
    )
    peer = meshio.read(path)
    expected = np.concatenate([np.asarray(b.data).reshape(-1) for b in peer.cells])
    data = read(path)
    assert_array_equal(data["vertices"], np.asarray(peer.points, float))
    assert_array_equal(data["face_indices"], expected)
    assert_array_equal(np.diff(data["face_offsets"]), [4] + [3] * 5)
    mesh = io.load(path)
    assert_array_equal(mesh.vertices, MIXED_VERTICES)
    assert_array_equal(mesh.stored_faces().indices, expected)
    assert mesh.topology().n_faces == 6 and mesh.topology().n_components == 2 and not mesh.split
    assert_array_equal(read(path, format=reader)["face_indices"], expected)  # format= names a meshio format


def test_meshio_errors(tmp_path, monkeypatch):
    pytest.importorskip("meshio")
    broken = tmp_path / "broken.vtk"
    broken.write_text("# vtk DataFile Version 4.2\nnot really\n")
    with pytest.raises(MeshFormatError, match=r"broken\.vtk: meshio could not read it as vtk: ") as info:
        io.load(broken)
    assert info.value.path == str(broken)
    with pytest.raises(
        MeshFormatError,
        match=r"x\.foo: cannot tell the mesh format from the file name \('\.foo'\): "
        r"shapekit reads \.obj, \.off, \.stl, \.ply itself and through meshio .*\.vtk",
    ):
        io.load(tmp_path / "x.foo")
    with pytest.raises(FileNotFoundError):
        io.load(tmp_path / "missing.vtu")
    monkeypatch.setitem(sys.modules, "meshio", None)  # as if meshio were not installed
    with pytest.raises(
        MeshFormatError,
        match=r"broken\.vtk: cannot read '\.vtk' files: shapekit reads \.obj, \.off, "
        r"\.stl, \.ply itself and other formats through meshio, which is not "
        r"installed \(pip install meshio\)",
    ):
        io.load(broken)


# ------------------------------------------------------------------ OFF records over several lines


def test_off_faces_may_span_lines():
    text = (
        "OFF\n7 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 1.5 0\n2 0 0\n2 1 0\n"
        "5 0 1\n  2 4\n 3\n"  # a pentagon over three lines
        "3 1 5 # a comment inside the record\n6\n"
        "4 1 5 6 2 255 0 0\n"
    )  # colour after the indices, on their line
    d = read_bytes(text.encode(), "off")
    assert_array_equal(d["face_offsets"], [0, 5, 8, 12])
    assert_array_equal(d["face_indices"], [0, 1, 2, 4, 3, 1, 5, 6, 1, 5, 6, 2])
    assert d["warnings"] == ["ignored the colours of 1 face"]
    with tempfile.TemporaryDirectory() as tmp:  # the reference reader reads it the same way
        path = Path(tmp) / "wrapped.off"
        path.write_text(text)
        ref = reference.read_off(path)
        assert_array_equal(ref["indices"], d["face_indices"])
        assert_array_equal(ref["offsets"], d["face_offsets"])


def test_off_vertices_may_span_lines():
    text = "COFF\n3 1 0\n0 0\n0 255 0 0\n1\n0\n0 0 255 0\n0 1 0 0 0 255 128\n3 0 1 2\n"
    d = read_bytes(text.encode(), "off")
    assert_array_equal(d["vertices"], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert_array_equal(d["vertex_colors"], [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 128]])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "wrapped.off"
        path.write_text(text)
        assert_array_equal(reference.read_off(path)["vertices"], d["vertices"])


def test_off_wrapped_faces_read_as_written(tmp_path):
    rng = np.random.default_rng(1)
    v = rng.random((30, 3))
    sizes = rng.integers(3, 9, 40)
    faces = [rng.choice(30, k, replace=False) for k in sizes]
    lines = ["OFF", f"30 {len(faces)} 0"] + [" ".join(repr(float(x)) for x in p) for p in v]
    for i, face in enumerate(faces):  # break each record somewhere, never where the next one starts
        tokens = [str(len(face))] + [str(x) for x in face]
        cut = 1 + i % len(tokens)
        lines += [" ".join(tokens[:cut]), " ".join(tokens[cut:])] if cut < len(tokens) else [" ".join(tokens)]
    path = tmp_path / "wrapped.off"
    path.write_text("\n".join(lines) + "\n")
    d = read(path)
    assert_array_equal(d["vertices"], v)
    assert_array_equal(d["face_indices"], np.concatenate(faces))
    assert_array_equal(np.diff(d["face_offsets"]), sizes)
    ref = reference.read_off(path)
    assert_array_equal(ref["indices"], d["face_indices"])
    assert_array_equal(ref["offsets"], d["face_offsets"])


def test_off_spanning_face_errors_keep_file_and_line(tmp_path):
    off = "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 1\n2 9\n"
    expect_error(
        tmp_path,
        "far.off",
        off,
        re.escape("face 0 refers to vertex 9 but there are only 4 vertices"),
        line=8,
        byte=off.index("9\n"),
    )
    off = "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 1\n2\n"
    expect_error(
        tmp_path,
        "short.off",
        off,
        re.escape("face 0 declares 4 corners but lists only 3 vertex indices before the end of the file"),
        line=7,
        byte=off.index("4 0 1"),
    )
    off = "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 1\nx 2\n"
    expect_error(
        tmp_path, "token.off", off, re.escape("non-integer vertex index 'x' in face 0"), line=8, byte=off.index("x")
    )
    off = "OFF\n2 0 0\n0 0 0\n1\n-inf 0\n"
    expect_error(
        tmp_path,
        "inf.off",
        off,
        re.escape("vertex 1 has a non-finite coordinate '-inf'"),
        line=5,
        byte=off.index("-inf"),
    )
    off = "OFF\n2 0 0\n0 0 0\n1 0\n"
    expect_error(
        tmp_path,
        "end.off",
        off,
        re.escape("vertex 1 needs at least 3 numbers (x y z), got 2"),
        line=4,
        byte=off.index("1 0"),
    )
    off = "COFF\n1 0 0\n0 0 0\n"
    expect_error(
        tmp_path,
        "colour.off",
        off,
        re.escape("vertex 0 needs 3 or 4 colour values (r g b [a]) after its 3 coordinates, got 0"),
        line=3,
        byte=off.index("0 0 0"),
    )


# ------------------------------------------------------------------ regular files only

_SPECIAL_FILES_SCRIPT = r"""
import os, sys, warnings
import shapekit
from shapekit import io, pointcloud, volume
from shapekit.errors import MeshFormatError
folder = sys.argv[1]
fifo_obj, fifo_vtk, fifo_xyz, fifo_vdb = (os.path.join(folder, n) for n in ("f.obj", "f.vtk", "f.xyz", "f.vdb"))
for p in (fifo_obj, fifo_vtk, fifo_xyz, fifo_vdb):
    os.mkfifo(p)
calls = [lambda: io.load(fifo_obj), lambda: io.read_arrays(fifo_obj), lambda: io.load(fifo_vtk),
         lambda: pointcloud.load(fifo_xyz), lambda: volume.load(fifo_vdb), lambda: volume.grid_names(fifo_vdb),
         lambda: io.load("/dev/zero", format="obj"), lambda: io.read_arrays("/dev/null", format="stl")]
for call in calls:
    try:
        call()
    except MeshFormatError as error:
        print(type(error).__name__, error)
"""


def test_fifos_and_devices_are_refused_at_once(tmp_path):
    done = subprocess.run(
        [sys.executable, "-c", _SPECIAL_FILES_SCRIPT, str(tmp_path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 8, done.stdout
    for line, name in zip(lines[:6], ["f.obj", "f.obj", "f.vtk", "f.xyz", "f.vdb", "f.vdb"]):
        assert line.startswith("MeshFormatError ") and f"{name}: cannot read: it is a FIFO, not a regular file" in line
    assert "/dev/zero: cannot read: it is a character device, not a regular file" in lines[6]
    assert "/dev/null: cannot read: it is a character device, not a regular file" in lines[7]


# ------------------------------------------------------------------ path arguments


def test_paths_with_nul_are_refused(tmp_path):
    from shapekit import pointcloud, volume

    victim = tmp_path / "victim"
    victim.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    before = victim.read_bytes()
    mesh = shapekit.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    nul = str(victim) + "\0.obj"
    for call in (
        lambda: io.load(nul),
        lambda: io.read_arrays(nul),
        lambda: io.load(os.fsencode(nul)),
        lambda: io.save(mesh, nul),
        lambda: pointcloud.load(str(victim) + "\0.xyz"),
        lambda: volume.load(str(victim) + "\0.vdb"),
        lambda: volume.sphere(1.0, voxel_size=0.25).save(str(victim) + "\0.vdb"),
        lambda: shapekit.save_png(str(victim) + "\0.png", np.zeros((2, 2))),
    ):
        with pytest.raises(ValueError, match="contains a NUL byte"):
            call()
    # the core refuses them too, for callers that reach it directly
    with pytest.raises(ValueError, match="contains a NUL byte"):
        _core.io.read_mesh(nul, "", False)
    assert victim.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["victim"]


def test_non_utf8_file_names(tmp_path):
    from shapekit import pointcloud, volume

    folder = os.fsencode(tmp_path)
    raw = os.path.join(folder, b"caf\xe9-\xff.obj")
    shown = os.fsdecode(raw)  # a str with surrogate escapes
    mesh = shapekit.Mesh(CUBE_V, CUBE_F)
    io.save(mesh, raw)
    assert os.path.exists(raw)
    for path in (raw, shown, Path(shown)):
        got = io.load(path)
        assert_array_equal(got.vertices, mesh.vertices)
        assert_array_equal(read(path)["face_indices"], mesh.stored_faces().indices)
    io.save(mesh, shown, "ply")  # the str form writes the same file
    assert read(raw, format="ply")["vertices"].shape == (8, 3)
    missing = os.path.join(folder, b"\xfe\xfd.stl")
    with pytest.raises(FileNotFoundError) as info:
        io.load(missing)
    assert info.value.path == os.fsdecode(missing) and os.fsdecode(missing) in str(info.value)
    bad = os.path.join(folder, b"\xfc.off")
    with open(bad, "wb") as f:
        f.write(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(MeshFormatError, match="face 0 refers to vertex 7") as info:
        io.load(os.fsdecode(bad))
    assert info.value.path == os.fsdecode(bad)
    cloud = pointcloud.PointCloud(CUBE_V)
    cloud.save(os.path.join(folder, b"\xe9.xyz"))
    assert_array_equal(pointcloud.load(os.fsdecode(os.path.join(folder, b"\xe9.xyz"))).points, CUBE_V)
    grid = volume.sphere(1.0, voxel_size=0.25)
    grid.save(os.path.join(folder, b"\xe9.vdb"))
    again = volume.load(os.fsdecode(os.path.join(folder, b"\xe9.vdb")))
    assert again.active_voxel_count == grid.active_voxel_count


# ------------------------------------------------------------------ writes replace the file atomically

CUBE_V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
CUBE_F = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])

# Fills the file-size limit during each save; prints one line per save: the exception or "saved".
_FULL_DISK_SCRIPT = r"""
import os, resource, signal, sys
import numpy as np
import shapekit
from shapekit import csg, pointcloud, primitives, volume
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)   # a failed write returns EFBIG instead of killing us
folder, limit = sys.argv[1], int(sys.argv[2])
mesh = primitives.icosphere(5)
triangles = mesh.stored_faces().indices.reshape(-1, 3)
noise = np.random.default_rng(0).integers(0, 256, (400, 400, 3), dtype=np.uint8)
saves = {
    "mesh.obj": lambda p: shapekit.save(mesh, p),
    "mesh.off": lambda p: shapekit.save(mesh, p),
    "mesh.ply": lambda p: shapekit.save(mesh, p, binary=True),
    "ascii.ply": lambda p: shapekit.save(mesh, p, binary=False),
    "mesh.stl": lambda p: shapekit.save(mesh, p, binary=True),
    "ascii.stl": lambda p: shapekit.save(mesh, p, binary=False),
    "cloud.xyz": lambda p: pointcloud.PointCloud(mesh.vertices).save(p),
    "cloud.ply": lambda p: pointcloud.PointCloud(mesh.vertices).save(p),
    "grid.vdb": lambda p: volume.sphere(1.0, voxel_size=0.01).save(p),
    "image.png": lambda p: shapekit.save_png(p, noise),
    "tree.json": lambda p: csg.Tree(csg.Primitive(mesh=mesh)).save(p),
}
resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
for name, save in saves.items():
    path = os.path.join(folder, name)
    try:
        save(path)
        print(name, "saved")
    except OSError as error:
        print(name, type(error).__name__, error.errno, error)
# the command line's writers: its exit code and its one-line message
from shapekit import cli
source = os.path.join(folder, "source.obj")
for name, argv in (("cli.vtk", ["convert", source, "-o"]), ("cli.vdb", ["voxelize", source, "--voxel-size", "0.01", "-o"])):
    print(name, "exit", cli.main(argv + [os.path.join(folder, name), "--no-progress"]))
"""


def test_a_failed_save_leaves_the_old_file_intact(tmp_path):
    pytest.importorskip("meshio")
    names = [
        "mesh.obj",
        "mesh.off",
        "mesh.ply",
        "ascii.ply",
        "mesh.stl",
        "ascii.stl",
        "cloud.xyz",
        "cloud.ply",
        "grid.vdb",
        "image.png",
        "tree.json",
    ]
    cli_names = ["cli.vtk", "cli.vdb"]
    shapekit.primitives.icosphere(5).save(tmp_path / "source.obj")
    old = {"source.obj": (tmp_path / "source.obj").read_bytes()}
    for name in names + cli_names:
        (tmp_path / name).write_bytes(f"the previous {name}\n".encode() * 100)
        old[name] = (tmp_path / name).read_bytes()
    limit = 64 * 1024
    done = subprocess.run(
        [sys.executable, "-c", _FULL_DISK_SCRIPT, str(tmp_path), str(limit)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    results = dict(line.split(" ", 1) for line in done.stdout.splitlines())
    assert sorted(results) == sorted(names + cli_names)
    for name in cli_names:  # the command fails (exit 1) and says why, naming the file
        assert results[name] == "exit 1", (name, results[name])
        assert f"{tmp_path / name}" in done.stderr and "File too large" in done.stderr
    for name in names:
        # every save failed with an OSError naming the path (EFBIG: the file-size limit) ...
        assert results[name].split()[1] == str(errno.EFBIG), (name, results[name])
        assert str(tmp_path / name) in results[name] and "File too large" in results[name], results[name]
    # ... and left the previous file byte for byte, with no temporary file beside it
    for name in old:
        assert (tmp_path / name).read_bytes() == old[name], name
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(old)


def test_save_replaces_through_links_and_keeps_permissions(tmp_path):
    mesh = shapekit.Mesh(CUBE_V, CUBE_F)
    real = tmp_path / "real.obj"
    real.write_text("old\n")
    os.chmod(real, 0o640)
    link = tmp_path / "link.obj"
    link.symlink_to(real)
    io.save(mesh, link)
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert (os.stat(real).st_mode & 0o777) == 0o640
    assert_array_equal(io.load(real).vertices, CUBE_V)
    fresh = tmp_path / "fresh.off"
    io.save(mesh, fresh)
    umask = os.umask(0)
    os.umask(umask)
    assert (os.stat(fresh).st_mode & 0o777) == 0o666 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fresh.off", "link.obj", "real.obj"]


def test_save_refuses_directories_and_special_files(tmp_path):
    from shapekit import volume

    mesh = shapekit.Mesh(CUBE_V, CUBE_F)
    (tmp_path / "d.obj").mkdir()
    with pytest.raises(IsADirectoryError, match=r"d\.obj: cannot write: it is a directory"):
        io.save(mesh, tmp_path / "d.obj")
    (tmp_path / "d.vdb").mkdir()
    with pytest.raises(IsADirectoryError):
        volume.sphere(1.0, voxel_size=0.25).save(tmp_path / "d.vdb")
    (tmp_path / "d.png").mkdir()  # the Python writers refuse as the C++ ones do
    with pytest.raises(IsADirectoryError, match=r"d\.png: cannot write: it is a directory"):
        shapekit.save_png(tmp_path / "d.png", np.zeros((2, 2)))
    os.mkfifo(tmp_path / "f.ply")
    with pytest.raises(MeshFormatError, match=r"f\.ply: cannot write: it is a FIFO, not a regular file"):
        io.save(mesh, tmp_path / "f.ply")
    os.mkfifo(tmp_path / "f.png")
    with pytest.raises(MeshFormatError, match=r"f\.png: cannot write: it is a FIFO, not a regular file"):
        shapekit.save_png(tmp_path / "f.png", np.zeros((2, 2)))
    with pytest.raises(FileNotFoundError, match=r"such\.png: cannot open for writing: No such file or directory"):
        shapekit.save_png(tmp_path / "no" / "such.png", np.zeros((2, 2)))
    with pytest.raises(MeshFormatError, match=r"cannot open for writing: No such file or directory") as info:
        io.save(mesh, tmp_path / "no" / "such.obj")
    assert isinstance(info.value, FileNotFoundError)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.obj", "d.png", "d.vdb", "f.ply", "f.png"]


def test_volume_save_round_trip(tmp_path):
    from shapekit import volume

    grid = volume.sphere(1.0, voxel_size=0.05)
    path = tmp_path / "ball.vdb"
    path.write_bytes(b"old")
    grid.save(path, name="ball")
    back = volume.load(path)
    assert volume.grid_names(path) == ["ball"]
    assert back.active_voxel_count == grid.active_voxel_count and back.voxel_size == grid.voxel_size
    dense, origin = grid.to_dense()
    dense_back, origin_back = back.to_dense()
    assert_array_equal(dense, dense_back)
    assert_array_equal(origin, origin_back)
