"""Performance-based animation: BVH motion capture, forward kinematics, linear blend skinning.

Exported through :mod:`shapekit.animate`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _checks, _core
from ._files import PathLike, write_bytes
from .mesh import Mesh, as_mesh

__all__ = ["Skeleton", "MotionCapture", "read_bvh", "write_bvh", "skinning_weights", "skin"]

_CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


def _axis_rotations(axis: int, degrees: np.ndarray) -> np.ndarray:
    """(F, 4, 4) rotations by ``degrees`` about axis 0, 1 or 2 (right-handed, column vectors)."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    m = np.zeros(a.shape + (4, 4))
    m[..., 3, 3] = 1.0
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m[..., axis, axis] = 1.0
    m[..., i, i], m[..., i, j], m[..., j, i], m[..., j, j] = c, -s, s, c
    return m


class Skeleton:
    """A joint hierarchy: ``names`` (J,), ``parents`` (J,) with -1 for the root and every
    parent listed before its children, ``offsets`` (J, 3) of each joint from its parent in the
    parent's frame, and ``channels`` per joint (names from ``Xposition`` .. ``Zrotation``;
    end sites have none). A joint's local transform is the translation by offset plus its
    position channels, then its rotation channels applied in the listed order (so
    ``Zrotation Xrotation Yrotation`` gives R = Rz Rx Ry), angles in degrees."""

    def __init__(
        self, names: Sequence[str], parents: Sequence[int], offsets: Any, channels: Sequence[Sequence[str]]
    ) -> None:
        self.names = list(names)
        self.parents = np.asarray(parents, dtype=np.int64)
        self.offsets = np.asarray(offsets, dtype=float).reshape(-1, 3)
        self.channels = [list(c) for c in channels]
        j = len(self.names)
        if not (len(self.parents) == len(self.offsets) == len(self.channels) == j):
            raise ValueError(
                f"{j} names, {len(self.parents)} parents, {len(self.offsets)} offsets and "
                f"{len(self.channels)} channel lists"
            )
        for k, p in enumerate(self.parents):
            if not -1 <= p < k:
                raise ValueError(f"joint {k} ({self.names[k]!r}) has parent {int(p)}: parents must come first")
            for c in self.channels[k]:
                if c not in _CHANNELS:
                    raise ValueError(f"joint {self.names[k]!r} has unknown channel {c!r}")
        starts = np.cumsum([0] + [len(c) for c in self.channels])
        self.channel_starts = starts[:-1]
        self.n_channels = int(starts[-1])

    @property
    def n_joints(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """The index of joint ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no joint named {name!r}; joints: {self.names}") from None

    def _motion(self, motion: Any) -> np.ndarray:
        m = np.zeros((1, self.n_channels)) if motion is None else np.asarray(motion, dtype=float)
        if m.ndim == 1:
            m = m[None]
        if m.ndim != 2 or m.shape[1] != self.n_channels:
            raise ValueError(f"motion must have shape (frames, {self.n_channels}), got {m.shape}")
        return m

    def local_transforms(self, motion: Any = None) -> np.ndarray:
        """(F, J, 4, 4) local transforms for ``motion`` (F, channels) (None: the rest pose)."""
        m = self._motion(motion)
        local = np.zeros((len(m), self.n_joints, 4, 4))
        for k in range(self.n_joints):  # per joint, vectorised over frames
            t = np.tile(np.eye(4), (len(m), 1, 1))
            t[:, :3, 3] = self.offsets[k]
            rotation = np.tile(np.eye(4), (len(m), 1, 1))
            for c, name in enumerate(self.channels[k]):
                value = m[:, self.channel_starts[k] + c]
                axis = "XYZ".index(name[0])
                if name.endswith("position"):
                    t[:, axis, 3] += value
                else:
                    rotation = rotation @ _axis_rotations(axis, value)
            local[:, k] = t @ rotation
        return local

    def global_transforms(self, motion: Any = None, root: Any = None) -> np.ndarray:
        """(F, J, 4, 4) joint-to-world transforms by forward kinematics: each joint's global
        transform is its parent's times its local one; ``root`` (4x4) places the whole figure."""
        return self._compose(self.local_transforms(motion), root)

    def _compose(self, local: np.ndarray, root: Any = None) -> np.ndarray:
        world = np.empty_like(local)
        for k, p in enumerate(self.parents):
            world[:, k] = local[:, k] if p < 0 else world[:, p] @ local[:, k]
        if root is not None:
            world = np.asarray(root, dtype=float).reshape(4, 4) @ world
        return world

    def joint_positions(self, motion: Any = None) -> np.ndarray:
        """(F, J, 3) world positions of the joints."""
        return self.global_transforms(motion)[..., :3, 3]

    def bones(self) -> np.ndarray:
        """(B, 2) (parent, child) joint index pairs."""
        child = np.flatnonzero(self.parents >= 0)
        return np.column_stack([self.parents[child], child])


class MotionCapture:
    """A recorded performance: a :class:`Skeleton` and ``motion`` (F, channels) sampled every
    ``frame_time`` seconds, as a BVH file holds it."""

    def __init__(self, skeleton: Skeleton, motion: Any, frame_time: float) -> None:
        self.skeleton = skeleton
        self.motion = skeleton._motion(motion)
        if not float(frame_time) > 0:
            raise ValueError(f"frame_time must be positive, got {frame_time!r}")
        self.frame_time = float(frame_time)

    @property
    def n_frames(self) -> int:
        return len(self.motion)

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_time

    @property
    def duration(self) -> float:
        return (self.n_frames - 1) * self.frame_time

    def frame(self, t: Any) -> np.ndarray:
        """The frame index nearest each time ``t`` (seconds), clamped to the recording."""
        return np.asarray(
            np.clip(np.rint(np.asarray(t, dtype=float) / self.frame_time), 0, self.n_frames - 1).astype(np.intp)
        )

    def global_transforms(self, frames: Any = None) -> np.ndarray:
        """(F, J, 4, 4) joint transforms of ``frames`` (indices; all when None)."""
        m = self.motion if frames is None else self.motion[np.asarray(frames, dtype=np.intp).reshape(-1)]
        return self.skeleton.global_transforms(m)

    def joint_positions(self, frames: Any = None) -> np.ndarray:
        """(F, J, 3) joint positions of ``frames``."""
        return self.global_transforms(frames)[..., :3, 3]

    def sample(self, t: Any) -> np.ndarray:
        """(T, J, 4, 4) joint transforms at any times ``t`` (seconds, clamped to the recording),
        between the recorded frames: each joint's local rotation by slerp and its local
        translation linearly, then forward kinematics. This replays a capture on a timeline of
        another frame rate; at the frame times it gives the recorded poses."""
        from .animate import quaternion_from_matrix, quaternion_to_matrix, slerp

        f = np.clip(np.atleast_1d(np.asarray(t, dtype=float)) / self.frame_time, 0, self.n_frames - 1)
        i0 = np.minimum(np.floor(f).astype(np.intp), max(self.n_frames - 2, 0))
        i1 = np.minimum(i0 + 1, self.n_frames - 1)
        u = f - i0
        local = self.skeleton.local_transforms(self.motion)  # (F, J, 4, 4)
        q = quaternion_from_matrix(local[..., :3, :3])  # (F, J, 4)
        blended = np.zeros((len(f), self.skeleton.n_joints, 4, 4))
        blended[..., 3, 3] = 1.0
        blended[..., :3, :3] = quaternion_to_matrix(slerp(q[i0], q[i1], np.broadcast_to(u[:, None], q[i0].shape[:2])))
        blended[..., :3, 3] = (1 - u)[:, None, None] * local[i0, :, :3, 3] + u[:, None, None] * local[i1, :, :3, 3]
        return self.skeleton._compose(blended)


# ---------------------------------------------------------------------------- BVH files
def read_bvh(path: Union[str, "os.PathLike[str]"]) -> MotionCapture:
    """Read a BVH motion-capture file (HIERARCHY with ROOT / JOINT / End Site blocks, OFFSET and
    CHANNELS, then MOTION with Frames, Frame Time and one line of channel values per frame).
    End sites become joints named ``<parent>_end`` without channels. Errors name the file and
    line."""
    path = Path(path)
    lines = path.read_text().splitlines()
    names: List[str] = []
    parents: List[int] = []
    offsets: List[List[float]] = []
    channels: List[List[str]] = []
    stack: List[int] = []
    pending: Optional[Tuple[str, int]] = None
    i = 0

    def fail(message: str) -> ValueError:
        return ValueError(f"{path}:{i + 1}: {message}")

    def numbers(words: List[str], count: int, what: str) -> List[float]:
        try:
            values = [float(w) for w in words]
        except ValueError:
            raise fail(f"{what} must be numbers, got {' '.join(words)!r}") from None
        if len(values) != count:
            raise fail(f"{what} needs {count} numbers, got {len(values)}")
        return values

    while i < len(lines) and not lines[i].strip():
        i += 1
    if i >= len(lines) or lines[i].strip() != "HIERARCHY":
        raise fail("a BVH file starts with HIERARCHY")
    i += 1
    while i < len(lines):
        words = lines[i].split()
        i += 1
        if not words:
            continue
        key = words[0]
        if key in ("ROOT", "JOINT"):
            if (key == "ROOT") != (not stack):
                i -= 1
                raise fail(f"{key} where a {'ROOT' if not stack else 'JOINT'} was expected")
            pending = (" ".join(words[1:]) or f"joint{len(names)}", stack[-1] if stack else -1)
        elif key == "End":
            if not stack:
                i -= 1
                raise fail("End Site outside a joint")
            pending = (names[stack[-1]] + "_end", stack[-1])
        elif key == "{":
            if pending is None:
                i -= 1
                raise fail("'{' without a joint")
            names.append(pending[0])
            parents.append(pending[1])
            offsets.append([0.0, 0.0, 0.0])
            channels.append([])
            stack.append(len(names) - 1)
            pending = None
        elif key == "}":
            if not stack:
                i -= 1
                raise fail("unbalanced '}'")
            stack.pop()
        elif key == "OFFSET":
            i -= 1
            offsets[stack[-1]] = numbers(words[1:], 3, "OFFSET")
            i += 1
        elif key == "CHANNELS":
            i -= 1
            try:
                count = int(words[1])
            except (IndexError, ValueError):
                raise fail("CHANNELS needs a count") from None
            if len(words) != count + 2 or any(c not in _CHANNELS for c in words[2:]):
                raise fail(f"CHANNELS {count} needs {count} names from {', '.join(_CHANNELS)}")
            channels[stack[-1]] = words[2:]
            i += 1
        elif key == "MOTION":
            break
        else:
            i -= 1
            raise fail(f"unexpected {key!r} in the hierarchy")
    if stack or not names:
        raise fail("the hierarchy ends before its blocks close" if stack else "no MOTION section")
    skeleton = Skeleton(names, parents, offsets, channels)
    header: Dict[str, Any] = {}
    while i < len(lines) and len(header) < 2:
        text = lines[i].strip()
        i += 1
        if not text:
            continue
        key, _, value = text.partition(":")
        if key.strip() not in ("Frames", "Frame Time"):
            i -= 1
            raise fail(f"expected 'Frames:' and 'Frame Time:', got {text!r}")
        try:
            header[key.strip()] = float(value)
        except ValueError:
            i -= 1
            raise fail(f"{key.strip()} must be a number, got {value.strip()!r}") from None
    if len(header) < 2:
        raise fail("the MOTION section needs 'Frames:' and 'Frame Time:'")
    n_frames = int(header["Frames"])
    rows: List[List[float]] = []
    while i < len(lines) and len(rows) < n_frames:
        if lines[i].strip():
            rows.append(numbers(lines[i].split(), skeleton.n_channels, f"frame {len(rows)}"))
        i += 1
    if len(rows) != n_frames:
        raise fail(f"Frames: {n_frames} but {len(rows)} frame lines")
    return MotionCapture(skeleton, np.array(rows).reshape(n_frames, skeleton.n_channels), header["Frame Time"])


def write_bvh(path: PathLike, capture: MotionCapture) -> None:
    """Write ``capture`` as a BVH file (joints named ``*_end`` without channels and without
    children are written as End Sites)."""
    s = capture.skeleton
    children: List[List[int]] = [[] for _ in range(s.n_joints)]
    for k, p in enumerate(s.parents):
        if p >= 0:
            children[p].append(k)
    out = ["HIERARCHY"]

    def block(k: int, depth: int) -> None:
        pad = "  " * depth
        end_site = not s.channels[k] and not children[k] and s.parents[k] >= 0
        out.append(pad + ("End Site" if end_site else ("ROOT " if s.parents[k] < 0 else "JOINT ") + s.names[k]))
        out.append(pad + "{")
        out.append(pad + "  OFFSET " + " ".join(repr(float(v)) for v in s.offsets[k]))
        if not end_site:
            out.append(pad + f"  CHANNELS {len(s.channels[k])} " + " ".join(s.channels[k]))
        for c in children[k]:
            block(c, depth + 1)
        out.append(pad + "}")

    for root in np.flatnonzero(s.parents < 0):
        block(int(root), 0)
    out += ["MOTION", f"Frames: {capture.n_frames}", f"Frame Time: {capture.frame_time!r}"]
    out += [" ".join(repr(float(v)) for v in row) for row in capture.motion]
    write_bytes(path, ("\n".join(out) + "\n").encode())


# ---------------------------------------------------------------------------- skinning
def _segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(np.einsum("vbk,bk->vb", points[:, None, :] - a[None], ab) / length2, 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.asarray(np.linalg.norm(points[:, None, :] - closest, axis=2))


def skinning_weights(
    vertices: Any, skeleton: Skeleton, motion: Any = None, *, influences: int = 2, power: float = 4.0
) -> Tuple[np.ndarray, np.ndarray]:
    """Automatic skinning weights: each vertex is bound to the ``influences`` nearest bones of
    ``skeleton`` in the pose ``motion`` (the rest pose when None), weighted by inverse distance
    to the ``power``, normalised to sum 1. A bone moves with its parent joint. Returns
    (joints (V, k) int32, weights (V, k)). O(V B) for B bones."""
    v = vertices.vertices if isinstance(vertices, Mesh) else np.asarray(vertices, dtype=float)
    bones = skeleton.bones()
    if len(bones) == 0:
        raise ValueError("the skeleton has no bones")
    joints = skeleton.joint_positions(motion)[0]
    d = _segment_distances(v, joints[bones[:, 0]], joints[bones[:, 1]])
    k = min(int(influences), len(bones))
    nearest = np.argsort(d, axis=1, kind="stable")[:, :k]
    w = 1.0 / np.maximum(np.take_along_axis(d, nearest, axis=1), 1e-9) ** float(power)
    w /= w.sum(axis=1, keepdims=True)
    return bones[nearest, 0].astype(np.int32), w


def skin(mesh: Any, joints: Any, weights: Any, bind: Any, pose: Any) -> Union[Mesh, List[Mesh]]:
    """Linear blend skinning of ``mesh`` (the rest shape, bound in the pose whose global joint
    transforms are ``bind`` (J, 4, 4)): each vertex moves to Σ_k w_k P_k B_k⁻¹ v over its
    joints (V, k) and weights (V, k), P the posed transforms ``pose`` (J, 4, 4) or a sequence
    of poses (F, J, 4, 4) for one Mesh per frame. Runs in C++ over all vertices."""
    mesh = as_mesh(mesh)
    j = np.ascontiguousarray(np.asarray(joints, dtype=np.int32))
    w = np.ascontiguousarray(np.asarray(weights, dtype=float))
    if j.ndim == 1:
        j, w = j[:, None], w[:, None]
    bind = np.asarray(bind, dtype=float)
    pose = np.asarray(pose, dtype=float)
    single = pose.ndim == 3
    poses = pose[None] if single else pose
    if bind.ndim != 3 or bind.shape[1:] != (4, 4) or poses.shape[1:] != bind.shape:
        raise ValueError(
            f"bind must be (J, 4, 4) and pose (J, 4, 4) or (F, J, 4, 4) alike, got {bind.shape} and {pose.shape}"
        )
    inverse_bind = np.linalg.inv(bind)
    frames = []
    for p in poses:  # per frame; each frame is one C++ call over all vertices
        matrices = np.ascontiguousarray(p @ inverse_bind)
        out = _checks.animate.skin(
            _core.animation.linear_blend_skin(mesh.vertices, j, w, matrices), mesh.vertices, j, w, matrices
        )
        frames.append(Mesh(out, (mesh.face_offsets, mesh.face_indices)))
    return frames[0] if single else frames
