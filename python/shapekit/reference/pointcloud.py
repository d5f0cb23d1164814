"""Plain-numpy references for point clouds: brute-force k nearest neighbours, PCA and jet normals,
their orientation along scipy's minimum spanning tree, and the screened Poisson implicit
function solved densely.

O(n m) memory-chunked distance matrices and dense grids, meant for checked mode and tests on
small clouds."""

from __future__ import annotations

import collections
import itertools
from typing import List, Sequence, Tuple, Union

import numpy as np

# (m, m, m) node values, origin (3,) (an array, or a list from the C++ binding), cell size, isovalue.
ImplicitFunction = Tuple[np.ndarray, Union[np.ndarray, Sequence[float]], float, float]


def knn(points: np.ndarray, queries: np.ndarray, k: int, chunk: int = 512) -> Tuple[np.ndarray, np.ndarray]:
    """(m, k) indices and Euclidean distances of each query's k nearest points, ascending
    (ties broken by index)."""
    points = np.asarray(points, dtype=float)
    queries = np.asarray(queries, dtype=float)
    indices = np.empty((len(queries), k), np.int64)
    distances = np.empty((len(queries), k))
    for start in range(0, len(queries), chunk):
        q = queries[start : start + chunk]
        d2 = ((q[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)
        order = np.lexsort((np.broadcast_to(np.arange(len(points)), d2.shape), d2), axis=1)[:, :k]
        indices[start : start + chunk] = order
        distances[start : start + chunk] = np.sqrt(np.take_along_axis(d2, order, axis=1))
    return indices, distances


def radius_neighbors(points: np.ndarray, queries: np.ndarray, radius: float) -> List[np.ndarray]:
    """For each query the indices (ascending) of the points within ``radius``."""
    points, queries = np.asarray(points, dtype=float), np.asarray(queries, dtype=float)
    return [np.flatnonzero(((points - q) ** 2).sum(axis=1) <= radius * radius) for q in queries]


def neighbor_set_differences(got_rows: List[np.ndarray], expected_rows: List[np.ndarray]) -> List[str]:
    """Queries whose neighbour sets differ."""
    out = []
    for i, (got, expected) in enumerate(zip(got_rows, expected_rows)):
        if not np.array_equal(np.sort(got), expected):
            out.append(f"query {i}: neighbours {sorted(got.tolist())[:8]} != reference {expected.tolist()[:8]}")
    return out


def pca_normals(points: np.ndarray, k: int) -> np.ndarray:
    """(n, 3) unit normals: the eigenvector of the smallest eigenvalue of the covariance of
    each point's k nearest neighbours (itself included). Sign arbitrary."""
    points = np.asarray(points, dtype=float)
    idx, _ = knn(points, points, k)
    nb = points[idx]
    centred = nb - nb.mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", centred, centred)
    _, vectors = np.linalg.eigh(cov)
    return vectors[:, :, 0]


def jet_normals(points: np.ndarray, k: int, degree: int) -> np.ndarray:
    """(n, 3) unit normals of a least-squares height polynomial of ``degree`` over each point's
    k nearest neighbours, in the PCA frame through the point, coordinates divided by the
    farthest neighbour's distance (as the C++ code; solved here by numpy's least squares)."""
    points = np.asarray(points, dtype=float)
    idx, dist = knn(points, points, k)
    nb = points[idx]
    centred = nb - nb.mean(axis=1, keepdims=True)
    _, frame = np.linalg.eigh(np.einsum("nki,nkj->nij", centred, centred))
    local = np.einsum("nkd,nde->nke", nb - points[:, None, :], frame) / np.maximum(dist[:, -1], 1e-300)[:, None, None]
    x, y, h = local[..., 2], local[..., 1], local[..., 0]
    columns = [x ** (total - p) * y**p for total in range(degree + 1) for p in range(total + 1)]
    normals = np.empty_like(points)
    for i in range(len(points)):
        coeffs = np.linalg.lstsq(np.stack([c[i] for c in columns], axis=1), h[i], rcond=None)[0]
        normals[i] = frame[i] @ np.array([1.0, -coeffs[2], -coeffs[1]])
    return np.asarray(normals / np.linalg.norm(normals, axis=1, keepdims=True))


def normal_differences(got: np.ndarray, expected: np.ndarray, tolerance: float = 1e-6) -> List[str]:
    """Rows where two normal fields disagree as unoriented lines (|cos| below 1 - tolerance)."""
    got, expected = np.asarray(got), np.asarray(expected)
    if got.shape != expected.shape:
        return [f"normals: shape {got.shape} != reference {expected.shape}"]
    cosine = np.abs((got * expected).sum(axis=1))
    bad = np.flatnonzero(cosine < 1 - tolerance)
    return [
        f"normal {i}: {got[i].tolist()} is not parallel to reference {expected[i].tolist()} (|cos| {cosine[i]:.9f})"
        for i in bad[:10]
    ] + ([f"{len(bad)} normals differ"] if len(bad) > 10 else [])


def _edge_agreement(
    points: np.ndarray, normals: np.ndarray, a: np.ndarray, b: np.ndarray
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mirrored agreement n_a . n_b - 2 (n_a . e)(n_b . e) of each edge (e the unit edge
    direction) and the mean |n . e| of its two ends, as the C++ code."""
    e = points[b] - points[a]
    length2 = (e**2).sum(axis=1)
    dot = (normals[a] * normals[b]).sum(axis=1)
    inv = np.where(length2 > 0, 1.0 / np.sqrt(np.where(length2 > 0, length2, 1.0)), 0.0)
    ev = (normals[a] * e).sum(axis=1) * inv
    ew = (normals[b] * e).sum(axis=1) * inv
    return dot - 2.0 * ev * ew, 0.5 * (np.abs(ev) + np.abs(ew)), length2


def _cube_directions() -> np.ndarray:
    d = np.array(
        [(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)], float
    )
    return np.asarray(d / np.sqrt((d**2).sum(axis=1))[:, None])


def _vote_locally(
    points: np.ndarray, normals: np.ndarray, members: np.ndarray, offsets: np.ndarray, ends: np.ndarray
) -> None:
    """Each point of ``members`` flips when the sum of its edges' mirrored agreements is below
    -1e-6 times the sum of their magnitudes (outvoted), its neighbours then voting again; first
    in, first out from the members outvoted at first, in index order. In place."""

    def outvoted(v: int) -> bool:
        w = ends[offsets[v] : offsets[v + 1]]
        agreement = _edge_agreement(points, normals, np.full(len(w), v), w)[0]
        return bool(agreement.sum() < -1e-6 * np.abs(agreement).sum())

    queue = collections.deque(int(v) for v in members if outvoted(int(v)))
    queued = np.zeros(len(points), bool)
    queued[list(queue)] = True
    while queue:
        v = queue.popleft()
        queued[v] = False
        if not outvoted(v):
            continue
        normals[v] = -normals[v]
        w = ends[offsets[v] : offsets[v + 1]]
        for u in w[~queued[w]]:
            queued[u] = True
            queue.append(int(u))


def orient_normals_mst(points: np.ndarray, normals: np.ndarray, k: int) -> np.ndarray:
    """Normals flipped along the minimum spanning forest of the symmetric k-NN graph (scipy's
    MST), as the C++ code: edge weight 1 - |a| + mean |n . e| (a the mirrored agreement, e the
    unit edge), plus 3 for edges longer than 1.5 x the shorter median-neighbour distance of
    their ends; each tree walked from its lowest-numbered point, each normal turned to agree
    with its parent's (a >= 0), then each point flipped while its edges' agreements sum below
    zero (``_vote_locally``); then each tree turned outward by the first decided of three
    votes (a lead of at least a fifth of the vote's weight): the enclosed volume, the sum of
    (p - centroid) . n x spacing^2 over its points; its points farthest along the 26 cube
    directions; its mean normal up; else by the second vote's sign."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components, minimum_spanning_tree

    points, normals = np.asarray(points, dtype=float), np.array(normals, dtype=float)
    n = len(points)
    if n == 1:
        return np.asarray(normals * (-1.0 if normals[0, 2] < 0 else 1.0))
    columns = min(k + 1, n)
    idx, dist = knn(points, points, columns)
    spacing = dist[:, columns // 2]
    rows, cols = np.repeat(np.arange(n), idx.shape[1]), idx.reshape(-1)
    pairs = np.unique(np.sort(np.stack([rows, cols], axis=1)[rows != cols], axis=1), axis=0)
    a, b = pairs[:, 0], pairs[:, 1]
    agreement, along, length2 = _edge_agreement(points, normals, a, b)
    cap = 1.5 * np.minimum(spacing[a], spacing[b])
    # +1 on every edge: the same forest (all trees have n - 1 edges), and no zero weights,
    # which scipy would read as missing edges.
    weight = 2.0 - np.abs(agreement) + along + np.where(length2 > cap * cap, 3.0, 0.0)
    forest = minimum_spanning_tree(coo_matrix((weight, (a, b)), shape=(n, n)).tocsr())
    # Each point's k-NN edges (either end), for the local vote.
    by_end = np.argsort(np.concatenate([a, b]), kind="stable")
    ends = np.concatenate([b, a])[by_end]
    offsets = np.concatenate([[0], np.cumsum(np.bincount(a, minlength=n) + np.bincount(b, minlength=n))])
    _, part = connected_components(forest, directed=False)
    directions = _cube_directions()
    for root in np.unique(part, return_index=True)[1]:
        order, parent = breadth_first_order(forest, root, directed=False, return_predecessors=True)
        for v in order[1:]:
            if _edge_agreement(points, normals, np.array([parent[v]]), np.array([v]))[0][0] < 0:
                normals[v] = -normals[v]
        members = np.sort(order)
        _vote_locally(points, normals, members, offsets, ends)
        top = min(len(members), 1 + len(members) // 1000)
        vote = weight_sum = 0.0
        p, m = points[members], normals[members]
        for u in directions:
            value = -(u[0] * p[:, 0] + u[1] * p[:, 1] + u[2] * p[:, 2])
            pick = np.lexsort((members, value))[:top]
            outward = u[0] * m[pick, 0] + u[1] * m[pick, 1] + u[2] * m[pick, 2]
            vote += outward.sum()
            weight_sum += np.abs(outward).sum()
        term = ((p - p.mean(axis=0)) * m).sum(axis=1) * spacing[members] ** 2
        volume, volume_weight = term.sum(), np.abs(term).sum()
        up = m[:, 2].sum()
        if abs(volume) > 0.2 * volume_weight:
            inward = volume < 0
        else:
            inward = vote < 0 if abs(vote) > 0.2 * weight_sum or up == 0 else up < 0
        if inward:
            normals[members] = -normals[members]
    return normals


def orientation_differences(got: np.ndarray, expected: np.ndarray) -> List[str]:
    """Rows whose normals point opposite ways (the fields are the same lines, flipped or not)."""
    flipped = np.flatnonzero((np.asarray(got) * np.asarray(expected)).sum(axis=1) < 0)
    return (
        [f"{len(flipped)} normals point the other way than the reference's, first {flipped[:8].tolist()}"]
        if len(flipped)
        else []
    )


def _trilinear(g: np.ndarray, cells: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells (n, 3) holding the grid positions g (clamped), the 8 corner weights (n, 8) and the
    corners' flat node indices (n, 8); corner c at offset (c & 1, c >> 1 & 1, c >> 2 & 1)."""
    cell = np.clip(np.floor(g).astype(np.int64), 0, cells - 1)
    t = g - cell
    m = cells + 1
    weights, nodes = [], []
    for c in range(8):
        high = np.array([c & 1, c >> 1 & 1, c >> 2 & 1], bool)
        weights.append(np.where(high, t, 1 - t).prod(axis=1))
        corner = cell + high
        nodes.append((corner[:, 0] * m + corner[:, 1]) * m + corner[:, 2])
    return cell, np.stack(weights, 1), np.stack(nodes, 1)


def _neumann_laplacian(x: np.ndarray) -> np.ndarray:
    """The 7-point graph Laplacian of a (m, m, m) grid: sum over neighbours inside of x_i - x_j."""
    y = np.zeros_like(x)
    for axis in range(3):
        step = np.diff(x, axis=axis)
        low = [slice(None)] * 3
        high = [slice(None)] * 3
        low[axis], high[axis] = slice(0, -1), slice(1, None)
        y[tuple(low)] -= step
        y[tuple(high)] += step
    return y


def screened_poisson_implicit(
    points: np.ndarray,
    normals: np.ndarray,
    depth: int,
    screening: float = 4.0,
    scale: float = 1.1,
    density_weights: bool = True,
    tolerance: float = 1e-10,
    smoothing: int = 0,
) -> ImplicitFunction:
    """The screened Poisson function of shapekit's discretisation (see
    shapekit/poisson_reconstruction.hpp) on the whole grid of 2^depth cubes: the cube of side
    scale x the points' largest extent around their bounding box's centre; area weights
    a_s = (2/3) H^2 / (tent-splatted count around s on the grid of 2^(depth - 2) cubes of side H,
    coarser while the median count is below 8);
    (L + screening / h^2 S) f = b / h with the Neumann 7-point Laplacian L,
    S = sum_s a_s phi phi^T and b_i = integral grad phi_i . V, V the trilinear field of the normals
    splatted to the nodes (sum_s a_s n_s phi_j(p_s) / h^3 at node j), solved by Jacobi-
    preconditioned conjugate gradients, then ``smoothing`` times per axis f_i <- f_i / 2 +
    (f_(i-1) + f_(i+1)) / 4 at the nodes off the cube's faces across that axis. Returns the (m, m, m) node values (m = 2^depth + 1), the
    origin, the cell size and the isovalue (the a-weighted mean of f over the samples)."""
    points = np.asarray(points, dtype=float)
    normals = np.asarray(normals, dtype=float)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    lo, hi = points.min(axis=0), points.max(axis=0)
    side = scale * float((hi - lo).max())
    origin = 0.5 * (lo + hi) - 0.5 * side
    cells = 2**depth
    h = side / cells
    g = (points - origin) / h
    density_depth = max(0, depth - 2)
    while True:  # coarser until the median sample's count reaches 8
        dcells = 2**density_depth
        _, w, nodes = _trilinear(g * 2.0 ** (density_depth - depth), dcells)
        count = (w * np.bincount(nodes.ravel(), w.ravel(), (dcells + 1) ** 3)[nodes]).sum(axis=1)
        if density_depth == 0 or np.partition(count, len(count) // 2)[len(count) // 2] >= 8:
            break
        density_depth -= 1
    area = (2.0 / 3.0) * (side / dcells) ** 2 / count
    if not density_weights:
        area = np.full_like(area, area.mean())

    m = cells + 1
    _, w, nodes = _trilinear(g, cells)
    # The normals splatted to the nodes, V_j = sum_s a_s n_s phi_j(p_s); b_i = sum_j V_j . G(j - i)
    # with G_x(d) = D(d_x) m(d_y) m(d_z), D = (1/2, 0, -1/2), m = (1/6, 2/3, 1/6).
    splat = np.stack(
        [np.bincount(nodes.ravel(), (area[:, None] * w * normals[:, None, d]).ravel(), m**3) for d in range(3)], axis=-1
    ).reshape(m, m, m, 3)
    padded = np.pad(splat, ((1, 1), (1, 1), (1, 1), (0, 0)))
    derivative, mass = (0.5, 0.0, -0.5), (1 / 6, 2 / 3, 1 / 6)
    b = np.zeros((m, m, m))
    for dx, dy, dz in itertools.product((-1, 0, 1), repeat=3):
        v = padded[1 + dx : 1 + dx + m, 1 + dy : 1 + dy + m, 1 + dz : 1 + dz + m]
        b += (
            v[..., 0] * derivative[dx + 1] * mass[dy + 1] * mass[dz + 1]
            + v[..., 1] * mass[dx + 1] * derivative[dy + 1] * mass[dz + 1]
            + v[..., 2] * mass[dx + 1] * mass[dy + 1] * derivative[dz + 1]
        )
    b = b.ravel() / h**2
    if screening == 0:
        b -= b.mean()  # in the range of the singular Neumann Laplacian, as the C++ code
    sigma = screening / h**2

    def apply(x: np.ndarray) -> np.ndarray:
        at_samples = (w * x[nodes]).sum(axis=1)
        screened = np.bincount(nodes.ravel(), (area[:, None] * w * at_samples[:, None]).ravel(), m**3)
        return np.asarray(_neumann_laplacian(x.reshape(m, m, m)).ravel() + sigma * screened)

    index = np.arange(m)
    per_axis = np.where((index == 0) | (index == m - 1), 1.0, 2.0)  # neighbours inside, per axis
    degree = (per_axis[:, None, None] + per_axis[None, :, None] + per_axis[None, None, :]).ravel()
    diagonal = degree + sigma * np.bincount(nodes.ravel(), (area[:, None] * w * w).ravel(), m**3)

    x = np.zeros(m**3)
    r = b.copy()
    z = r / diagonal
    p = z.copy()
    rz = r @ z
    stop = tolerance * np.linalg.norm(b)
    for _ in range(20 * m**3):
        if np.linalg.norm(r) <= stop:
            break
        q = apply(p)
        if not p @ q > 0:
            break
        alpha = rz / (p @ q)
        x += alpha * p
        r -= alpha * q
        z = r / diagonal
        rz, rz_old = r @ z, rz
        p = z + (rz / rz_old) * p
    x = x.reshape(m, m, m)
    for _ in range(smoothing):
        for axis in range(3):
            inner = [slice(None)] * 3
            below, above = list(inner), list(inner)
            inner[axis], below[axis], above[axis] = slice(1, -1), slice(0, -2), slice(2, None)
            smoothed = x.copy()
            smoothed[tuple(inner)] = 0.5 * x[tuple(inner)] + 0.25 * (x[tuple(below)] + x[tuple(above)])
            x = smoothed
    isovalue = float((area * (w * x.ravel()[nodes]).sum(axis=1)).sum() / area.sum())
    return x, origin, h, isovalue


def implicit_differences(got: ImplicitFunction, expected: ImplicitFunction, tolerance: float = 1e-6) -> List[str]:
    """Nodes where two (values, origin, cell, isovalue) implicit functions differ by more than
    ``tolerance`` x the reference's range, after subtracting each one's isovalue."""
    values, origin, cell, isovalue = got
    ref_values, ref_origin, ref_cell, ref_isovalue = expected
    if np.shape(values) != np.shape(ref_values):
        return [f"implicit function: grid {np.shape(values)} != reference {np.shape(ref_values)}"]
    out = []
    if not np.allclose(origin, ref_origin, rtol=1e-12, atol=1e-12 * abs(ref_cell)) or not np.isclose(
        cell, ref_cell, rtol=1e-12
    ):
        out.append(f"grid: origin {list(origin)}, cell {cell} != reference {list(ref_origin)}, {ref_cell}")
    scale = float(np.ptp(ref_values)) or 1.0
    diff = np.abs((np.asarray(values) - isovalue) - (ref_values - ref_isovalue))
    bad = np.argwhere(diff > tolerance * scale)
    out += [
        f"node {tuple(int(i) for i in idx)}: {values[tuple(idx)] - isovalue:.9g} != reference "
        f"{ref_values[tuple(idx)] - ref_isovalue:.9g}"
        for idx in bad[:10]
    ]
    if len(bad) > 10:
        out.append(f"{len(bad)} nodes differ (largest {diff.max() / scale:.3g} of the range)")
    return out
