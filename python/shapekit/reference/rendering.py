"""Plain-numpy z-buffer: the reference for shapekit.rendering's C++ rasterizer.

It follows the same pipeline with the same arithmetic (see cpp/include/shapekit/render.hpp):
homogeneous clipping against the near plane and the guard band (Sutherland-Hodgman, edges
intersected from their lexicographically smaller endpoint), the divide and viewport,
snapping to 1/256 pixel, exact integer edge functions with the top-left rule (coverage only),
barycentrics from the unsnapped corners, screen-linear
depth with a strict less-than test, perspective-correct attributes. One Python iteration per
triangle, vectorised over the pixels of its bounding box: meant for small images (about
128 x 128) and a few thousand triangles.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .polygons import bilinear_coordinates

GUARD_BAND = 16.0
SUB = 256


def _distance(v: np.ndarray, plane: int) -> np.ndarray:
    x, y, z, w = v[..., 0], v[..., 1], v[..., 2], v[..., 3]
    if plane == 0:
        return np.asarray(z + w)
    if plane == 1:
        return np.asarray(GUARD_BAND * w - x)
    if plane == 2:
        return np.asarray(GUARD_BAND * w + x)
    if plane == 3:
        return np.asarray(GUARD_BAND * w - y)
    return np.asarray(GUARD_BAND * w + y)


def _lex_less(a: np.ndarray, b: np.ndarray) -> bool:
    for i in range(4):
        if a[i] != b[i]:
            return bool(a[i] < b[i])
    return False


def _clip_polygon(poly: List[np.ndarray], plane: int) -> List[np.ndarray]:
    out = []
    n = len(poly)
    for i in range(n):
        cur, nxt = poly[i], poly[(i + 1) % n]
        dc, dn = float(_distance(cur, plane)), float(_distance(nxt, plane))
        if dc >= 0:
            out.append(cur)
        if (dc >= 0) != (dn >= 0):
            swap = _lex_less(nxt, cur)
            a, b = (nxt, cur) if swap else (cur, nxt)
            da, db = (dn, dc) if swap else (dc, dn)
            t = da / (da - db)
            out.append(a + t * (b - a))
    return out


def clip_to_screen(
    clip: np.ndarray,
    triangles: np.ndarray,
    face_id: Optional[np.ndarray],
    attributes: Optional[np.ndarray],
    width: int,
    height: int,
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(corners (m, 3, 4) [x_px, y_px, z_ndc, 1/w], attributes (m, 3, k) float32, face_id (m,))."""
    clip = np.asarray(clip, dtype=np.float64)
    tris = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    n_t = len(tris)
    fid = np.arange(n_t, dtype=np.int32) if face_id is None else np.asarray(face_id, dtype=np.int32)
    k = 0 if attributes is None else attributes.shape[1]
    attr = (
        np.zeros((len(clip), 0)) if attributes is None else np.asarray(attributes, dtype=np.float32).astype(np.float64)
    )
    verts = np.concatenate([clip, attr], axis=1)[tris]  # (m, 3, 4 + k)
    d = np.stack([_distance(verts, p) for p in range(5)], axis=0) >= 0  # (5, m, 3)
    n_in = d.sum(axis=2)
    rejected = (n_in == 0).any(axis=0)
    inside = (n_in == 3).all(axis=0)
    pieces: List[Tuple[int, int, np.ndarray]] = []  # (triangle, piece, (3, 4 + k))
    for t in np.flatnonzero(~rejected & ~inside):
        poly = [verts[t, c] for c in range(3)]
        for p in range(5):
            if not poly:
                break
            poly = _clip_polygon(poly, p)
        for i in range(1, len(poly) - 1):
            pieces.append((int(t), i, np.stack([poly[0], poly[i], poly[i + 1]])))
    keys = [(int(t), 0) for t in np.flatnonzero(inside)] + [(t, i) for t, i, _ in pieces]
    tri_v = [verts[t] for t in np.flatnonzero(inside)] + [p for _, _, p in pieces]
    if not keys:
        return np.zeros((0, 3, 4)), np.zeros((0, 3, k), np.float32), np.zeros(0, np.int32)
    order = sorted(range(len(keys)), key=lambda i: keys[i])
    allv = np.stack([tri_v[i] for i in order])
    faces = np.array([fid[keys[i][0]] for i in order], dtype=np.int32)
    ok = (allv[:, :, 3] > 0).all(axis=1)
    allv, faces = allv[ok], faces[ok]
    iw = 1.0 / allv[:, :, 3]
    corners = np.empty(allv.shape[:2] + (4,))
    corners[:, :, 0] = (allv[:, :, 0] * iw + 1.0) * (0.5 * width)
    corners[:, :, 1] = (1.0 - allv[:, :, 1] * iw) * (0.5 * height)
    corners[:, :, 2] = allv[:, :, 2] * iw
    corners[:, :, 3] = iw
    return corners, allv[:, :, 4:].astype(np.float32), faces


