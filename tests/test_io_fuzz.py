"""Fuzzing the mesh readers: random bytes and mutations of small valid OBJ/OFF/PLY/STL files.

The only acceptable outcomes are a successful parse that yields a valid mesh (every face index
below the vertex count, every face with >= 3 corners, finite coordinates, consistent optional
arrays) or MeshFormatError. Anything else (a crash, another exception, a bad index) fails."""

import struct
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from shapekit import _core, io
from shapekit.errors import MeshFormatError

DATA = Path(__file__).resolve().parent / "data"
FORMATS = ("obj", "off", "ply", "stl")

SETTINGS = settings(deadline=None, max_examples=1000, suppress_health_check=list(HealthCheck), database=None)


def _binary_stl(triangles, header=b"fuzz"):
    out = header.ljust(80, b" ") + struct.pack("<I", len(triangles))
    for tri in triangles:
        out += struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *v) for v in tri) + b"\0\0"
    return out


def _seeds():
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    faces = np.array([0, 1, 2, 0, 1, 3, 1, 2, 3, 0, 2, 3], np.int32)
    base = {
        "vertices": tri,
        "face_offsets": np.arange(0, 13, 3, dtype=np.int32),
        "face_indices": faces,
        "vertex_normals": tri[::-1].copy(),
        "vertex_colors": np.arange(16, dtype=np.uint8).reshape(4, 4),
    }
    seeds = {f: [] for f in FORMATS}
    for path in sorted(DATA.glob("io_*")):
        seeds[path.suffix[1:]].append(path.read_bytes())
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        for fmt, binary in (("obj", True), ("off", True), ("ply", False), ("ply", True), ("stl", False), ("stl", True)):
            p = Path(tmp) / f"seed.{fmt}"
            _core.io.write_mesh(str(p), base, fmt, binary)
            seeds[fmt].append(p.read_bytes())
    seeds["obj"].append(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 -1//1\nf 1 2 3 \\\n\nt x 1 2\n")
    seeds["stl"].append(_binary_stl([tri[:3]], header=b"solid pretending"))
    seeds["ply"].append(
        b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
        b"property double z\nelement face 1\nproperty list uint16 uint32 vertex_index\nend_header\n"
        + struct.pack(">9d", 0, 0, 0, 1, 0, 0, 0, 1, 0)
        + struct.pack(">H3I", 3, 0, 1, 2)
    )
    return seeds


SEEDS = _seeds()

TOKENS = [
    b" ",
    b"\n",
    b"\r\n",
    b"\t",
    b"#",
    b"\\\n",
    b"/",
    b"//",
    b"-",
    b"+",
    b".",
    b"e",
    b"0",
    b"1",
    b"-1",
    b"3",
    b"nan",
    b"inf",
    b"-inf",
    b"1e309",
    b"1e-400",
    b"2147483647",
    b"2147483648",
    b"4294967295",
    b"-2147483649",
    b"99999999999999999999999",
    b"9" * 400,
    b"v",
    b"vt",
    b"vn",
    b"f",
    b"t",
    b"g",
    b"OFF",
    b"COFF",
    b"NOFF",
    b"solid",
    b"facet normal",
    b"outer loop",
    b"vertex",
    b"endloop",
    b"endfacet",
    b"endsolid",
    b"ply",
    b"format ascii 1.0\n",
    b"format binary_little_endian 1.0\n",
    b"format binary_big_endian 1.0\n",
    b"element vertex 1000000000\n",
    b"element face 2147483647\n",
    b"element edge 9223372036854775807\n",
    b"property float x\n",
    b"property list uchar int vertex_indices\n",
    b"property list int int foo\n",
    b"property list uint64 double vertex_index\n",
    b"property int64 y\n",
    b"end_header\n",
    b"\x00",
    b"\xff\xff\xff\xff",
    b"\xff\xff\xff\x7f",
    b"\x00\x00\xc0\x7f",
    b"\x00\x00\x80\x7f",
    b"\xef\xbb\xbf",
    b"\xc3\x28",
]


@st.composite
def mutated(draw, fmt):
    data = bytearray(draw(st.sampled_from(SEEDS[fmt])))
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["flip", "truncate", "insert", "delete", "overwrite32", "duplicate", "byte"]))
        pos = draw(st.integers(0, len(data)))
        if op == "flip" and data:
            i = min(pos, len(data) - 1)
            data[i] ^= 1 << draw(st.integers(0, 7))
        elif op == "truncate":
            del data[pos:]
        elif op == "insert":
            data[pos:pos] = draw(st.sampled_from(TOKENS))
        elif op == "delete":
            del data[pos : pos + draw(st.integers(1, 16))]
        elif op == "overwrite32":
            value = draw(st.sampled_from([0, 1, 3, 255, 256, 65535, 2**31 - 1, 2**31, 2**32 - 1]))
            data[pos : pos + 4] = struct.pack("<I", value)
        elif op == "duplicate" and data:
            end = min(len(data), pos + draw(st.integers(1, 64)))
            data[pos:pos] = data[max(0, pos - 32) : end]
        elif op == "byte":
            data[pos : pos + 1] = bytes([draw(st.integers(0, 255))])
    return bytes(data)


