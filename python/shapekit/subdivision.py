"""Subdivision surfaces and curves.

:func:`subdivide` refines a :class:`shapekit.Mesh` with Catmull-Clark, Loop or bilinear rules on
OpenSubdiv Far (C++, double precision, GIL released), with OpenSubdiv's options: boundary
interpolation, edge creases and vertex corners of any sharpness, holes, the triangle rule of
Catmull-Clark, the crease method and face-varying interpolation of UVs. Creases, corners, holes
and the boundary rule are also read from the OpenSubdiv ``t`` tag lines an OBJ file carries
(``mesh.attributes['tags']``). Per-vertex attributes follow the refinement; UVs
(``texcoords`` + ``corner_texcoords``) follow it face-varying.

``"sqrt3"`` and ``"butterfly"`` run OpenMesh's subdividers, ``"midpoint"`` and ``"doo-sabin"`` are
shapekit's own C++ (positions and per-vertex attributes). :func:`subdivide_arrays` returns the
arrays without building the result's half-edge Mesh (most of the time of a large call).

:func:`limit_positions` gives the exact limit positions, tangents and normals of the refined
vertices; :func:`evaluate_limit` evaluates the limit surface at arbitrary (face, u, v).
:func:`chaikin` and :func:`bspline_curve` subdivide polylines (corner cutting).

>>> cube = shapekit.Mesh(vertices, quads)                                   # doctest: +SKIP
>>> smooth = shapekit.subdivide(cube, "catmull-clark", 3)                     # doctest: +SKIP
>>> sharp = shapekit.subdivide(cube, "catmull-clark", 3, creases=(edges, 10.0))  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _checks, _core
from ._args import memory_limit, whole_number
from ._progress import NO_STAGES, operation
from ._types import ProgressCallback, SubdivisionScheme
from .mesh import Mesh, mesh_arguments
from .repair import weld_vertices

__all__ = [
    "subdivide",
    "subdivide_arrays",
    "limit_positions",
    "evaluate_limit",
    "tessellate_limit",
    "chaikin",
    "bspline_curve",
    "parse_tags",
    "SubdivisionTags",
    "LimitResult",
    "LimitSample",
    "SCHEMES",
    "INFINITELY_SHARP",
]

#: Schemes :func:`subdivide` knows: OpenSubdiv's, then OpenMesh's and shapekit's own.
OSD_SCHEMES = ("catmull-clark", "loop", "bilinear")
EXTRA_SCHEMES = ("midpoint", "sqrt3", "butterfly", "doo-sabin")
SCHEMES = OSD_SCHEMES + EXTRA_SCHEMES
# The part of the progress the subdivision itself takes; building the result's Mesh the rest.
_SUBDIVIDED = 0.4
# Faces per face after one level, for the memory estimate of the extra schemes.
_GROWTH = {"midpoint": 4, "sqrt3": 3, "butterfly": 4, "doo-sabin": 4}
_BOUNDARIES = ("none", "edge-only", "edge-and-corner")
#: Sharpness at or above which OpenSubdiv treats a crease or corner as infinitely sharp.
INFINITELY_SHARP = 10.0
# Rough peak bytes per output face (OpenSubdiv's topology tables of the last level and the
# buffers of the result); used to refuse outputs that cannot fit in memory.
_BYTES_PER_FACE = 400


class SubdivisionTags(NamedTuple):
    """OpenSubdiv tags as arrays: ``crease_vertices`` (k, 2) int32 with ``crease_sharpness``
    (k,) float32, ``corner_vertices`` (c,) int32 with ``corner_sharpness`` (c,), ``holes``
    (h,) int32 face indices, and the options the tags set (None where absent)."""

    crease_vertices: np.ndarray
    crease_sharpness: np.ndarray
    corner_vertices: np.ndarray
    corner_sharpness: np.ndarray
    holes: np.ndarray
    boundary: Optional[str]
    crease_method: Optional[str]
    triangle_rule: Optional[str]


def parse_tags(tags: Sequence[str]) -> SubdivisionTags:
    """Parse OpenSubdiv ``t`` lines (``t crease 2/1/0 i j s``, ``t corner 1/1/0 v s``,
    ``t hole 1/0/0 f``, ``t interpolateboundary 1/0/0 n``, ``t creasemethod 0/0/1 chaikin``,
    ``t smoothtriangles 1/0/0 1``); indices are 0-based. A crease may list a chain of vertices
    (every consecutive pair is an edge) with one sharpness or one per edge. Unknown tags are
    skipped with a warning."""
    cv: List[Tuple[int, int]] = []
    cs: List[float] = []
    kv: List[int] = []
    ks: List[float] = []
    holes: List[int] = []
    boundary = crease_method = triangle_rule = None
    for line in tags:
        tokens = str(line).split()
        if tokens and tokens[0] == "t":
            tokens = tokens[1:]
        if not tokens:
            continue
        name = tokens[0]
        try:
            ni, nf, ns = (int(x) for x in tokens[1].split("/"))
            ints = [int(x) for x in tokens[2 : 2 + ni]]
            floats = [float(x) for x in tokens[2 + ni : 2 + ni + nf]]
            strings = tokens[2 + ni + nf : 2 + ni + nf + ns]
            if len(ints) != ni or len(floats) != nf or len(strings) != ns:
                raise ValueError("fewer arguments than the counts say")
        except (IndexError, ValueError) as error:
            raise ValueError(f"bad OpenSubdiv tag {line!r}: {error}") from None
        if name == "crease":
            edges = list(zip(ints[:-1], ints[1:]))
            if not edges or not floats:
                raise ValueError(f"bad OpenSubdiv tag {line!r}: a crease needs 2+ vertices and a sharpness")
            for k, edge in enumerate(edges):
                cv.append(edge)
                cs.append(floats[k] if len(floats) == len(edges) else floats[0])
        elif name == "corner":
            for k, v in enumerate(ints):
                kv.append(v)
                ks.append(floats[k] if len(floats) == len(ints) else floats[0])
        elif name == "hole":
            holes.extend(ints)
        elif name == "interpolateboundary":
            boundary = _BOUNDARIES[min(max(ints[0], 0), 2)] if ints else None
        elif name == "creasemethod":
            crease_method = "chaikin" if strings and strings[0].lower() == "chaikin" else "uniform"
        elif name == "smoothtriangles":
            triangle_rule = "smooth" if (ints and ints[0]) or not ints else "catmark"
        else:
            warnings.warn(f"OpenSubdiv tag {name!r} is not supported and was skipped", stacklevel=3)
    return SubdivisionTags(
        np.array(cv, np.int32).reshape(-1, 2),
        np.array(cs, np.float32),
        np.array(kv, np.int32),
        np.array(ks, np.float32),
        np.array(holes, np.int32),
        boundary,
        crease_method,
        triangle_rule,
    )


def _as_pairs(value: Any, what: str, width: int) -> Tuple[np.ndarray, np.ndarray]:
    """(vertices, sharpness) from ``(vertices, sharpness)``; a scalar sharpness applies to all."""
    if value is None:
        return np.zeros((0, width) if width > 1 else 0, np.int32), np.zeros(0, np.float32)
    if not (isinstance(value, (tuple, list)) and len(value) == 2):
        raise ValueError(f"{what} must be a (vertices, sharpness) pair")
    verts = np.asarray(value[0])
    if verts.size and not np.issubdtype(verts.dtype, np.integer):
        raise ValueError(f"{what} vertices must be integers, got {verts.dtype}")
    verts = verts.astype(np.int32).reshape(-1, width) if width > 1 else verts.astype(np.int32).reshape(-1)
    sharp = np.asarray(value[1], dtype=np.float64)
    if sharp.ndim == 0:
        sharp = np.full(len(verts), float(sharp))
    if sharp.shape != (len(verts),):
        raise ValueError(f"{what}: {len(verts)} entries but {sharp.shape} sharpness values")
    if not np.all(np.isfinite(sharp)) or np.any(sharp < 0):
        raise ValueError(f"{what} sharpness must be finite and >= 0 (use {INFINITELY_SHARP} for infinitely sharp)")
    return verts, sharp.astype(np.float32)


_TOPOLOGY_OPTIONS = ("boundary", "creases", "corners", "holes", "triangle_rule", "crease_method")


@dataclasses.dataclass
class _Options:
    """The keyword options of :func:`subdivide` (and of the functions taking the same options)
    as the caller gave them: the topology (``boundary`` .. ``crease_method``, None where not
    given), the UV rule, the tags and the extra per-vertex attributes."""

    boundary: Optional[str] = None
    creases: Any = None
    corners: Any = None
    holes: Any = None
    triangle_rule: Optional[str] = None
    crease_method: Optional[str] = None
    face_varying: str = "corners-plus1"
    tags: Any = "auto"
    attributes: Optional[Dict[str, Any]] = None

    @classmethod
    def take(cls, options: Dict[str, Any], *, attributes: bool = True) -> "_Options":
        """The options found in a ``**options`` dict, taken out of it (what is left is unknown to
        them); ``attributes=False`` leaves an ``attributes`` entry in place."""
        names = [f.name for f in dataclasses.fields(cls) if attributes or f.name != "attributes"]
        return cls(**{name: options.pop(name) for name in names if name in options})

    def topology(self) -> Dict[str, Any]:
        """The topology options by name (None where not given)."""
        return {name: getattr(self, name) for name in _TOPOLOGY_OPTIONS}


def _resolve(mesh: Mesh, scheme: str, levels: int, options: _Options) -> Dict[str, Any]:
    """The core's subdivision arguments: the mesh as stored, the options checked and merged with
    the mesh's tags, the result's size checked against the memory budget."""
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {', '.join(map(repr, SCHEMES))}, got {scheme!r}")
    if scheme not in OSD_SCHEMES:
        raise ValueError(f"the limit surface is available for {', '.join(map(repr, OSD_SCHEMES))}, not {scheme!r}")
    levels = whole_number(levels, "levels")
    n = mesh.n_stored_vertices
    vertices = np.ascontiguousarray(mesh.vertices[:n])
    offsets, indices = mesh.stored_faces()
    if scheme == "loop" and len(offsets) > 1 and np.any(np.diff(offsets) != 3):
        bad = int(np.flatnonzero(np.diff(offsets) != 3)[0])
        raise ValueError(
            f"Loop subdivision needs a triangle mesh, but face {bad} has {int(offsets[bad + 1] - offsets[bad])} "
            "corners; triangulate first: shapekit.repair.triangulate(mesh)"
        )

    tags = options.tags
    if isinstance(tags, str):
        if tags != "auto":
            raise ValueError(f"tags must be 'auto', None or a list of tag lines, got {tags!r}")
        tags = mesh.attributes.get("tags") or None
    parsed = parse_tags(tags) if tags else parse_tags([])

    cv, cs = _as_pairs(options.creases, "creases", 2)
    kv, ks = _as_pairs(options.corners, "corners", 1)
    holes = options.holes
    hole_faces = np.zeros(0, np.int32) if holes is None else np.asarray(holes).astype(np.int32).reshape(-1)
    cv = np.concatenate([parsed.crease_vertices, cv]).astype(np.int32)
    cs = np.concatenate([parsed.crease_sharpness, cs]).astype(np.float32)
    kv = np.concatenate([parsed.corner_vertices, kv]).astype(np.int32)
    ks = np.concatenate([parsed.corner_sharpness, ks]).astype(np.float32)
    hole_faces = np.unique(np.concatenate([parsed.holes, hole_faces])).astype(np.int32)
    if len(cv):
        _check_crease_edges(cv, offsets, indices, n)

    boundary = options.boundary if options.boundary is not None else (parsed.boundary or "edge-and-corner")
    if boundary not in _BOUNDARIES:
        raise ValueError(f"boundary must be one of {', '.join(map(repr, _BOUNDARIES))}, got {boundary!r}")
    triangle_rule = options.triangle_rule if options.triangle_rule is not None else (parsed.triangle_rule or "catmark")
    crease_method = options.crease_method if options.crease_method is not None else (parsed.crease_method or "uniform")

    estimate = int(_core.subdivision.estimate_subdivided_faces(offsets, indices, scheme, levels))
    budget = memory_limit()
    if estimate * _BYTES_PER_FACE > budget or estimate > np.iinfo(np.int32).max // 4:
        raise MemoryError(
            f"{levels} levels of {scheme} would make about {estimate:,} faces "
            f"(~{estimate * _BYTES_PER_FACE / 2**30:.1f} GiB), more than the "
            f"{budget / 2**30:.1f} GiB budget; use fewer levels"
        )
    return dict(
        points=vertices,
        offsets=offsets,
        indices=indices,
        scheme=scheme,
        levels=int(levels),
        boundary=boundary,
        triangle_rule=triangle_rule,
        crease_method=crease_method,
        crease_vertices=np.ascontiguousarray(cv.reshape(-1)),
        crease_sharpness=cs,
        corner_vertices=kv,
        corner_sharpness=ks,
        holes=hole_faces,
    )


def _check_crease_edges(pairs: np.ndarray, offsets: np.ndarray, indices: np.ndarray, n: int) -> None:
    if pairs.min() < 0 or pairs.max() >= n:
        bad = int(np.flatnonzero((pairs < 0).any(1) | (pairs >= n).any(1))[0])
        raise ValueError(f"crease {bad} names vertex pair {pairs[bad].tolist()}, not in [0, {n})")
    nxt = np.arange(len(indices)) + 1
    ends = offsets[1:] - 1
    nxt[ends] = offsets[:-1]
    a, b = indices, indices[nxt]
    keys = np.unique(np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b))
    want = np.minimum(pairs[:, 0], pairs[:, 1]).astype(np.int64) * n + np.maximum(pairs[:, 0], pairs[:, 1])
    missing = np.flatnonzero(~np.isin(want, keys))
    if len(missing):
        raise ValueError(
            f"crease {int(missing[0])} joins vertices {pairs[missing[0]].tolist()}, which are not an edge "
            f"of the mesh ({len(missing)} such creases)"
        )


def _vertex_attributes(mesh: Mesh, extra: Optional[Dict[str, Any]]) -> Dict[str, Tuple[np.ndarray, Any]]:
    """Per-vertex float arrays to interpolate: name -> ((n, k) float64, original dtype)."""
    n = mesh.n_stored_vertices
    found: Dict[str, Tuple[np.ndarray, Any]] = {}
    items = list((mesh.attributes or {}).items()) + list((extra or {}).items())
    for key, value in items:
        if key in ("texcoords", "corner_texcoords", "normals", "corner_normals", "tags"):
            continue
        a = np.asarray(value) if isinstance(value, np.ndarray) or key in (extra or {}) else None
        if a is None or a.ndim == 0 or a.dtype.kind not in "fiub" or len(a) < n:
            if extra and key in extra:
                raise ValueError(f"attribute {key!r} must be a numeric array with one row per vertex ({n})")
            continue
        a = a[:n]
        found[key] = (np.ascontiguousarray(a.reshape(n, -1), dtype=np.float64), (a.dtype, a.shape[1:]))
    return found


def _restore(key: str, block: np.ndarray, dtype: Any, tail: Tuple[int, ...]) -> np.ndarray:
    """An interpolated attribute back in its own dtype and shape (normals renormalized)."""
    if key == "vertex_normals":
        block = block / np.maximum(np.linalg.norm(block, axis=1, keepdims=True), 1e-300)
    if np.dtype(dtype).kind in "iub":
        info = np.iinfo(dtype) if np.dtype(dtype).kind != "b" else None
        block = np.rint(block)
        if info is not None:
            block = np.clip(block, info.min, info.max)
    return block.astype(dtype).reshape((len(block),) + tuple(tail))


class _Refinement(NamedTuple):
    """The arrays of one refinement: vertices (n, 3), faces in CSR form (int32), the refined
    attributes, and the limit positions and tangents (n, 3) when asked for (else None)."""

    vertices: np.ndarray
    face_offsets: np.ndarray
    face_indices: np.ndarray
    attributes: Dict[str, Any]
    limit_points: Optional[np.ndarray]
    limit_du: Optional[np.ndarray]
    limit_dv: Optional[np.ndarray]


def _run(
    mesh: Mesh,
    scheme: str,
    levels: int,
    options: _Options,
    limit: bool,
    build_mesh: bool = True,
    stages: Any = NO_STAGES,
) -> Tuple[Optional[Mesh], _Refinement]:
    """One OpenSubdiv refinement: the refined Mesh (None unless ``build_mesh``) and its arrays."""
    args = _resolve(mesh, scheme, levels, options)
    if len(args["points"]) == 0:
        empty = np.zeros((0, 3))
        faces = np.zeros(1, np.int32), np.zeros(0, np.int32)
        return Mesh._from_arrays(empty, *faces), _Refinement(empty, *faces, {}, empty, empty, empty)
    vertex_attrs = _vertex_attributes(mesh, options.attributes)
    data = np.concatenate([v for v, _ in vertex_attrs.values()], axis=1) if vertex_attrs else None
    uv = mesh.attributes.get("texcoords")
    corner_uv = mesh.attributes.get("corner_texcoords")
    fvar_indices = fvar_values = None
    if uv is not None and corner_uv is not None:
        corner_uv = np.asarray(corner_uv)
        if len(corner_uv) == len(args["indices"]) and len(corner_uv) and corner_uv.min() >= 0:
            fvar_indices = np.ascontiguousarray(corner_uv, dtype=np.int32)
            t = np.asarray(uv, dtype=np.float64)
            fvar_values = np.ascontiguousarray(t.reshape(len(t), -1))
    result = _core.subdivision.subdivide(
        **args,
        face_varying=options.face_varying,
        vertex_data=data,
        fvar_indices=fvar_indices,
        fvar_values=fvar_values,
        limit=limit,
    )
    out_attrs: Dict[str, Any] = {}
    if result.vertex_data is not None:
        column = 0
        for key, (values, (dtype, tail)) in vertex_attrs.items():
            k = values.shape[1]
            out_attrs[key] = _restore(key, result.vertex_data[:, column : column + k], dtype, tail)
            column += k
    if result.fvar_indices is not None:
        out_attrs["texcoords"] = result.fvar_values
        out_attrs["corner_texcoords"] = result.fvar_indices
    arrays = _Refinement(
        result.vertices,
        result.face_offsets,
        result.face_indices,
        out_attrs,
        result.limit_points,
        result.limit_du,
        result.limit_dv,
    )
    if not build_mesh:
        return None, arrays
    stages.stage(_SUBDIVIDED, 1.0)
    refined = Mesh._from_arrays(result.vertices, result.face_offsets, result.face_indices, out_attrs)
    return _checks.subdivision.subdivide(refined, mesh, args, limit), arrays


@mesh_arguments("mesh")
def subdivide(
    mesh: Mesh,
    scheme: SubdivisionScheme = "catmull-clark",
    levels: int = 1,
    *,
    boundary: Optional[str] = None,
    creases: Any = None,
    corners: Any = None,
    holes: Any = None,
    triangle_rule: Optional[str] = None,
    crease_method: Optional[str] = None,
    face_varying: str = "corners-plus1",
    tags: Union[str, Sequence[str], None] = "auto",
    attributes: Optional[Dict[str, Any]] = None,
    progress: Optional[ProgressCallback] = None,
) -> Mesh:
    """Subdivide ``mesh`` ``levels`` times and return the refined Mesh (the last level).

    ``scheme``: ``"catmull-clark"`` (any polygons; quads out), ``"loop"`` (triangles only) or
    ``"bilinear"`` (quads out, positions interpolated linearly), all on OpenSubdiv Far; and,
    with per-vertex attributes but without UVs or the options below, ``"midpoint"`` (linear 1-to-4 split of
    triangles), ``"sqrt3"`` (Kobbelt, OpenMesh), ``"butterfly"`` (modified butterfly, interpolating,
    OpenMesh) and ``"doo-sabin"`` (the dual scheme on any polygons; open boundaries recede).
    ``boundary``: ``"edge-and-corner"`` (boundary edges are creases and corners with a single face
    are kept sharp; the default), ``"edge-only"`` or ``"none"`` (boundary faces are not part of the
    surface). ``creases``: ``(pairs, sharpness)`` with pairs (k, 2) vertex indices of mesh edges
    and sharpness (k,) or a scalar (0 smooth, >= 10 infinitely sharp, fractional values are
    semi-sharp). ``corners``: ``(vertices, sharpness)``. ``holes``: face indices, left out of the
    result. ``triangle_rule``: ``"catmark"`` or ``"smooth"`` (Catmull-Clark on triangles).
    ``crease_method``: ``"uniform"`` or ``"chaikin"`` (how semi-sharp creases decay).
    ``face_varying``: OpenSubdiv's linear interpolation rule for UVs (``"none"``,
    ``"corners-only"``, ``"corners-plus1"``, ``"corners-plus2"``, ``"boundaries"``, ``"all"``).
    ``tags``: ``"auto"`` reads OpenSubdiv ``t`` lines from ``mesh.attributes['tags']`` (OBJ files),
    a list of tag lines uses those, None ignores them; explicit arguments add to the tags
    (creases, corners, holes) or override them (boundary, triangle_rule, crease_method).

    Vertex indices refer to the mesh as stored (``mesh.stored_faces()``). Per-vertex attributes
    of ``mesh.attributes`` (and those passed in ``attributes``: name -> (n, k) array) are
    interpolated like the positions; ``texcoords``/``corner_texcoords`` are interpolated
    face-varying. ``progress``: a callable taking the fraction done (0 to 1), called from this
    thread at most every 0.1 s during the work (the refinement, then building the result's
    Mesh); returning False cancels with :class:`shapekit.errors.Cancelled`. Raises ValueError for
    bad options or topology OpenSubdiv refuses, MemoryError when the result would not fit in
    memory (the estimate is in the message)."""
    options = _Options(
        boundary=boundary,
        creases=creases,
        corners=corners,
        holes=holes,
        triangle_rule=triangle_rule,
        crease_method=crease_method,
        face_varying=face_varying,
        tags=tags,
        attributes=attributes,
    )
    with operation(progress) as stages:
        stages.stage(0.0, _SUBDIVIDED)
        if scheme in EXTRA_SCHEMES:
            return _extra(mesh, scheme, levels, options.topology(), options.attributes, stages)
        refined, _ = _run(mesh, scheme, levels, options, limit=False, stages=stages)
        assert refined is not None  # build_mesh=True builds it
        return refined


@mesh_arguments("mesh")
def subdivide_arrays(mesh: Mesh, scheme: str = "catmull-clark", levels: int = 1, **options: Any) -> Dict[str, Any]:
    """:func:`subdivide` (OpenSubdiv schemes, same keyword options) returning arrays instead of a
    Mesh: ``'vertices'`` (n, 3), ``'face_offsets'`` and ``'face_indices'`` (CSR, int32) and
    ``'attributes'`` (dict). Building the result's half-edge Mesh usually costs more than the
    subdivision itself; use this when the arrays are all you need (rendering, export).
    ``progress``: a callable taking the fraction done, as for :func:`subdivide`."""
    progress = options.pop("progress", None)
    given = _Options.take(options)
    if options:
        raise TypeError(f"unexpected options: {', '.join(options)}")
    with operation(progress) as stages:
        _, result = _run(mesh, scheme, levels, given, limit=False, build_mesh=False, stages=stages)
    return {
        "vertices": result.vertices,
        "face_offsets": result.face_offsets,
        "face_indices": result.face_indices,
        "attributes": result.attributes,
    }


def _extra(
    mesh: Mesh, scheme: str, levels: int, unsupported: Dict[str, Any], attributes: Any, stages: Any = NO_STAGES
) -> Mesh:
    levels = whole_number(levels, "levels")
    given = [k for k, v in unsupported.items() if v is not None]
    if given:
        raise ValueError(
            f"{scheme!r} subdivision takes no {', '.join(given)} (only the OpenSubdiv schemes "
            f"{', '.join(OSD_SCHEMES)} do)"
        )
    # Midpoint subdivision works on the faces as stored; the others run on a half-edge structure.
    if scheme != "midpoint" and mesh.split:
        raise ValueError(
            f"{scheme!r} subdivision needs a manifold mesh, but this one was split to fit the half-edge "
            f"structure ({mesh.split.summary()}); repair it first"
        )
    offsets, indices = mesh.stored_faces()
    if scheme != "doo-sabin" and len(offsets) > 1 and np.any(np.diff(offsets) != 3):
        bad = int(np.flatnonzero(np.diff(offsets) != 3)[0])
        raise ValueError(
            f"{scheme!r} subdivision needs a triangle mesh, but face {bad} has "
            f"{int(offsets[bad + 1] - offsets[bad])} corners; triangulate first: "
            "shapekit.repair.triangulate(mesh)"
        )
    if scheme == "doo-sabin":
        _refuse_two_face_vertices(offsets, indices)
    base = len(indices) if scheme == "doo-sabin" else mesh.n_faces
    estimate = base * float(_GROWTH[scheme]) ** levels
    budget = memory_limit()
    if estimate * _BYTES_PER_FACE > budget or estimate > np.iinfo(np.int32).max // 4:
        raise MemoryError(
            f"{levels} levels of {scheme} would make about {int(estimate):,} faces "
            f"(~{estimate * _BYTES_PER_FACE / 2**30:.1f} GiB), more than the "
            f"{budget / 2**30:.1f} GiB budget; use fewer levels"
        )
    points = np.ascontiguousarray(mesh.vertices[: mesh.n_stored_vertices])
    r = _core.subdivision.subdivide_extra(points, offsets, indices, scheme, int(levels))
    # These schemes' weights and topology do not depend on the positions: running them again on
    # attribute columns (three at a time, in place of the positions) interpolates the attributes.
    out_attrs: Dict[str, Any] = {}
    for key, (values, (dtype, tail)) in _vertex_attributes(mesh, attributes).items():
        k = values.shape[1]
        padded = np.concatenate([values, np.zeros((len(values), -k % 3))], axis=1)
        block = np.concatenate(
            [
                _core.subdivision.subdivide_extra(
                    np.ascontiguousarray(padded[:, j : j + 3]), offsets, indices, scheme, int(levels)
                ).vertices
                for j in range(0, k, 3)
            ],
            axis=1,
        )
        out_attrs[key] = _restore(key, block[:, :k], dtype, tail)
    stages.stage(_SUBDIVIDED, 1.0)
    refined = Mesh._from_arrays(r.vertices, r.face_offsets, r.face_indices, out_attrs)
    return _checks.subdivision.subdivide_extra(refined, points, offsets, indices, scheme, int(levels))


def _refuse_two_face_vertices(offsets: np.ndarray, indices: np.ndarray) -> None:
    """Doo-Sabin makes a face around each interior vertex with a corner per face there: an
    interior vertex in only 2 faces would get a 2-gon. ValueError naming it, as sqrt3 and
    butterfly do. O(corners)."""
    offsets, indices = np.asarray(offsets, np.int64), np.asarray(indices, np.int64)
    if not len(indices):
        return
    nxt = np.arange(1, len(indices) + 1)
    nxt[offsets[1:] - 1] = offsets[:-1]
    a, b = np.minimum(indices, indices[nxt]), np.maximum(indices, indices[nxt])
    edges, count = np.unique(np.stack([a, b], axis=1), axis=0, return_counts=True)
    boundary = np.zeros(int(indices.max()) + 1, bool)
    boundary[edges[count == 1].reshape(-1)] = True
    faces_at = np.bincount(indices, minlength=len(boundary))
    bad = np.flatnonzero((faces_at == 2) & ~boundary)
    if len(bad):
        raise ValueError(
            f"'doo-sabin' subdivision cannot refine this mesh: vertex {int(bad[0])} is an interior vertex "
            "in only 2 faces (its new face would have 2 corners); repair the mesh first"
        )


class LimitResult(NamedTuple):
    """The refined mesh and, per refined vertex, its exact limit position, the two limit
    tangents and the unit normal (zero where the tangents are degenerate)."""

    mesh: Mesh
    positions: np.ndarray
    du: np.ndarray
    dv: np.ndarray
    normals: np.ndarray


class LimitSample(NamedTuple):
    """Limit surface positions, parametric derivatives and unit normals at (face, u, v)."""

    positions: np.ndarray
    du: np.ndarray
    dv: np.ndarray
    normals: np.ndarray


def _normals(du: np.ndarray, dv: np.ndarray) -> np.ndarray:
    n = np.cross(du, dv)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.asarray(np.divide(n, length, out=np.zeros_like(n), where=length > 0))


@mesh_arguments("mesh")
def limit_positions(mesh: Mesh, scheme: str = "catmull-clark", levels: int = 1, **options: Any) -> LimitResult:
    """Subdivide like :func:`subdivide` (same keyword options) and project every refined vertex
    to the limit surface exactly (OpenSubdiv's limit masks). Bilinear limit positions are the
    refined positions (tangents zero). Semi-sharp creases are the exception: the masks treat
    the sharpness left at the last level as infinite, so refine at least ``ceil(sharpness)``
    levels (or use :func:`evaluate_limit`, whose patches let the sharpness decay)."""
    refined, result = _run(mesh, scheme, levels, _Options.take(options), limit=True)
    if options:
        raise TypeError(f"unexpected options: {', '.join(options)}")
    du, dv, points = result.limit_du, result.limit_dv, result.limit_points
    assert du is not None and dv is not None and points is not None  # limit=True fills them
    assert refined is not None  # build_mesh=True builds it
    return LimitResult(refined, points, du, dv, _normals(du, dv))


@mesh_arguments("mesh")
def evaluate_limit(
    mesh: Mesh, scheme: str, faces: Any, uv: Any, *, subfaces: Any = None, isolation_level: int = 6, **options: Any
) -> LimitSample:
    """The limit surface of ``mesh`` at base faces ``faces`` (q,) and parameters ``uv`` (q, 2).

    Quads (Catmull-Clark, bilinear): u runs from corner 0 to corner 1, v from corner 0 to corner
    3. Other n-gons (Catmull-Clark, bilinear) are parametrised by their n corner sub-quads:
    ``subfaces`` (q,) names corner k's, with (0, 0) at corner k, (1, 1) at the face centre, u
    towards the midpoint of edge k -> k+1 and v towards that of edge k-1 -> k (it may be omitted
    when every queried face is a quad). Triangles (Loop): corner 0 at (0, 0), corner 1 at
    (1, 0), corner 2 at (0, 1). Queries run in parallel. Built on an
    OpenSubdiv patch table (feature-adaptive refinement to ``isolation_level``, Gregory end caps,
    double precision). Options as in :func:`subdivide`; hole faces give NaN. Exact (to rounding)
    except near the single-face boundary corners of ``boundary="edge-only"``, where the error
    falls about 4x per isolation level (1e-7 of the size at level 10)."""
    given = _Options.take(options, attributes=False)
    args = _resolve(mesh, scheme, 0, given)
    face_varying = given.face_varying
    if options:
        raise TypeError(f"unexpected options: {', '.join(options)}")
    args.pop("levels")
    f = np.asarray(faces)
    if f.size and not np.issubdtype(f.dtype, np.integer):
        raise ValueError(f"faces must be integers, got {f.dtype}")
    f = np.ascontiguousarray(f.reshape(-1), dtype=np.int32)
    p = np.ascontiguousarray(np.asarray(uv, dtype=np.float64).reshape(-1, 2))
    sub = None
    if subfaces is not None:
        sub = np.asarray(subfaces)
        if sub.size and not np.issubdtype(sub.dtype, np.integer):
            raise ValueError(f"subfaces must be integers, got {sub.dtype}")
        sub = np.ascontiguousarray(sub.reshape(-1), dtype=np.int32)
    positions, du, dv = _core.subdivision.evaluate_limit(
        **args, face_varying=face_varying, faces=f, subfaces=sub, uv=p, isolation_level=int(isolation_level)
    )
    return LimitSample(positions, du, dv, _normals(du, dv))


def _grid_samples(resolution: int, triangles: bool) -> Tuple[np.ndarray, np.ndarray]:
    """(u, v) samples of one parameter domain and the faces joining them, counter-clockwise in
    (u, v): the unit square's (r + 1)^2 grid in r^2 quads, or the triangle u + v <= 1 in r^2
    triangles."""
    r = resolution
    if not triangles:
        i, j = np.meshgrid(np.arange(r + 1), np.arange(r + 1), indexing="ij")
        uv = np.stack([i.ravel(), j.ravel()], 1) / r
        a = (np.arange(r)[:, None] * (r + 1) + np.arange(r)[None, :]).ravel()
        return uv, np.stack([a, a + r + 1, a + r + 2, a + 1], 1)
    i, j = np.meshgrid(np.arange(r + 1), np.arange(r + 1), indexing="ij")
    keep = (i + j <= r).ravel()
    uv = np.stack([i.ravel(), j.ravel()], 1)[keep] / r
    index = np.full((r + 1) * (r + 1), -1)
    index[keep] = np.arange(keep.sum())

    def at(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.asarray(index[a * (r + 1) + b])

    ii, jj = i.ravel(), j.ravel()
    up = ii + jj < r
    down = ii + jj < r - 1
    tris = np.concatenate(
        [
            np.stack([at(ii[up], jj[up]), at(ii[up] + 1, jj[up]), at(ii[up], jj[up] + 1)], 1),
            np.stack([at(ii[down] + 1, jj[down]), at(ii[down] + 1, jj[down] + 1), at(ii[down], jj[down] + 1)], 1),
        ]
    )
    return uv, tris


@mesh_arguments("mesh")
def tessellate_limit(
    mesh: Mesh, scheme: str = "catmull-clark", resolution: int = 8, *, isolation_level: int = 6, **options: Any
) -> Mesh:
    """A mesh of points on the exact limit surface, ``resolution`` steps along every base edge:
    each face's parameter domain (a quad's unit square, a Loop triangle, or the corner sub-quads
    of another n-gon, which take half the steps each, so ``resolution`` must then be even)
    sampled on a grid, evaluated through OpenSubdiv's feature-adaptive patch table (see
    :func:`evaluate_limit`), and welded along shared edges into one watertight mesh (closed for
    closed input). The limit normals come along as ``attributes["vertex_normals"]``. Unlike
    :func:`subdivide`, whose vertices converge to the surface only as levels grow, every vertex
    here lies on the limit surface; a resolution of 2^k gives the vertex set of k levels'
    :func:`limit_positions`. Hole faces are left out. Cost: one patch table, then
    O(faces x resolution^2) evaluations, threaded."""
    r = int(resolution)
    if r < 1:
        raise ValueError(f"resolution must be at least 1, got {resolution}")
    loop = scheme == "loop"
    sizes = mesh.face_sizes
    holes = np.zeros(mesh.n_faces, bool)
    if options.get("holes") is not None:
        holes[np.asarray(options["holes"], np.int64)] = True
    # One parameter domain per quad or triangle, n per other n-gon (Catmull-Clark, bilinear).
    per_face = np.where(loop | (sizes == 4), 1, sizes) * ~holes
    if np.any(per_face > 1) and r % 2:
        raise ValueError(
            f"resolution must be even for meshes with faces other than quads (their corner "
            f"sub-quads take half the steps along each edge), got {resolution}"
        )
    face = np.repeat(np.arange(mesh.n_faces), per_face)
    sub = np.arange(len(face)) - np.repeat(np.cumsum(per_face) - per_face, per_face)
    # Quads and triangles take r steps; an n-gon's sub-quad spans half of each edge: r / 2.
    steps = np.where(per_face[face] > 1, r // 2, r)
    grids = {s: _grid_samples(s, loop) for s in np.unique(steps)}
    m_of = np.array([len(grids[s][0]) for s in steps], dtype=np.int64)
    first = np.concatenate([[0], np.cumsum(m_of)[:-1]])
    uv = np.concatenate([grids[s][0] for s in steps]) if len(steps) else np.zeros((0, 2))
    faces = np.concatenate([grids[s][1] + o for s, o in zip(steps, first)]) if len(steps) else np.zeros((0, 4), int)
    sample = evaluate_limit(
        mesh,
        scheme,
        np.repeat(face, m_of),
        uv,
        subfaces=np.repeat(sub, m_of),
        isolation_level=isolation_level,
        **options,
    )
    pieces = Mesh(sample.positions, faces, attributes={"vertex_normals": sample.normals})
    # Samples on an edge shared by two domains agree to rounding: weld them within 1e-9 of the size.
    extent = float(np.ptp(sample.positions, axis=0).max()) if len(sample.positions) else 1.0
    welded, _ = weld_vertices(pieces, 1e-9 * max(extent, 1e-300))
    return welded


# ---------------------------------------------------------------------- curves
def _polyline(points: Any) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3) or len(p) < 2:
        raise ValueError(f"points must have shape (n >= 2, 2 or 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points must be finite")
    return p


def _check_levels(levels: int) -> int:
    levels = whole_number(levels, "levels")
    if levels > 24:
        raise MemoryError(f"{levels} levels would make about 2^{levels} times as many points; use fewer")
    return int(levels)


def chaikin(points: Any, levels: int = 1, *, closed: bool = False, keep_ends: bool = True) -> np.ndarray:
    """Chaikin's corner cutting: each edge (p, q) becomes 3/4 p + 1/4 q and 1/4 p + 3/4 q.

    ``points`` (n, 2 or 3). Closed polygons converge to the uniform quadratic B-spline of the
    points; open ones to the quadratic B-spline with, if ``keep_ends``, the two end points kept
    (the curve is clamped: it starts and ends at them)."""
    p = _polyline(points)
    for _ in range(_check_levels(levels)):
        q = np.roll(p, -1, axis=0) if closed else p[1:]
        a = p if closed else p[:-1]
        cut = np.empty((2 * len(a), p.shape[1]))
        cut[0::2] = 0.75 * a + 0.25 * q
        cut[1::2] = 0.25 * a + 0.75 * q
        if not closed and keep_ends:
            cut = np.concatenate([p[:1], cut, p[-1:]])
        p = cut
    return p


def bspline_curve(points: Any, levels: int = 1, *, closed: bool = False) -> np.ndarray:
    """Uniform cubic B-spline subdivision (Lane-Riesenfeld): vertex points (1/8, 6/8, 1/8),
    edge points at the midpoints. Open polylines keep their end points (the boundary rule of
    Catmull-Clark's crease curves). Converges to the cubic B-spline of the points."""
    p = _polyline(points)
    for _ in range(_check_levels(levels)):
        if closed:
            nxt, prv = np.roll(p, -1, axis=0), np.roll(p, 1, axis=0)
            out = np.empty((2 * len(p), p.shape[1]))
            out[0::2] = (prv + 6 * p + nxt) / 8
            out[1::2] = (p + nxt) / 2
        else:
            out = np.empty((2 * len(p) - 1, p.shape[1]))
            out[0::2] = p
            out[2:-1:2] = (p[:-2] + 6 * p[1:-1] + p[2:]) / 8
            out[1::2] = (p[:-1] + p[1:]) / 2
        p = out
    return p
