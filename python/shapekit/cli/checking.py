"""``shapekit check``: checked mode (shapekit.checked) over the areas' operations on files."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Callable, Dict

import numpy as np

from .. import repair, structures
from ..batch import voxel_size_for
from ..checked import LIMITS, checked, counts, reset_counts
from ..errors import CheckError
from ..mesh import Mesh
from ..rays import RayScene
from ..subdivision import subdivide
from ..volume import mesh_to_level_set
from .common import _for_each, _load, _say, expand_paths
from .registry import EXIT_DISAGREEMENT, command


def _check_topology(mesh: Mesh) -> None:
    mesh.topology()


def _check_normals(mesh: Mesh) -> None:
    mesh.face_normals()
    mesh.face_planes()
    for weighting in ("unweighted", "area", "angle"):
        mesh.vertex_normals(weighting)


def _check_adjacency(mesh: Mesh) -> None:
    mesh.vertex_neighbors()
    mesh.vertex_faces()


def _check_repair(mesh: Mesh) -> None:
    repair.orient_consistently(mesh)
    repair.weld_vertices(mesh)
    repair.remove_unreferenced_vertices(mesh)


def _check_structures(mesh: Mesh) -> None:
    structures.triangle_soup(mesh)
    if mesh.is_triangle_mesh and not mesh.split:
        structures.corner_table(mesh)


def _check_rays(mesh: Mesh) -> None:
    # 64 rays from a sphere around the mesh towards its centre: the reference is brute force.
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) + 1e-9
    directions = np.random.default_rng(0).normal(size=(64, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    scene = RayScene(mesh)
    scene.intersect(centre + radius * directions, -directions)


def _check_subdivision(mesh: Mesh) -> None:
    subdivide(mesh, "loop" if mesh.is_triangle_mesh else "catmull-clark", 1)


def _check_volume(mesh: Mesh) -> None:
    if mesh.topology().is_closed:  # level sets need a closed surface; open meshes have nothing to check
        mesh_to_level_set(mesh, voxel_size_for(mesh, 32))


def _counted() -> str:
    """What checked mode counted since the last reset: "12 calls checked, 1 skipped (RayScene.intersect
    over rays.pairs: 5e+07 rays (or points) x triangles)"."""
    found = counts()
    skipped = [
        f"{operation} over {name}: {LIMITS[name].size:g} {LIMITS[name].unit}" + (f", {n} calls" if n > 1 else "")
        for operation, c in found.items()
        for name, n in c.skipped.items()
    ]
    text = f"{sum(c.checked for c in found.values())} calls checked, {sum(c.n_skipped for c in found.values())} skipped"
    return text + (f" ({'; '.join(skipped)})" if skipped else "")


CHECKS: Dict[str, Callable[[Mesh], None]] = {
    "topology": _check_topology,
    "normals": _check_normals,
    "adjacency": _check_adjacency,
    "repair": _check_repair,
    "structures": _check_structures,
    "rays": _check_rays,
    "subdivision": _check_subdivision,
    "volume": _check_volume,
}
# subdivision and volume take seconds per 10k faces (their references are brute force), and a
# level set 32 voxels across misses features thinner than a voxel: opt-in with --only / --all.
DEFAULT_CHECKS = ("topology", "normals", "adjacency", "repair", "structures", "rays")


def _check_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", help="mesh files or folders of them")
    areas = p.add_mutually_exclusive_group()
    areas.add_argument(
        "--only",
        action="append",
        choices=sorted(CHECKS),
        metavar="AREA",
        help=f"run only these areas (repeatable): {', '.join(CHECKS)}; default: {', '.join(DEFAULT_CHECKS)}",
    )
    areas.add_argument("--all", action="store_true", help="every area, the slow ones too")
    p.add_argument(
        "--weld", action="store_true", help="merge bit-identical vertex positions first (STL files are always welded)"
    )
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command(
    "check", "compare the C++ results with the numpy reference on files (exit 3 on disagreement)", _check_arguments
)
def check(args: argparse.Namespace) -> int:
    """Run checked mode (shapekit.checked) on each file: every operation of the chosen areas is
    computed in C++ and by the plain-numpy reference, and compared. Prints one line per file with
    the calls checked and those skipped over a size limit (named), and the areas whose operations
    refuse the mesh (saying why); exits 3 if any result disagrees, 1 if a file could not be read,
    0 when all agree."""
    paths = expand_paths(args.inputs, args.recursive)
    areas = list(CHECKS) if args.all else args.only or list(DEFAULT_CHECKS)
    disagreements = 0
    args.quiet = True

    def work(path: Path) -> None:
        nonlocal disagreements
        start = time.perf_counter()
        reset_counts()
        refused: Dict[str, str] = {}  # area -> why its operations refuse this mesh: nothing to compare
        with checked():
            mesh = _load(path, args)
            for area in areas:
                try:
                    CHECKS[area](mesh)
                except CheckError as error:
                    disagreements += 1
                    _say(args, f"DIFFERS {path} [{area}]: {error}")
                    return
                except ValueError as error:
                    refused[area] = str(error)
        ran = [area for area in areas if area not in refused]
        _say(
            args,
            f"ok      {path} ({', '.join(ran)}; {time.perf_counter() - start:.2f} s; {_counted()}"
            + "".join(f"; {area} not run: {why}" for area, why in refused.items())
            + ")",
        )

    code = _for_each(paths, args, work, "check")
    return EXIT_DISAGREEMENT if disagreements else code
