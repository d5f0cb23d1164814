"""The package's layers: a module imports at module level only modules listed before it in
LAYERS (the foundations, then the references and checks, the mesh, the areas, and what combines
areas), so the import graph has no cycle and a low module never depends on a high one. The
packages reference, _checks, processing, csg, rendering, cli and volume count as one unit each (the
own modules of processing, csg, cli and volume are ordered in PROCESSING_LAYERS, CSG_LAYERS,
CLI_LAYERS and VOLUME_LAYERS here, rendering's in tests/test_rendering.py);
imports under TYPE_CHECKING are not counted. An import inside a function is the way a module
reaches one that imports it (a module-level import would close a cycle); any other import of a
shapekit module inside a function is refused unless LAZY lists it with its reason."""

import ast
from pathlib import Path

import pytest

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
    "implicit",
    "curves",
    "fractals",
    "graph",
    "polygons",
    "raster",
    "rays",
    "surfaces",
    "repair",
    "primitives",
    "interop",
    "io",
    "processing",
    "structures",
    "subdivision",
    "volume",
    "csg",
    "_flocking",
    "_image_morph",
    "_mocap",
    "_particles",
    "_rigid",
    "octree",
    # what combines areas
    "rendering",
    "_timeline",
    "pointcloud",
    "animate",
    "viewer",
    "batch",
    "_batch_worker",
    "cli",
    "__main__",
    "__init__",
]

# Imports inside functions that could be module-level imports (the module imported does not import
# the importer, directly or through others): (importing unit, imported unit, or "*" for any) and why
# each stays inside its function. Keep an import lazy only to keep `import shapekit`, the `shapekit`
# command's start-up or the batch workers light, or an optional heavy dependency out; the import
# itself carries the same reason as a comment.
LAZY = {
    ("io", "interop"): "`import shapekit` need not load interop, which only the meshio formats use",
}

PACKAGE = Path(shapekit.__file__).parent


def _unit(parts):
    """The LAYERS entry of a module given by its path inside the package."""
    return parts[0] if len(parts) > 1 else parts[0].removesuffix(".py")


def _targets(node, package):
    """The LAYERS entries one import statement names (relative or absolute), "__init__" for the
    package itself (``import shapekit``, ``from shapekit import __version__``)."""
    if isinstance(node, ast.Import):
        return {(a.name.split(".") + ["__init__"])[1] for a in node.names if a.name.split(".")[0] == "shapekit"}
    if node.level:
        base = package[: len(package) - (node.level - 1)]
    elif node.module and node.module.split(".")[0] == "shapekit":
        base, node = [], ast.ImportFrom(module=".".join(node.module.split(".")[1:]) or None, names=node.names, level=1)
    else:
        return set()
    target = base + (node.module.split(".") if node.module else [])
    if target:
        return {target[0]}
    # `from . import a, b`: the names are the modules (or the package's own attributes)
    return {
        alias.name if alias.name in LAYERS or alias.name in ("_core", "_cgal") else "__init__" for alias in node.names
    }


def _module_level_statements(tree):
    statements = []
    for node in tree.body:
        if isinstance(node, ast.Try):
            statements += node.body
        elif not isinstance(node, ast.If):  # `if TYPE_CHECKING:` and version switches
            statements.append(node)
    return statements


def _module_level_imports(path: Path, parts):
    """The LAYERS entries that a module's top-level statements import (relative or absolute)."""
    found = set()
    for node in _module_level_statements(ast.parse(path.read_text())):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found |= _targets(node, list(parts[:-1]))
    return found - {"_core", "_cgal"}  # the compiled modules depend on no Python module


def _function_level_imports(path: Path, parts):
    """(line, LAYERS entry) of each shapekit module imported inside a function of the module."""
    found = set()
    for function in ast.walk(ast.parse(path.read_text())):
        if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for node in ast.walk(function):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    found |= {(node.lineno, target) for target in _targets(node, list(parts[:-1]))}
    return sorted(found)


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).parts
        yield path, parts, _unit(parts)


def test_every_module_is_in_a_layer():
    units = {_unit(p.relative_to(PACKAGE).parts) for p in PACKAGE.rglob("*.py")}
    assert units == set(LAYERS), (sorted(units - set(LAYERS)), sorted(set(LAYERS) - units))


def test_modules_import_only_the_layers_before_them():
    wrong = []
    for path, parts, unit in _modules():
        allowed = set(LAYERS[: LAYERS.index(unit)]) | ({unit} if len(parts) > 1 else set())
        for imported in sorted(_module_level_imports(path, parts) - allowed):
            wrong.append(f"{'/'.join(parts)} imports {imported}")
    assert not wrong, wrong


def test_imports_inside_functions_are_the_ones_a_cycle_forces():
    graph = {unit: set() for unit in LAYERS}
    for path, parts, unit in _modules():
        graph[unit] |= _module_level_imports(path, parts) - {unit}

    def reaches(start, goal):
        seen, todo = set(), [start]
        while todo:
            for nxt in graph[todo.pop()] - seen:
                seen.add(nxt)
                todo.append(nxt)
        return goal in seen

    wrong, used = [], set()
    for path, parts, unit in _modules():
        for line, imported in _function_level_imports(path, parts):
            if imported not in ("_core", "_cgal") and imported != unit and reaches(imported, unit):
                continue  # a module-level import would close a cycle
            key = next((k for k in ((unit, imported), (unit, "*")) if k in LAZY), None)
            if key is None:
                wrong.append(f"{'/'.join(parts)}:{line} imports {imported} inside a function")
            used.add(key)
    assert not wrong, wrong
    assert set(LAZY) <= used, sorted(set(LAZY) - used)


# The modules of the processing package, each importing at module level only those before it:
# what the operations share, the distances every report measures, then one module per operation.
PROCESSING_LAYERS = ["common", "distance", "decimation", "lod", "smoothing", "remeshing", "holes", "__init__"]

# The modules of the csg package, each importing at module level only those before it.
CSG_LAYERS = ["operands", "reports", "solid", "booleans", "surface", "nodes", "local_update", "tree", "__init__"]


def _sibling_imports(path: Path):
    """The modules of its own package that a module's top-level statements import ("__init__"
    for a name of the package itself, ``from . import main``)."""
    found = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                found.add(node.module.split(".")[0])
            else:
                found |= {a.name if (path.parent / f"{a.name}.py").exists() else "__init__" for a in node.names}
    return found


# The modules of the cli package: the registry, the helpers every command shares, the command
# groups (in the order --help lists their commands), the entry point.
CLI_LAYERS = [
    "registry",
    "common",
    "files",
    "checking",
    "editing",
    "solids",
    "images",
    "datasets",
    "__init__",
    "__main__",
]


# The modules of the volume package: the shared argument checks, the Volume class, dense
# marching cubes, meshes to volumes, level sets from points, spheres and functions.
VOLUME_LAYERS = ["_inputs", "grid", "meshing", "from_mesh", "shapes", "__init__"]


@pytest.mark.parametrize(
    "name, layers",
    [("processing", PROCESSING_LAYERS), ("csg", CSG_LAYERS), ("cli", CLI_LAYERS), ("volume", VOLUME_LAYERS)],
)
def test_package_modules_import_only_the_modules_before_them(name, layers):
    package = PACKAGE / name
    assert sorted(p.stem for p in package.glob("*.py")) == sorted(layers)
    wrong = [
        f"{name}/{module}.py imports {imported}"
        for module in layers
        for imported in sorted(_sibling_imports(package / f"{module}.py") - set(layers[: layers.index(module)]))
    ]
    assert not wrong, wrong
