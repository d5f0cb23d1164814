"""Normalisation and validation of vertex and face inputs.

Faces are accepted in three forms and normalised to a CSR pair
``(offsets, indices)`` of int64 arrays, face ``f`` being
``indices[offsets[f]:offsets[f + 1]]``:

* an ``(m, k)`` integer array (or nested list that numpy turns into one):
  ``m`` faces of ``k >= 3`` corners each;
* a list (or other non-tuple sequence) of polygons, each a sequence of ints,
  lengths may differ;
* a tuple ``(offsets, indices)`` of two 1-D integer arrays.  A tuple of
  length 2 is *always* read as CSR; pass a list to give two polygons.

Float arrays are rejected even when their values are integral, so that a
vertex array passed by mistake as faces is caught.
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["as_csr", "as_vertices", "face_arrays", "fan_triangles", "vertex_array"]

_INT64_MAX = np.iinfo(np.int64).max
_INT32_MAX = np.iinfo(np.int32).max


def _check_int_dtype(arr: np.ndarray, what: str) -> None:
    if arr.dtype == np.bool_ or not np.issubdtype(arr.dtype, np.integer):
        extra = ""
        if np.issubdtype(arr.dtype, np.floating):
            extra = " (float arrays are rejected even if their values are integral; use .astype(np.int64))"
        raise ValueError(f"{what} must have an integer dtype, got {arr.dtype}{extra}")
    if arr.dtype == np.uint64 and arr.size and arr.max() > _INT64_MAX:
        pos = int(np.argmax(arr > _INT64_MAX))
        raise ValueError(f"{what} has an index too large for int64 at position {pos}: {arr.reshape(-1)[pos]}")


def _face_of(offsets: np.ndarray, pos: int) -> int:
    return int(np.searchsorted(offsets, pos, side="right") - 1)


def _validate(offsets: np.ndarray, indices: np.ndarray, n_vertices: Optional[int]) -> None:
    # min/max first (no temporary arrays); the offending element is located only on failure.
    counts = np.diff(offsets)
    if counts.size and counts.min() < 3:
        f = int(np.flatnonzero(counts < 3)[0])
        raise ValueError(f"face {f} has {int(counts[f])} corners (at least 3 are needed)")
    if indices.size and indices.min() < 0:
        p = int(np.flatnonzero(indices < 0)[0])
        raise ValueError(
            f"face {_face_of(offsets, p)} refers to vertex {int(indices[p])} (negative indices are not allowed)"
        )
    if n_vertices is not None and indices.size and indices.max() >= int(n_vertices):
        n_vertices = int(n_vertices)
        big = np.flatnonzero(indices >= n_vertices)
        if big.size:
            p = int(big[0])
            raise ValueError(
                f"face {_face_of(offsets, p)} refers to vertex {int(indices[p])} "
                f"but there are only {n_vertices} vertices"
            )


def _csr_parts(faces: Any) -> Tuple[np.ndarray, np.ndarray]:
    """``faces`` in any accepted form as CSR ``(offsets, indices)`` 1-D integer arrays (dtype as
    given where possible), with the structure checked: dtypes, shapes, offsets starting at 0,
    non-decreasing and ending at ``len(indices)``. Index values are not checked."""
    if isinstance(faces, tuple) and len(faces) == 2:
        offsets = np.asarray(faces[0])
        indices = np.asarray(faces[1])
        if offsets.ndim != 1:
            raise ValueError(f"offsets must be 1-D, got shape {offsets.shape}")
        if indices.ndim != 1:
            raise ValueError(f"indices must be 1-D, got shape {indices.shape}")
        if offsets.size == 0:
            raise ValueError("offsets must have at least one entry (offsets[0] == 0)")
        if indices.size or indices.dtype != np.float64:  # np.asarray([]) is float64: allow empty
            _check_int_dtype(indices, "indices")
        else:
            indices = indices.astype(np.int32)
        _check_int_dtype(offsets, "offsets")
        if offsets[0] != 0:
            raise ValueError(f"offsets must start at 0, got offsets[0] = {int(offsets[0])}")
        steps = np.diff(offsets.astype(np.int64, copy=False))
        if steps.size and steps.min() < 0:
            i = int(np.flatnonzero(steps < 0)[0])
            raise ValueError(
                f"offsets must be non-decreasing, but offsets[{i + 1}] = {int(offsets[i + 1])} "
                f"< offsets[{i}] = {int(offsets[i])}"
            )
        if offsets[-1] != indices.size:
            raise ValueError(f"offsets[-1] = {int(offsets[-1])} must equal len(indices) = {indices.size}")
        return offsets, indices
    arr = None
    if isinstance(faces, np.ndarray):
        arr = faces
        if arr.ndim != 2:
            raise ValueError(
                f"faces must be a 2-D (m, k) array, a list of polygons or an "
                f"(offsets, indices) tuple, got an array of shape {arr.shape}"
            )
    else:
        faces = list(faces)
        if faces:
            try:
                arr = np.asarray(faces)
            except ValueError:  # ragged nested sequence
                arr = None
            if arr is not None and (arr.dtype == object or arr.ndim != 2 or not np.issubdtype(arr.dtype, np.integer)):
                arr = None  # let the per-polygon path name the offending face
    if arr is not None:
        _check_int_dtype(arr, "faces")
        m, k = arr.shape
        if m and k < 3:
            raise ValueError(f"face 0 has {k} corners (at least 3 are needed)")
        offset_type = np.int32 if m * k <= _INT32_MAX else np.int64
        return np.arange(m + 1, dtype=offset_type) * offset_type(k), np.ascontiguousarray(arr).reshape(-1)
    polys = []
    for f, p in enumerate(faces):
        a = np.asarray(p)
        if a.ndim != 1:
            raise ValueError(f"face {f} must be a 1-D sequence of vertex indices, got shape {a.shape}")
        if a.size:
            _check_int_dtype(a, f"face {f}")
        polys.append(a.astype(np.int64))
    offsets = np.zeros(len(polys) + 1, dtype=np.int64)
    np.cumsum([p.size for p in polys], out=offsets[1:])
    indices = np.concatenate(polys) if polys else np.zeros(0, dtype=np.int64)
    return offsets, indices


def as_csr(faces: Any, n_vertices: Optional[int] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Normalise ``faces`` to ``(offsets, indices)`` int64 CSR arrays.

    Parameters
    ----------
    faces
        ``(m, k)`` integer array, list of polygons, or ``(offsets, indices)``
        tuple (see module docstring).
    n_vertices
        If given, every index must be ``< n_vertices``.

    Returns
    -------
    offsets : ndarray of int64, shape (m + 1,)
    indices : ndarray of int64, shape (offsets[-1],)

    Raises
    ------
    ValueError
        naming the offending element: non-integer dtype, wrong ndim, a face
        with fewer than 3 corners, a negative index or one ``>= n_vertices``,
        offsets not starting at 0, decreasing, or not ending at
        ``len(indices)``.
    """
    offsets, indices = _csr_parts(faces)
    offsets = offsets.astype(np.int64)
    indices = indices.astype(np.int64)
    _validate(offsets, indices, n_vertices)
    return offsets, indices


