"""The package's layers: a module imports at module level only modules listed before it in
LAYERS (the foundations, then the references and checks, the mesh, the areas, and what combines
areas), so the import graph has no cycle and a low module never depends on a high one. The
packages reference, _checks, csg and rendering count as one unit each (csg's own modules are
ordered in CSG_LAYERS here, rendering's in tests/test_rendering.py); imports inside functions
and under TYPE_CHECKING are not counted."""

import ast
from pathlib import Path

import shapekit

LAYERS = [
    # foundations: no shapekit imports, or only of each other in this order
    "errors",
    "transform",
    "topology",
    "_args",
    "_faces",
    "_teapot",
    "_procedural",
    "_timeline",
    "_batch_worker",
    "reference",
    "_files",
    "_optional",
    "checked",
    "_types",
    "_progress",
    "_checks",
    # the mesh every area takes and returns
    "mesh",
    # the areas
    "primitives",
    "io",
    "interop",
    "implicit",
    "curves",
    "surfaces",
    "fractals",
    "graph",
    "octree",
    "pointcloud",
    "polygons",
    "processing",
    "raster",
    "rays",
    "repair",
    "structures",
    "subdivision",
    "volume",
    "csg",
    "_flocking",
    "_image_morph",
    "_mocap",
    "_particles",
    "_rigid",
    # what combines areas
    "animate",
    "rendering",
    "viewer",
    "batch",
    "cli",
    "__main__",
    "__init__",
]

PACKAGE = Path(shapekit.__file__).parent


def _unit(parts):
    """The LAYERS entry of a module given by its path inside the package."""
    return parts[0] if len(parts) > 1 else parts[0].removesuffix(".py")


def _module_level_imports(path: Path, parts):
    """The LAYERS entries that a module's top-level statements import (relative or absolute)."""
    tree = ast.parse(path.read_text())
    statements = []
    for node in tree.body:
        if isinstance(node, ast.Try):
            statements += node.body
        elif not isinstance(node, ast.If):  # `if TYPE_CHECKING:` and version switches
            statements.append(node)
    package = list(parts[:-1])
    found = set()
    for node in statements:
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
            elif node.module and node.module.split(".")[0] == "shapekit":
                base = []
                node = ast.ImportFrom(module=".".join(node.module.split(".")[1:]) or None, names=node.names, level=1)
            else:
                continue
            target = base + (node.module.split(".") if node.module else [])
            if target:
                found.add(target[0])
            else:  # `from . import a, b`: the names are the modules
                found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] for a in node.names if a.name.startswith("shapekit.")}
    return found - {"_core", "_cgal"}  # the compiled modules depend on no Python module


def test_every_module_is_in_a_layer():
    units = {_unit(p.relative_to(PACKAGE).parts) for p in PACKAGE.rglob("*.py")}
    assert units == set(LAYERS), (sorted(units - set(LAYERS)), sorted(set(LAYERS) - units))


def test_modules_import_only_the_layers_before_them():
    wrong = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).parts
        unit = _unit(parts)
        allowed = set(LAYERS[: LAYERS.index(unit)]) | ({unit} if len(parts) > 1 else set())
        for imported in sorted(_module_level_imports(path, parts) - allowed):
            wrong.append(f"{'/'.join(parts)} imports {imported}")
    assert not wrong, wrong


# The modules of the csg package, each importing at module level only those before it.
CSG_LAYERS = ["operands", "reports", "solid", "booleans", "surface", "nodes", "tree", "__init__"]


def _sibling_imports(path: Path):
    """The modules of its own package that a module's top-level statements import."""
    found = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            found |= {node.module.split(".")[0]} if node.module else {alias.name for alias in node.names}
    return found


def test_csg_modules_import_only_the_modules_before_them():
    package = PACKAGE / "csg"
    assert sorted(p.stem for p in package.glob("*.py")) == sorted(CSG_LAYERS)
    wrong = [
        f"csg/{name}.py imports {imported}"
        for name in CSG_LAYERS
        for imported in sorted(_sibling_imports(package / f"{name}.py") - set(CSG_LAYERS[: CSG_LAYERS.index(name)]))
    ]
    assert not wrong, wrong
