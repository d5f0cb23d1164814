"""Write the type stubs (``.pyi``) of the compiled modules, shapekit._core and shapekit._cgal.

The stubs are checked in beside the package's Python files (``python/shapekit/_core/*.pyi``,
``python/shapekit/_cgal/*.pyi``), so that mypy and editors see the compiled functions' signatures;
``tests/test_types.py`` regenerates them from the installed package and fails when the checked-in
files differ. After changing a binding: ``make build stubs``.

Usage: python packaging/generate_stubs.py [OUTPUT_ROOT]   (default: python, the source tree)
The Makefile pins pybind11-stubgen: another version words the same signatures differently.
"""

import importlib.util
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def compiled_modules() -> list:
    """The compiled modules the installed package has (a build without CGAL has no _cgal)."""
    return [name for name in ("shapekit._core", "shapekit._cgal") if importlib.util.find_spec(name) is not None]


def generate(output_root: Path) -> list:
    """Write the stubs under ``output_root/shapekit`` (replacing earlier ones) and return their paths,
    relative to ``output_root``, sorted."""
    with tempfile.TemporaryDirectory() as scratch:
        subprocess.run(
            [sys.executable, "-m", "pybind11_stubgen", *compiled_modules(), "-o", scratch, "--exit-code"]
            + ["--numpy-array-wrap-with-annotated"],
            check=True,
        )
        generated = Path(scratch, "shapekit")
        target = output_root / "shapekit"
        shutil.rmtree(target / "_core", ignore_errors=True)
        shutil.rmtree(target / "_cgal", ignore_errors=True)
        (target / "_cgal.pyi").unlink(missing_ok=True)  # the layout before _cgal had submodules
        written = []
        for stub in sorted(generated.rglob("*.pyi")):
            relative = stub.relative_to(generated)
            (target / relative).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(stub, target / relative)
            written.append(Path("shapekit", relative))
        return written


if __name__ == "__main__":
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "python"
    for path in generate(root):
        print(root / path)
