"""``shapekit render``: pictures of mesh files."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import List

from ..rendering import Camera, render_mesh, save_image, three_point_lights
from .common import _for_each, _inputs, _load, _output_plan, _outputs_arguments, _say
from .registry import EXIT_USAGE, CommandError, command


def _render_arguments(p: argparse.ArgumentParser) -> None:
    _outputs_arguments(p, "image")
    p.add_argument("--size", default="512x512", help="WIDTHxHEIGHT in pixels, or N for N x N (default 512x512)")
    p.add_argument(
        "--format",
        default="png",
        help="the image format with --output-dir: png (default), jpg or webp; "
        "with --output the file's extension decides",
    )
    p.add_argument("--samples", type=int, default=2, help="anti-aliasing: samples x samples per pixel (default 2)")
    p.add_argument("--shading", default="phong", choices=("flat", "gouraud", "phong"), help="default: phong")
    p.add_argument("--view", default="1,0.8,1.6", help="direction from the mesh towards the eye, x,y,z")
    p.add_argument("--color", default="0.8,0.8,0.8", help="base colour r,g,b in [0, 1]")
    p.add_argument("--no-cull", action="store_true", help="draw back faces too (open meshes)")
    p.add_argument("-r", "--recursive", action="store_true", help="search folders recursively")


def _floats(text: str, n: int, name: str) -> List[float]:
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise CommandError(f"{name} needs {n} comma-separated numbers, got {text!r}")
    return values


_IMAGE_FORMATS = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".webp": "WEBP"}


@command("render", "render meshes to images (z-buffer; PNG, JPEG or WebP)", _render_arguments)
def render(args: argparse.Namespace) -> int:
    """Render each mesh with a camera framing it from --view, three-point lights, Phong shading
    with hard edges kept and --samples anti-aliasing, to the image format of the file name."""
    parts = args.size.lower().split("x")
    try:
        width, height = (int(parts[0]), int(parts[0])) if len(parts) == 1 else (int(x) for x in parts)
    except ValueError:
        raise CommandError(f"--size must be WIDTHxHEIGHT or N, e.g. 512x512 or 512, got {args.size!r}") from None
    if width < 1 or height < 1:
        raise CommandError(f"--size must be positive, got {args.size!r}")
    view, color = _floats(args.view, 3, "--view"), _floats(args.color, 3, "--color")
    suffix = Path(args.output).suffix.lower() if args.output else "." + args.format.lower().lstrip(".")
    if suffix not in _IMAGE_FORMATS:
        raise CommandError(f"render writes {', '.join(sorted(_IMAGE_FORMATS))} images, not {suffix!r}", EXIT_USAGE)
    outputs = _output_plan(_inputs(args), args, suffix)

    def work(path: Path) -> None:
        mesh = _load(path, args)
        camera = Camera.framing(mesh.vertices, direction=view, width=width, height=height)
        image = render_mesh(
            mesh,
            camera,
            shading=args.shading,
            color=color,
            cull_backfaces=not args.no_cull,
            lights=three_point_lights(camera),
            samples=args.samples,
        )
        save_image(outputs[path], image)
        _say(args, f"{path} -> {outputs[path]}")

    return _for_each(list(outputs), args, work, "render")