def face_arrays(faces: Any, n_vertices: Optional[int]) -> Tuple[np.ndarray, np.ndarray]:
    """``faces`` in any accepted form as int32 CSR ``(offsets, indices)``, the layout the C++
    core reads without a copy. Only the structure is checked here (see :func:`_csr_parts`);
    index values are checked by the core (``_core.mesh.validate``), except those that int32
    cannot hold, which are named here. The arrays may be views on ``faces``."""
    offsets, indices = _csr_parts(faces)
    for name, a in (("offsets", offsets), ("indices", indices)):
        if a.dtype != np.int32 and a.size and (a.max() > _INT32_MAX or a.min() < -_INT32_MAX - 1):
            if name == "indices":
                _validate(offsets.astype(np.int64), indices.astype(np.int64), n_vertices)
            raise ValueError(f"meshes are limited to {_INT32_MAX} vertices and face corners")
    return offsets.astype(np.int32, copy=False), indices.astype(np.int32, copy=False)


def real_array(v: Any, name: str, keep_float32: bool = False) -> np.ndarray:
    """``v`` as a float64 array of any shape (float32 kept as it is with ``keep_float32``, for
    the cores that take it without conversion), refusing what numpy would otherwise convert
    silently: complex numbers (the imaginary part dropped), strings ("0.5" parsed), dates and
    objects (ValueError naming ``name`` and the dtype)."""
    arr = np.asarray(v)
    if np.iscomplexobj(arr) or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == np.bool_):
        raise ValueError(f"{name} must have a real numeric dtype, got {arr.dtype}")
    if keep_float32 and arr.dtype == np.float32:
        return arr
    return arr.astype(np.float64, copy=False)


def vertex_array(v: Any, name: str = "vertices") -> np.ndarray:
    """``v`` as a C-contiguous float64 ``(n, 3)`` array (a view where it already is one), with
    its shape and dtype checked; an empty sequence is ``(0, 3)``. Finiteness is not checked here
    (:func:`as_vertices` does, and so does the core's mesh validation)."""
    arr = np.asarray(v)
    if arr.ndim == 1 and arr.size == 0:
        arr = arr.reshape(0, 3)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got {arr.shape}")
    return np.ascontiguousarray(real_array(arr, name))


def as_vertices(v: Any) -> np.ndarray:
    """Return ``v`` as a C-contiguous float64 ``(n, 3)`` array.

    An empty sequence is accepted as ``(0, 3)``.  Raises ``ValueError`` for a
    wrong shape (``"vertices must have shape (n, 3), got (5, 2)"``), a
    non-numeric or complex dtype, or a NaN/Inf coordinate (naming the first
    bad vertex and its value).
    """
    out = vertex_array(v)
    finite = np.isfinite(out)
    if not finite.all():
        i = int(np.flatnonzero(~finite.all(axis=1))[0])
        raise ValueError(f"vertex {i} has a non-finite coordinate: {out[i].tolist()}")
    return out


def fan_triangles(offsets: ArrayLike, indices: ArrayLike) -> Tuple[np.ndarray, np.ndarray]:
    """Fan triangulation of CSR faces: ``(t, 3)`` corners ``(c0, ci, ci+1)`` for i = 1 .. k-2
    of each k-gon (in the dtype of ``indices``), faces in order, and the ``(t,)`` face of each
    triangle. A triangle mesh's faces come back as a reshaped view."""
    offsets = np.asarray(offsets, dtype=np.int64)
    indices = np.asarray(indices)
    sizes = np.diff(offsets)
    if len(sizes) and (sizes == 3).all():
        return indices.reshape(-1, 3), np.arange(len(sizes))
    counts = np.maximum(sizes - 2, 0)
    face = np.repeat(np.arange(len(sizes)), counts)
    fan = np.arange(len(face)) - np.repeat(np.cumsum(counts) - counts, counts)
    first = offsets[:-1][face]
    return np.stack([indices[first], indices[first + fan + 1], indices[first + fan + 2]], axis=1), face
