"""MeshLib (pip ``meshlib``) as a benchmark peer: each function does one job the way a MeshLib
user would, from numpy arrays or a file to a result (numpy arrays where the job returns
geometry). MeshLib is free for non-commercial use only: it is a peer in `make bench`, never a
dependency of shapekit. ``available()`` is False when it is not installed; the cases then list
it as not installed."""

from __future__ import annotations

import numpy as np

try:
    import meshlib.mrmeshnumpy as mn
    import meshlib.mrmeshpy as mm
except Exception:  # not installed, or its binary does not load here: the peer is skipped
    mm = mn = None


def available() -> bool:
    return mm is not None


def peer(fn):
    """`fn` where MeshLib is installed, None (reported as not installed) otherwise."""
    return fn if mm is not None else None


def mesh(vertices, faces):
    """A MeshLib mesh (half-edge topology, float32 points) from (n, 3) vertices and (m, 3) faces."""
    return mn.meshFromFacesVerts(np.ascontiguousarray(faces, np.int32), np.ascontiguousarray(vertices, np.float32))


def arrays(m):
    """(vertices float64 (n, 3), faces int32 (m, 3)) of a MeshLib mesh, packed first so that
    deleted elements leave no holes in the numbering."""
    m.pack()
    return mn.getNumpyVerts(m), mn.getNumpyFaces(m.topology)


def load(path):
    return mm.loadMesh(str(path))


def topology(m):
    """The topology figures MeshLib has for a loaded mesh: V, E, F, Euler characteristic, holes
    (boundary loops), components (edge-connected), closed. MeshLib's loader already split any
    non-manifold vertex, so there is no manifoldness to report."""
    t = m.topology
    n_v, n_e, n_f = t.numValidVerts(), t.computeNotLoneUndirectedEdges(), t.numValidFaces()
    return {
        "n_vertices": n_v,
        "n_edges": n_e,
        "n_faces": n_f,
        "euler_characteristic": n_v - n_e + n_f,
        "n_boundary_loops": t.findNumHoles(),
        "n_components": mm.MeshComponents.getNumComponents(mm.MeshPart(m)),
        "is_closed": t.isClosed(),
    }


def load_topology(path):
    return topology(load(path))


def vertex_normals(vertices, faces):
    """Unit vertex normals from arrays: build the mesh, compute, copy out as numpy."""
    m = mesh(vertices, faces)
    return mn.toNumpyArray(mm.computePerVertNormals(m).vec)


def decimate(vertices, faces, target: int):
    """Quadric edge-collapse decimation down to about `target` faces (no error bound)."""
    m = mesh(vertices, faces)
    settings = mm.DecimateSettings()
    settings.maxError = float("inf")
    settings.maxDeletedFaces = max(0, len(faces) - int(target))
    settings.packMesh = True
    mm.decimateMesh(m, settings)
    return arrays(m)


_OPERATIONS = {"union": "Union", "difference": "DifferenceAB", "intersection": "Intersection"}


def boolean(a_vertices, a_faces, b_vertices, b_faces, op: str):
    """MeshLib's mesh Boolean (float, not exact) of two closed meshes given as arrays."""
    a, b = mesh(a_vertices, a_faces), mesh(b_vertices, b_faces)
    result = mm.boolean(a, b, getattr(mm.BooleanOperation, _OPERATIONS[op]))
    if not result.valid():
        raise RuntimeError(f"MeshLib boolean failed: {result.errorString}")
    return arrays(result.mesh)


def signed_distances(vertices, faces, points):
    """Signed distance (negative inside) of each of `points` (k, 3) to the mesh, as numpy."""
    m = mesh(vertices, faces)
    test = mm.VertCoords(mn.fromNumpyArray(np.ascontiguousarray(points, np.float32)))
    return np.asarray(mm.findSignedDistances(m, test).vec, dtype=np.float32)


def smooth_relax(vertices, faces, iterations: int, force: float):
    """MeshLib's relaxation (uniform Laplacian steps of `force`), positions out as numpy."""
    m = mesh(vertices, faces)
    params = mm.MeshRelaxParams()
    params.iterations = int(iterations)
    params.force = float(force)
    mm.relax(m, params)
    return mn.getNumpyVerts(m)


def marching_cubes(dense, iso: float = 0.0):
    """Marching cubes of a dense (nx, ny, nz) float array at `iso` (voxel units), from numpy to
    (vertices, faces) numpy arrays."""
    params = mm.MarchingCubesParams()
    params.iso = float(iso)
    return arrays(mm.marchingCubes(mn.simpleVolumeFrom3Darray(np.ascontiguousarray(dense, np.float32)), params))


def first_hit_caster(vertices, faces, origins, directions):
    """A zero-argument call casting every ray (origins, directions: (k, 3)) at the mesh and
    returning (distance, face) per ray in MeshLib's own vectors (NaN distance: no hit). The mesh
    and the ray vectors are built here, once, as Open3D's scene and ray tensor are beside it;
    MeshLib builds its AABB tree on the first cast."""
    part = mm.MeshPart(mesh(vertices, faces))
    o = mn.fromNumpyArray(np.ascontiguousarray(origins, np.float32))
    d = mn.fromNumpyArray(np.ascontiguousarray(directions, np.float32))

    def cast():
        result = mm.MultiRayMeshIntersectResult()
        result.rayDistances, result.isectFaces = mm.std_vector_float(), mm.std_vector_Id_FaceTag()
        mm.multiRayMeshIntersect(part, o, d, result)
        return result.rayDistances, result.isectFaces

    return cast