def rasterize_screen(
    corners: np.ndarray,
    attributes: Optional[np.ndarray],
    face_id: Optional[np.ndarray],
    width: int,
    height: int,
    *,
    cull_backfaces: bool = False,
    depth_test: bool = True,
    count_coverage: bool = False,
) -> Dict[str, np.ndarray]:
    """The z-buffer over screen-space triangles: depth, face, attributes (and coverage)."""
    corners = np.asarray(corners, dtype=np.float64).reshape(-1, 3, 4)
    n = len(corners)
    k = 0 if attributes is None else np.asarray(attributes).shape[2]
    attr = None if attributes is None else np.asarray(attributes, dtype=np.float32).astype(np.float64)
    fid = np.arange(n, dtype=np.int32) if face_id is None else np.asarray(face_id, dtype=np.int32)
    depth = np.full((height, width), np.inf)
    face = np.full((height, width), -1, dtype=np.int32)
    out_attr = np.zeros((height, width, k), dtype=np.float32)
    coverage = np.zeros((height, width), dtype=np.int32)
    X = np.floor(corners[:, :, 0] * float(SUB) + 0.5).astype(np.int64)
    Y = np.floor(corners[:, :, 1] * float(SUB) + 0.5).astype(np.int64)
    for t in range(n):
        x, y = X[t].copy(), Y[t].copy()
        area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0])
        if area == 0:
            continue
        back = area > 0
        if back and cull_backfaces:
            continue
        corner = np.array([0, 1, 2])
        if not back:
            corner = np.array([0, 2, 1])
            x, y, area = x[corner], y[corner], -area
        ix0 = max(0, -((-(x.min() - SUB // 2)) // SUB))
        ix1 = min(width - 1, (x.max() - SUB // 2) // SUB)
        iy0 = max(0, -((-(y.min() - SUB // 2)) // SUB))
        iy1 = min(height - 1, (y.max() - SUB // 2) // SUB)
        if ix0 > ix1 or iy0 > iy1:
            continue
        px = np.arange(ix0, ix1 + 1, dtype=np.int64)[None, :] * SUB + SUB // 2
        py = np.arange(iy0, iy1 + 1, dtype=np.int64)[:, None] * SUB + SUB // 2
        E = []
        inside = np.ones((iy1 - iy0 + 1, ix1 - ix0 + 1), dtype=bool)
        for e in range(3):
            a, b = (e + 1) % 3, (e + 2) % 3
            ex, ey = x[b] - x[a], y[b] - y[a]
            value = ex * (py - y[a]) - ey * (px - x[a])
            bias = 0 if (ey < 0 or (ey == 0 and ex > 0)) else -1
            inside &= value + bias >= 0
            E.append(value)
        if not inside.any():
            continue
        fx, fy = corners[t, corner, 0].copy(), corners[t, corner, 1].copy()
        farea = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fy[1] - fy[0]) * (fx[2] - fx[0])
        if not farea > 0:  # snapping flipped a sliver: interpolate on the snapped corners
            fx, fy = x / float(SUB), y / float(SUB)
            farea = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fy[1] - fy[0]) * (fx[2] - fx[0])
        inv_farea = 1.0 / farea
        cx = np.arange(ix0, ix1 + 1, dtype=np.float64)[None, :] + 0.5
        cy = np.arange(iy0, iy1 + 1, dtype=np.float64)[:, None] + 0.5
        b0 = ((fx[2] - fx[1]) * (cy - fy[1]) - (fy[2] - fy[1]) * (cx - fx[1])) * inv_farea
        b1 = ((fx[0] - fx[2]) * (cy - fy[2]) - (fy[0] - fy[2]) * (cx - fx[2])) * inv_farea
        b2 = ((fx[1] - fx[0]) * (cy - fy[0]) - (fy[1] - fy[0]) * (cx - fx[0])) * inv_farea
        z = corners[t, corner, 2]
        zz = b0 * z[0] + b1 * z[1] + b2 * z[2]
        window = (slice(iy0, iy1 + 1), slice(ix0, ix1 + 1))
        coverage[window] += inside
        write = inside & (zz <= 1.0)
        if depth_test:
            write &= zz < depth[window]
        depth[window] = np.where(write, zz, depth[window])
        face[window] = np.where(write, fid[t], face[window])
        if k and attr is not None:
            iw = corners[t, corner, 3]
            q0, q1, q2 = b0 * iw[0], b1 * iw[1], b2 * iw[2]
            inv_q = 1.0 / (q0 + q1 + q2)
            a0, a1, a2 = attr[t, corner[0]], attr[t, corner[1]], attr[t, corner[2]]
            value = ((q0[..., None] * a0 + q1[..., None] * a1 + q2[..., None] * a2) * inv_q[..., None]).astype(
                np.float32
            )
            out_attr[window] = np.where(write[..., None], value, out_attr[window])
    result = {"depth": depth.astype(np.float32), "face": face, "attributes": out_attr}
    if count_coverage:
        result["coverage"] = coverage
    return result


def rasterize(
    clip: np.ndarray,
    triangles: np.ndarray,
    face_id: Optional[np.ndarray],
    attributes: Optional[np.ndarray],
    width: int,
    height: int,
    *,
    cull_backfaces: bool = True,
    depth_test: bool = True,
) -> Dict[str, np.ndarray]:
    """Clip, project and z-buffer: the reference for ``shapekit.rendering.rasterize``."""
    corners, attr, faces = clip_to_screen(clip, triangles, face_id, attributes, width, height)
    return rasterize_screen(
        corners,
        attr if attributes is not None else None,
        faces,
        width,
        height,
        cull_backfaces=cull_backfaces,
        depth_test=depth_test,
    )


def text_zbuffer(
    clip: np.ndarray, triangles: np.ndarray, width: int, height: int, *, cull_backfaces: bool = True
) -> Dict[str, np.ndarray]:
    """The course text's depth-buffer algorithm as it states it: the buffer cleared to 0 (the
    back clipping plane), depth normalised to [0, 1] with 1 at the front plane, and each
    polygon, one at a time, writing the pixels where its depth z > depthbuffer(x, y). The
    pixels and their depths come from :func:`rasterize_screen`, one triangle at a time.
    Returns ``depth`` (H, W) in the text's convention and ``face`` (H, W) (-1 empty)."""
    corners, _, faces = clip_to_screen(clip, triangles, None, None, width, height)
    depth = np.zeros((height, width))
    face = np.full((height, width), -1, dtype=np.int32)
    for t in range(len(corners)):
        alone = rasterize_screen(
            corners[t : t + 1], None, faces[t : t + 1], width, height, cull_backfaces=cull_backfaces
        )
        drawn = alone["face"] >= 0
        z = np.where(drawn, (1.0 - alone["depth"].astype(np.float64)) / 2.0, -np.inf)
        write = z > depth
        depth[write], face[write] = z[write], faces[t]
    return {"depth": depth, "face": face}


# ---------------------------------------------------------------------------------- shading
def shade(
    base: np.ndarray,
    normal: np.ndarray,
    points: np.ndarray,
    eye: Optional[np.ndarray],
    forward: np.ndarray,
    lights: Sequence[Any],
    ambient: float,
    diffuse: float,
    specular: float,
    shininess: float,
    visibility: Optional[np.ndarray] = None,
    specular_model: str = "blinn",
) -> np.ndarray:
    """Phong reflection (the C++ shading's reference): ambient * base + sum over lights of
    color * intensity * visible * (diffuse * base * max(0, N.L) + specular * [N.L > 0]
    max(0, S)^shininess), S = N.H with Blinn's half vector (``"blinn"``) or S = R.V with the
    reflection R = 2 (N.L) N - L (``"phong"``)."""
    base = np.broadcast_to(np.asarray(base, float), points.shape)
    out = ambient * base
    to_eye = -np.broadcast_to(forward, points.shape) if eye is None else eye - points
    to_eye = to_eye / np.maximum(np.linalg.norm(to_eye, axis=-1, keepdims=True), 1e-300)
    for i, light in enumerate(lights):
        if hasattr(light, "position") and not hasattr(light, "direction"):
            L = light.position - points
            n = np.linalg.norm(L, axis=-1, keepdims=True)
            L = L / np.where(n > 0, n, 1.0)
        else:
            L = np.broadcast_to(-np.asarray(light.direction), points.shape)
        ndl = np.einsum("...i,...i->...", normal, L)
        term = diffuse * base * np.maximum(ndl, 0.0)[..., None]
        if specular:
            if specular_model == "phong":
                r = 2 * ndl[..., None] * normal - L
                s = np.maximum(np.einsum("...i,...i->...", r, to_eye), 0.0)
            else:
                h = L + to_eye
                h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-300)
                s = np.maximum(np.einsum("...i,...i->...", normal, h), 0.0)
            term = term + specular * np.where(ndl > 0, s**shininess, 0.0)[..., None]
        if visibility is not None:
            term = term * np.asarray(visibility[i], dtype=np.float64)[..., None]
        out = out + term * (np.asarray(light.color) * light.intensity)
    return np.asarray(out)


def shade_image(
    mode: str,
    face: np.ndarray,
    attributes: np.ndarray,
    face_normals: np.ndarray,
    face_points: Optional[np.ndarray],
    face_base: Optional[np.ndarray],
    background: Any,
    as_float: bool,
    **params: Any,
) -> np.ndarray:
    """The C++ shade_image in numpy: background where face < 0, else the face's flat colour,
    the interpolated Gouraud colour or per-pixel Phong; clamped and rounded to uint8."""
    drawn = face >= 0
    image = np.empty(face.shape + (3,))
    image[...] = np.asarray(background, float)
    if mode == "flat":
        assert face_base is not None and face_points is not None, "flat shading needs each face's colour and point"
        f = face[drawn]
        base = np.broadcast_to(face_base, face_normals.shape)
        image[drawn] = shade(base[f], face_normals[f], face_points[f], **params)
    elif mode == "gouraud":
        image[drawn] = attributes[drawn][:, :3]
    else:
        a = attributes[drawn].astype(np.float64)
        n = a[:, 0:3] / np.maximum(np.linalg.norm(a[:, 0:3], axis=1, keepdims=True), 1e-300)
        image[drawn] = shade(a[:, 6:9], n, a[:, 3:6], **params)
    image = np.clip(image, 0.0, 1.0)
    return image.astype(np.float32) if as_float else np.floor(image * 255.0 + 0.5).astype(np.uint8)


# ---------------------------------------------------------------------------------- A-buffer
GRID = 4  # 4 x 4 subsamples per pixel at ((2 i + 1) / 8, (2 j + 1) / 8)


def abuffer(
    clip: np.ndarray,
    triangles: np.ndarray,
    face_id: Optional[np.ndarray],
    attributes: Optional[np.ndarray],
    width: int,
    height: int,
    *,
    cull_backfaces: bool = True,
    quads: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]] = None,
) -> Dict[str, np.ndarray]:
    """The A-buffer in numpy (the C++ abuffer's reference): per pixel, fragments of every
    triangle whose pixel-centre box (widened by one pixel) reaches it, each with a 4x4 coverage
    mask from the snapped edge functions, the depth and the r, g, b, opacity attributes at the
    pixel centre; composited front to back per subsample. With ``quads`` (face_quad, corners,
    rgba) a fragment of a quad face takes the bilinear mix of its quad's corner colours at the
    (u, v) of the world point in attributes 4..6. Returns ``rgba`` (H, W, 4) float32."""
    corners, attr, fids = clip_to_screen(clip, triangles, face_id, attributes, width, height)
    attr = attr.astype(np.float64)
    fragments: Dict[Tuple[int, int], List[Any]] = {}
    X = np.floor(corners[:, :, 0] * float(SUB) + 0.5).astype(np.int64)
    Y = np.floor(corners[:, :, 1] * float(SUB) + 0.5).astype(np.int64)
    offsets = (2 * np.arange(GRID) + 1) * SUB // (2 * GRID)  # 32, 96, 160, 224
    for t in range(len(corners)):
        x, y = X[t].copy(), Y[t].copy()
        area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0])
        if area == 0 or (area > 0 and cull_backfaces):
            continue
        corner = np.array([0, 1, 2]) if area > 0 else np.array([0, 2, 1])
        x, y = x[corner], y[corner]
        ix0 = max(0, -((-(x.min() - SUB // 2)) // SUB))
        ix1 = min(width - 1, (x.max() - SUB // 2) // SUB)
        iy0 = max(0, -((-(y.min() - SUB // 2)) // SUB))
        iy1 = min(height - 1, (y.max() - SUB // 2) // SUB)
        if ix0 > ix1 or iy0 > iy1:
            continue  # no pixel centre in the box: dropped at set-up, as by the z-buffer
        fx, fy = corners[t, corner, 0].copy(), corners[t, corner, 1].copy()
        farea = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fy[1] - fy[0]) * (fx[2] - fx[0])
        if not farea > 0:
            fx, fy = x / float(SUB), y / float(SUB)
            farea = (fx[1] - fx[0]) * (fy[2] - fy[0]) - (fy[1] - fy[0]) * (fx[2] - fx[0])
        edges = []
        for e in range(3):
            a, b = (e + 1) % 3, (e + 2) % 3
            ex, ey = x[b] - x[a], y[b] - y[a]
            edges.append((ex, ey, x[a], y[a], 0 if (ey < 0 or (ey == 0 and ex > 0)) else -1))

        def covered(px: Any, py: Any, edges: List[Tuple[Any, Any, Any, Any, int]] = edges) -> bool:
            return all(ex * (py - ya) - ey * (px - xa) + bias >= 0 for ex, ey, xa, ya, bias in edges)

        for py in range(max(0, iy0 - 1), min(height - 1, iy1 + 1) + 1):
            for px in range(max(0, ix0 - 1), min(width - 1, ix1 + 1) + 1):
                mask = np.array([covered(px * SUB + ox, py * SUB + oy) for oy in offsets for ox in offsets])
                centre = ix0 <= px <= ix1 and iy0 <= py <= iy1 and covered(px * SUB + SUB // 2, py * SUB + SUB // 2)
                if not mask.any() and not centre:
                    continue
                cx, cy = px + 0.5, py + 0.5
                bary = np.array(
                    [
                        ((fx[2] - fx[1]) * (cy - fy[1]) - (fy[2] - fy[1]) * (cx - fx[1])) / farea,
                        ((fx[0] - fx[2]) * (cy - fy[2]) - (fy[0] - fy[2]) * (cx - fx[2])) / farea,
                        ((fx[1] - fx[0]) * (cy - fy[0]) - (fy[1] - fy[0]) * (cx - fx[0])) / farea,
                    ]
                )
                z = float(bary @ corners[t, corner, 2])
                if not z <= 1.0:
                    continue
                q = bary * corners[t, corner, 3]
                value = (q @ attr[t, corner]) / q.sum()
                row = -1 if quads is None or not 0 <= fids[t] < len(quads[0]) else int(quads[0][fids[t]])
                if quads is not None and row >= 0:
                    position = value[4:7].astype(np.float32).astype(np.float64)
                    uv = bilinear_coordinates(quads[1][row][None], position[None], 8)[0]
                    if np.isfinite(uv).all():
                        u, v = uv
                        w = np.array([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v])
                        value = np.concatenate([w @ quads[2][row].astype(np.float64), value[4:]])
                rgba = np.clip(value[:4].astype(np.float32), 0.0, 1.0).astype(np.float64)
                fragments.setdefault((py, px), []).append((z, t, mask, rgba))
    out = np.zeros((height, width, 4), dtype=np.float32)
    for (py, px), frags in fragments.items():
        frags.sort(key=lambda f: (f[0], f[1]))
        T = np.ones(GRID * GRID)
        C = np.zeros((GRID * GRID, 3))
        for _, _, mask, rgba in frags:
            use = mask & (T > 1e-6)
            C[use] += (T[use] * rgba[3])[:, None] * rgba[:3]
            T[use] *= 1.0 - rgba[3]
        alpha = 1.0 - T.sum() / (GRID * GRID)
        if alpha > 0:
            out[py, px, :3] = C.sum(axis=0) / (GRID * GRID) / alpha
        out[py, px, 3] = alpha
    return {"rgba": out}
