"""The commands on closed meshes as solids: ``shapekit boolean`` (exact CSG) and ``voxelize``
(OpenVDB level sets)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from .. import csg, volume
from .._progress import BarFeed, progress
from ..batch import voxel_size_for
from .common import _cell, _for_each, _inputs, _load, _output_plan, _save, _say
from .registry import EXIT_OK, CommandError, command


def _boolean_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("operation", choices=("union", "difference", "intersection", "symmetric_difference"))
    p.add_argument("a", help="first operand: a closed, outward triangle mesh")
    p.add_argument("b", help="second operand")
    p.add_argument("-o", "--output", required=True, help="the result mesh file")


@command("boolean", "exact union, difference or intersection of two closed meshes (CGAL)", _boolean_arguments)
def boolean(args: argparse.Namespace) -> int:
    """Compute A op B exactly (CGAL corefinement). Operands must be closed, free of
    self-intersections and wound outward; the first failed check is reported."""
    a, b = _load(Path(args.a), args), _load(Path(args.b), args)
    bar = progress(total=1, desc="boolean", enabled=not args.no_progress, force=args.progress, delay=0.5)
    try:
        result = getattr(csg, args.operation)(a, b, progress=BarFeed(bar))
    finally:
        bar.close()
    _save(result, Path(args.output), binary=True)
    t = result.topology()
    print(
        f"{args.output}: {result.n_vertices} vertices, {result.n_faces} faces, volume "
        f"{_cell(t, 'signed_volume')}, genus {_cell(t, 'genus')}"
    )
    return EXIT_OK


# ------------------------------------------------------------------------------ voxelize


def _voxelize_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", help="closed mesh files or folders of them")
    where = p.add_mutually_exclusive_group()
    where.add_argument("-o", "--output", help="the .vdb file (one input only)")
    where.add_argument("-d", "--output-dir", help="a folder for one .vdb file per input")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--voxel-size", type=float, help="voxel edge length (length units)")
    size.add_argument(
        "--resolution",
        type=int,
        default=64,
        help="voxels along the longest bounding-box side when --voxel-size is not given (default 64)",
    )
    p.add_argument("--half-width", type=float, default=3.0, help="narrow band half width in voxels (default 3)")
    p.add_argument("--mesh", action="store_true", help="also write the level set's surface as <output>.obj")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


@command("voxelize", "signed-distance level sets of closed meshes (OpenVDB)", _voxelize_arguments)
def voxelize(args: argparse.Namespace) -> int:
    """Convert each closed mesh to an OpenVDB narrow-band signed distance level set and print
    its voxel count and enclosed volume; write it as .vdb with --output/--output-dir."""
    if args.voxel_size is not None and not (args.voxel_size > 0 and math.isfinite(args.voxel_size)):
        raise CommandError(f"--voxel-size must be positive, got {args.voxel_size}")
    if args.resolution < 1:
        raise CommandError(f"--resolution must be >= 1, got {args.resolution}")
    paths = _inputs(args)
    outputs = _output_plan(paths, args, ".vdb") if args.output or args.output_dir else dict.fromkeys(paths)

    def work(path: Path) -> None:
        mesh = _load(path, args)
        size = voxel_size_for(mesh, args.resolution, args.voxel_size)
        grid = volume.mesh_to_level_set(mesh, size, args.half_width, progress=args.operation_progress)
        text = (
            f"{path}: voxel size {size:.6g}, {grid.active_voxel_count} active voxels, enclosed volume "
            f"{grid.enclosed_volume():.6g} (mesh {_cell(mesh.topology(), 'signed_volume')})"
        )
        out = outputs[path]
        if out is not None:
            grid.save(out)
            text += f" -> {out}"
            if args.mesh:
                _save(grid.to_mesh(), out.with_suffix(".obj"), binary=True)
        _say(args, text)

    return _for_each(list(outputs), args, work, "voxelize")