def check(data: bytes, fmt: str, weld: bool = False):
    try:
        d = io._mesh_dict(_core.io.read_mesh_bytes(data, fmt, weld, f"fuzz.{fmt}"))
    except MeshFormatError as e:
        assert e.path == f"fuzz.{fmt}" and e.reason
        str(e)
        return None
    check_valid(d)
    return d


def check_valid(d):
    v, off, idx = d["vertices"], d["face_offsets"], d["face_indices"]
    n = len(v)
    assert v.ndim == 2 and v.shape[1] == 3 and v.dtype == np.float64
    assert np.all(np.isfinite(v))
    assert off.dtype == np.int32 and idx.dtype == np.int32
    assert len(off) >= 1 and off[0] == 0 and off[-1] == len(idx)
    assert np.all(np.diff(off) >= 3)
    assert np.all((idx >= 0) & (idx < n))
    if "vertex_normals" in d:
        assert d["vertex_normals"].shape == (n, 3)
    if "vertex_colors" in d:
        assert d["vertex_colors"].shape[0] == n and d["vertex_colors"].shape[1] in (3, 4)
    for table, corner in (("texcoords", "corner_texcoords"), ("normals", "corner_normals")):
        assert (table in d) == (corner in d)
        if corner in d:
            c = d[corner]
            assert len(c) == len(idx) and np.all((c >= -1) & (c < len(d[table])))
    assert all(isinstance(w, str) for w in d["warnings"])


@pytest.mark.parametrize("fmt", FORMATS)
def test_seeds_are_valid(fmt):
    for seed in SEEDS[fmt]:
        assert check(seed, fmt) is not None


@pytest.mark.parametrize("fmt", FORMATS)
@SETTINGS
@given(data=st.data())
def test_mutations(fmt, data):
    blob = data.draw(mutated(fmt))
    check(blob, fmt, weld=data.draw(st.booleans()))


@pytest.mark.parametrize("fmt", FORMATS)
@settings(deadline=None, max_examples=300, database=None)
@given(blob=st.binary(max_size=600))
def test_random_bytes(fmt, blob):
    check(blob, fmt)


@settings(deadline=None, max_examples=300, database=None)
@given(
    nv=st.integers(0, 2**64 - 1),
    nf=st.integers(-1, 2**63),
    fmt=st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian"]),
    body=st.binary(max_size=200),
    list_type=st.sampled_from(["uchar", "int", "uint", "uint64", "char"]),
)
def test_ply_huge_counts(nv, nf, fmt, body, list_type):
    header = (
        f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {nf}\nproperty list {list_type} int vertex_indices\nend_header\n"
    ).encode()
    check(header + body, "ply")


@settings(deadline=None, max_examples=300, database=None)
@given(
    nv=st.integers(-5, 2**64),
    nf=st.integers(-5, 2**40),
    k=st.integers(-3, 2**40),
    lines=st.lists(st.sampled_from(["0 0 0", "1 0 0", "0 1 0", "nan 0 0", "1 2", "3 0 1 2", "x"]), max_size=8),
)
def test_off_huge_counts(nv, nf, k, lines):
    text = f"OFF\n{nv} {nf} 0\n" + "\n".join(lines) + f"\n{k} 0 1 2\n"
    check(text.encode(), "off")


@settings(deadline=None, max_examples=300, database=None)
@given(
    n=st.integers(0, 2**32 - 1),
    facets=st.integers(0, 4),
    extra=st.binary(max_size=60),
    header=st.sampled_from([b"", b"solid", b"solid x\n", b"  solid\tname"]),
)
def test_stl_counts(n, facets, extra, header):
    tri = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    blob = _binary_stl([tri] * facets, header=header)
    blob = blob[:80] + struct.pack("<I", n) + blob[84:] + extra
    d = check(blob, "stl", weld=True)
    if d is not None and facets and len(extra) == 0 and n == facets:
        assert len(d["vertices"]) == 3


@settings(deadline=None, max_examples=150, database=None)
@given(data=st.data())
def test_through_files(tmp_path_factory, data):
    """The same through read_mesh on a real file."""
    fmt = data.draw(st.sampled_from(FORMATS))
    blob = data.draw(mutated(fmt))
    path = tmp_path_factory.mktemp("fuzz") / f"f.{fmt}"
    path.write_bytes(blob)
    try:
        d = io._mesh_dict(_core.io.read_mesh(str(path), "", False))
    except MeshFormatError as e:
        assert e.path == str(path)
        return
    check_valid(d)
