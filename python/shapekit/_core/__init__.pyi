"""
shapekit's C++ core (OpenMesh, OpenSubdiv, OpenVDB, Embree, TBB). Use the shapekit package, not this.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
from . import mesh
from . import repair
from . import structures
from . import curves
from . import surfaces
from . import processing
__all__: list[str] = ['BspTree', 'HalfEdgeMesh', 'KdTree', 'ProgressScope', 'RayScene', 'Volume', 'checked_mesh_dict', 'curves', 'estimate_subdivided_faces', 'evaluate_limit', 'flock_simulate', 'fractals_box_count', 'fractals_chaos_game', 'fractals_escape_time', 'fractals_gaussian', 'fractals_generator_curve', 'fractals_ifs_points', 'fractals_koch', 'fractals_midpoint_1d', 'fractals_pyramid_fractal', 'fractals_pyramid_subdivision', 'fractals_sierpinski_tetrahedron', 'fractals_sierpinski_triangle', 'fractals_terrain', 'graph_components', 'graph_dijkstra', 'graph_mesh_edges', 'library_versions', 'linear_blend_skin', 'marching_cubes', 'mesh', 'octree_contains', 'octree_demorton', 'octree_dense', 'octree_difference', 'octree_from_points', 'octree_intersection', 'octree_morton', 'octree_normalized', 'octree_refine', 'octree_sample_points', 'octree_union', 'orient_normals_towards', 'particle_accelerations', 'particle_simulate', 'polygons_bilinear_coordinates', 'polygons_overlapping_faces', 'polygons_self_intersections', 'polygons_t_vertices', 'processing', 'raster_conic_pixels', 'raster_draw_conic', 'raster_draw_line', 'raster_draw_lines', 'raster_draw_polygon', 'raster_fill', 'raster_line_pixels', 'raster_polygon_spans', 'raster_wu_line', 'read_mesh', 'read_mesh_bytes', 'read_xyz', 'render_clip_to_screen', 'render_rasterize', 'render_rasterize_screen', 'render_shade_image', 'render_shade_points', 'render_visible_surface', 'render_world_to_clip', 'repair', 'require_regular_file', 'sample_elimination', 'screened_poisson_implicit', 'screened_poisson_reconstruction', 'structures', 'subdivide', 'subdivide_extra', 'surface_voxels', 'surfaces', 'topology', 'version', 'voxel_downsample', 'warp_image', 'write_mesh', 'write_xyz']
class ProgressScope:
    """
    Reports the fraction done of the core calls made inside it to a Python callable (shapekit._progress.operation; not for direct use).
    """
    def __enter__(self) -> ProgressScope:
        ...
    def __exit__(self, arg0: typing.Any, arg1: typing.Any, arg2: typing.Any) -> bool:
        ...
    def __init__(self, callback: typing.Any, interval: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> None:
        ...
    def stage(self, begin: typing.SupportsFloat | typing.SupportsIndex, end: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        The part [begin, end] of the fraction the next core calls fill.
        """
    @property
    def fraction(self) -> float:
        """
        The fraction done so far, 0 to 1.
        """
class HalfEdgeMesh:
    def __init__(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], raise_on_nonmanifold: bool = False, general_builder: bool = False, validated: bool = False) -> None:
        ...
    def copy(self) -> HalfEdgeMesh:
        ...
    def edge_faces(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    def edge_vertices(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    def face_edges(self) -> tuple:
        ...
    def face_faces(self) -> tuple:
        ...
    def face_halfedge(self, f: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def faces(self) -> tuple:
        ...
    def from_vertex(self, h: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def halfedge_arrays(self) -> dict:
        ...
    def halfedge_face(self, h: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def is_boundary_vertex(self, v: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    def next_halfedge(self, h: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def prev_halfedge(self, h: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def set_points(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def split_report(self) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
        ...
    def stored_faces(self) -> tuple:
        ...
    def to_vertex(self, h: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def valence(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    def vertex_faces(self) -> tuple:
        ...
    def vertex_halfedge(self, v: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def vertex_outgoing_halfedge(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    def vertex_ring(self, rings: typing.SupportsInt | typing.SupportsIndex) -> tuple:
        ...
    def vertex_vertices(self) -> tuple:
        ...
    @property
    def built_directly(self) -> bool:
        ...
    @property
    def n_edges(self) -> int:
        ...
    @property
    def n_faces(self) -> int:
        ...
    @property
    def n_halfedges(self) -> int:
        ...
    @property
    def n_stored_vertices(self) -> int:
        ...
    @property
    def n_vertices(self) -> int:
        ...
    @property
    def points(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class RayScene:
    def __init__(self, quality: str = 'medium', robust: bool = True) -> None:
        ...
    def add_mesh(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], transform: typing.Any = None) -> int:
        ...
    def add_quadric(self, coefficients: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], transform: typing.Any = None) -> int:
        ...
    def add_sphere(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius: typing.SupportsFloat | typing.SupportsIndex) -> int:
        ...
    def all_hits(self, origins: typing.Any, directions: typing.Any, tnear: typing.Any = None, tfar: typing.Any = None) -> tuple[numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
        ...
    def closest_point(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float64]]:
        ...
    def commit(self) -> None:
        ...
    def contains(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_directions: typing.SupportsInt | typing.SupportsIndex = 3, shape: typing.SupportsInt | typing.SupportsIndex = -1, method: str = 'vote+winding') -> numpy.typing.NDArray[numpy.bool]:
        ...
    def intersect(self, origins: typing.Any, directions: typing.Any, tnear: typing.Any = None, tfar: typing.Any = None, packet: typing.SupportsInt | typing.SupportsIndex = 0, fields: collections.abc.Sequence[str] = ['mesh_id', 'face_id', 'triangle', 'u', 'v', 'normal']) -> dict:
        ...
    def occluded(self, origins: typing.Any, directions: typing.Any, tnear: typing.Any = None, tfar: typing.Any = None, packet: typing.SupportsInt | typing.SupportsIndex = 0) -> numpy.typing.NDArray[numpy.bool]:
        ...
    def signed_distance_lattice(self, origin: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], spacing: typing.SupportsFloat | typing.SupportsIndex, dims: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"], shape: typing.SupportsInt | typing.SupportsIndex = 0) -> numpy.typing.NDArray[numpy.float32]:
        ...
    def update_mesh(self, shape: typing.SupportsInt | typing.SupportsIndex, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def winding_number(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], shape: typing.SupportsInt | typing.SupportsIndex = -1) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def n_shapes(self) -> int:
        ...
class Volume:
    @staticmethod
    def csg(a: Volume, b: Volume, op: str) -> Volume:
        ...
    @staticmethod
    def grid_names(path: bytes | str) -> list[str]:
        ...
    @staticmethod
    def mesh_to_coverage(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, supersample: typing.SupportsInt | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def mesh_to_exact_level_set(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def mesh_to_level_set(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex, renormalize: bool = True, remove_intersecting: bool = True) -> Volume:
        ...
    @staticmethod
    def mesh_to_occupancy(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def mesh_to_unsigned_distance(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, band_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def points_to_level_set(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radii: typing.Any, radius: typing.SupportsFloat | typing.SupportsIndex, voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    @staticmethod
    def read(path: bytes | str, name: str) -> Volume:
        ...
    @staticmethod
    def sphere(radius: typing.SupportsFloat | typing.SupportsIndex, center: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], voxel_size: typing.SupportsFloat | typing.SupportsIndex, half_width: typing.SupportsFloat | typing.SupportsIndex) -> Volume:
        ...
    def __init__(self, voxel_size: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], background: typing.SupportsFloat | typing.SupportsIndex, grid_class: str, dtype: str = 'float') -> None:
        ...
    def active_voxels(self) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float32]]:
        ...
    def converted(self, dtype: str) -> Volume:
        ...
    def copy(self) -> Volume:
        ...
    def finalize_level_set(self) -> None:
        ...
    def index_bbox(self) -> typing.Any:
        ...
    def insert_dense(self, values: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"], tolerance: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def insert_dense_bytes(self, values: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"]) -> None:
        ...
    def intersect_rays(self, origins: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], directions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
        ...
    def marching_cubes(self, isovalue: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
        ...
    def morph(self, target: Volume, time: typing.SupportsFloat | typing.SupportsIndex) -> int:
        ...
    def offset(self, distance: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def renormalize(self) -> None:
        ...
    def sample(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        ...
    def smooth(self, filter: str, width: typing.SupportsInt | typing.SupportsIndex, iterations: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def to_dense(self, index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"], dims: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"]) -> numpy.typing.NDArray[numpy.float32]:
        ...
    def to_dense_bytes(self, index_min: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"], dims: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(3)"]) -> numpy.typing.NDArray[numpy.uint8]:
        ...
    def to_mesh(self, isovalue: typing.SupportsFloat | typing.SupportsIndex, adaptivity: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
        ...
    def values_at(self, ijk: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.float32]:
        ...
    def write(self, path: bytes | str, name: str) -> None:
        ...
    @property
    def active_voxel_count(self) -> int:
        ...
    @property
    def background(self) -> float:
        ...
    @property
    def dense_bytes(self) -> int:
        ...
    @property
    def dtype(self) -> str:
        ...
    @property
    def grid_class(self) -> str:
        ...
    @property
    def leaf_count(self) -> int:
        ...
    @property
    def memory_bytes(self) -> int:
        ...
    @property
    def origin(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        ...
    @property
    def voxel_size(self) -> float:
        ...
class BspTree:
    def __init__(self, vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> None:
        ...
    def back_to_front(self, eye: typing.Any) -> numpy.typing.NDArray[numpy.uint32]:
        """
        Piece indices back to front seen from eye.
        """
    def render(self, clip_matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], eye: typing.Any, face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = True) -> dict:
        """
        Paint the pieces back to front through clip_matrix (world -> clip, 4 x 4).
        """
    @property
    def depth(self) -> int:
        ...
    @property
    def n_nodes(self) -> int:
        ...
    @property
    def n_pieces(self) -> int:
        ...
    @property
    def splits(self) -> int:
        ...
class KdTree:
    def __init__(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def knn(self, queries: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], k: typing.SupportsInt | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float64]]:
        ...
    def normals_jet(self, k: typing.SupportsInt | typing.SupportsIndex, degree: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        ...
    def normals_pca(self, k: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        ...
    def orient_normals_mst(self, normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], k: typing.SupportsInt | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], int]:
        ...
    def oriented_normals(self, k: typing.SupportsInt | typing.SupportsIndex, degree: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        ...
    def radius(self, queries: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius: typing.SupportsFloat | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float64]]:
        ...
    def radius_inliers(self, radius: typing.SupportsFloat | typing.SupportsIndex, min_neighbors: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
        ...
    def statistical_inliers(self, k: typing.SupportsInt | typing.SupportsIndex, std_ratio: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def points(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def size(self) -> int:
        ...
def checked_mesh_dict(mesh: dict, weld: bool = False) -> dict:
    """
    A dict in read_mesh's layout, validated (ValueError naming the problem) and with weld, welded as read_mesh welds; for meshes read by other libraries.
    """
def estimate_subdivided_faces(offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, levels: typing.SupportsInt | typing.SupportsIndex) -> int:
    ...
def evaluate_limit(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, boundary: str, face_varying: str, triangle_rule: str, crease_method: str, crease_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], crease_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], corner_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], corner_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], holes: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], faces: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], subfaces: typing.Any, uv: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], isolation_level: typing.SupportsInt | typing.SupportsIndex = 6) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]:
    """
    Limit surface positions and derivatives at (face, u, v) (use shapekit.subdivision.evaluate_limit).
    """
def flock_simulate(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], radius: typing.SupportsFloat | typing.SupportsIndex, separation_radius: typing.SupportsFloat | typing.SupportsIndex, separation: typing.SupportsFloat | typing.SupportsIndex, alignment: typing.SupportsFloat | typing.SupportsIndex, cohesion: typing.SupportsFloat | typing.SupportsIndex, max_force: typing.SupportsFloat | typing.SupportsIndex, min_speed: typing.SupportsFloat | typing.SupportsIndex, max_speed: typing.SupportsFloat | typing.SupportsIndex, scene: typing.Any, lookahead: typing.SupportsFloat | typing.SupportsIndex, avoidance: typing.SupportsFloat | typing.SupportsIndex, lo: typing.Any, hi: typing.Any, bounds_weight: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, n_steps: typing.SupportsInt | typing.SupportsIndex, record_every: typing.SupportsInt | typing.SupportsIndex, steering_only: bool) -> tuple:
    """
    Boids: (positions, velocities, trajectory), or (steering, None, None).
    """
def fractals_box_count(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], sizes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], polyline: bool, closed: bool) -> numpy.typing.NDArray[numpy.int64]:
    """
    Occupied box counts, one per size.
    """
def fractals_chaos_game(maps: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], probabilities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_points: typing.SupportsInt | typing.SupportsIndex, skip: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Chaos game: (n_points, dim).
    """
def fractals_escape_time(x0: typing.SupportsFloat | typing.SupportsIndex, x1: typing.SupportsFloat | typing.SupportsIndex, y0: typing.SupportsFloat | typing.SupportsIndex, y1: typing.SupportsFloat | typing.SupportsIndex, rows: typing.SupportsInt | typing.SupportsIndex, cols: typing.SupportsInt | typing.SupportsIndex, max_iter: typing.SupportsInt | typing.SupportsIndex, radius: typing.SupportsFloat | typing.SupportsIndex, julia: bool, cr: typing.SupportsFloat | typing.SupportsIndex, ci: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Escape-time counts (rows, cols) of z -> z^2 + c.
    """
def fractals_gaussian(seed: typing.SupportsInt | typing.SupportsIndex, index: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    The counter-based standard Gaussians for the given indices.
    """
def fractals_generator_curve(initiator: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], closed: bool, generator: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Initiator with every segment replaced by the generator, depth times.
    """
def fractals_ifs_points(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], maps: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Deterministic IFS: k^depth * n points.
    """
def fractals_koch(base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], closed: bool, depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Koch polyline (n, 2) from a base polyline.
    """
def fractals_midpoint_1d(depth: typing.SupportsInt | typing.SupportsIndex, hurst: typing.SupportsFloat | typing.SupportsIndex, sigma: typing.SupportsFloat | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Random midpoint displacement profile (2^d + 1,).
    """
def fractals_pyramid_fractal(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], depth: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, roughness: typing.SupportsFloat | typing.SupportsIndex, position: typing.SupportsFloat | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    The pyramid fractal: one point inserted per triangle per step.
    """
def fractals_pyramid_subdivision(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], depth: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Triangle-to-pyramid subdivision of a triangle mesh.
    """
def fractals_sierpinski_tetrahedron(corners: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Sierpinski tetrahedron: (points (4 * 4^d, 3), triangles (4 * 4^d, 3)).
    """
def fractals_sierpinski_triangle(corners: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Sierpinski triangle: (points (3 * 3^d, 3), triangles (3^d, 3)).
    """
def fractals_terrain(depth: typing.SupportsInt | typing.SupportsIndex, hurst: typing.SupportsFloat | typing.SupportsIndex, sigma: typing.SupportsFloat | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, diamond_square: bool, max_bytes: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Heightfield (2^d + 1, 2^d + 1) by midpoint displacement or diamond-square.
    """
def graph_components(n_points: typing.SupportsInt | typing.SupportsIndex, edges: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.int32]:
    """
    Connected-component label per vertex.
    """
def graph_dijkstra(points: typing.Any, n_points: typing.SupportsInt | typing.SupportsIndex, edges: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], sources: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], target: typing.SupportsInt | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32]]:
    """
    Shortest paths: (distance, previous) per vertex.
    """
def graph_mesh_edges(n_points: typing.SupportsInt | typing.SupportsIndex, offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> numpy.typing.NDArray[numpy.int32]:
    """
    Unique undirected edges (u < v), sorted: (m, 2) int32.
    """
def library_versions() -> list[tuple[str, str]]:
    """
    {name: version} of the libraries the core was built with.
    """
def linear_blend_skin(rest: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], joints: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], weights: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], matrices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    Linear blend skinning: (n, 3) deformed vertices.
    """
def marching_cubes(values: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], isovalue: typing.SupportsFloat | typing.SupportsIndex, voxel_size: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]) -> tuple:
    ...
def octree_contains(levels: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex, origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], size: typing.SupportsFloat | typing.SupportsIndex, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.uint8]:
    """
    (n,) uint8: 1 where a point lies in a cell.
    """
def octree_demorton(codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64]) -> numpy.typing.NDArray[numpy.int64]:
    """
    (n, 3) int64 cell coordinates of Morton codes.
    """
def octree_dense(levels: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.uint8]:
    """
    (2^depth,)*3 uint8 occupancy of the finest cells.
    """
def octree_difference(levels_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], levels_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    The merged cells of a outside b.
    """
def octree_from_points(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], size: typing.SupportsFloat | typing.SupportsIndex, depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    (levels, codes) of the finest cells holding the points, merged.
    """
def octree_intersection(levels_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], levels_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    The merged cells of both sets.
    """
def octree_morton(ijk: typing.Annotated[numpy.typing.ArrayLike, numpy.int64]) -> numpy.typing.NDArray[numpy.uint64]:
    """
    (n,) uint64 Morton codes of (n, 3) cell coordinates.
    """
def octree_normalized(levels: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    (levels, codes) sorted, unique, covered cells dropped, eight full siblings merged.
    """
def octree_refine(codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], level: typing.SupportsInt | typing.SupportsIndex, depth: typing.SupportsInt | typing.SupportsIndex, size: typing.SupportsFloat | typing.SupportsIndex, centre: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], corners: typing.Any, lipschitz: typing.SupportsFloat | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.uint64], numpy.typing.NDArray[numpy.uint64]]:
    """
    (full codes at level, children codes at level + 1) of one build step.
    """
def octree_sample_points(codes: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], level: typing.SupportsInt | typing.SupportsIndex, origin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], size: typing.SupportsFloat | typing.SupportsIndex, corners: bool) -> numpy.typing.NDArray[numpy.float64]:
    """
    Cell centres (n, 3), or with corners their eight corners (8n, 3).
    """
def octree_union(levels_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_a: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], levels_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint8], codes_b: typing.Annotated[numpy.typing.ArrayLike, numpy.uint64], depth: typing.SupportsInt | typing.SupportsIndex) -> tuple:
    """
    The merged cells of either set.
    """
def orient_normals_towards(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], viewpoint: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]) -> tuple[numpy.typing.NDArray[numpy.float64], int]:
    ...
def particle_accelerations(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], masses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], fixed: typing.Any, gravity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], drag: typing.SupportsFloat | typing.SupportsIndex, external: typing.Any, edges: typing.Any, rest: typing.Any, stiffness: typing.Any, damping: typing.Any, centers: typing.Any, strengths: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Accelerations (n, 3) of the particles at their state.
    """
def particle_simulate(positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], masses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], fixed: typing.Any, gravity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], drag: typing.SupportsFloat | typing.SupportsIndex, external: typing.Any, edges: typing.Any, rest: typing.Any, stiffness: typing.Any, damping: typing.Any, centers: typing.Any, strengths: typing.Any, integrator: str, dt: typing.SupportsFloat | typing.SupportsIndex, n_steps: typing.SupportsInt | typing.SupportsIndex, scene: typing.Any, restitution: typing.SupportsFloat | typing.SupportsIndex, friction: typing.SupportsFloat | typing.SupportsIndex, offset: typing.SupportsFloat | typing.SupportsIndex, max_bounces: typing.SupportsInt | typing.SupportsIndex, radius: typing.SupportsFloat | typing.SupportsIndex, record_every: typing.SupportsInt | typing.SupportsIndex, record: bool) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64], int]:
    """
    Advance the particles: (positions, velocities, trajectory, collisions).
    """
def polygons_bilinear_coordinates(quads: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], iterations: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    (n, 2) bilinear parameters (u, v) of the points.
    """
def polygons_overlapping_faces(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], tolerance: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Face pairs (f, g) that are coplanar and share area.
    """
def polygons_self_intersections(xy: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], max_pairs: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Edge pairs (i, j) of a closed plane polygon that meet where they should not.
    """
def polygons_t_vertices(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], edges: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], tolerance: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    """
    Rows (vertex, u, v): vertices inside edge {u, v}.
    """
def raster_conic_pixels(xc: typing.SupportsInt | typing.SupportsIndex, yc: typing.SupportsInt | typing.SupportsIndex, rx: typing.SupportsInt | typing.SupportsIndex, ry: typing.SupportsInt | typing.SupportsIndex, circle: bool) -> numpy.typing.NDArray[numpy.int32]:
    """
    Every (x, y) outline pixel of a midpoint circle (rx = radius) or ellipse, unclipped.
    """
def raster_draw_conic(image: numpy.ndarray, xc: typing.SupportsInt | typing.SupportsIndex, yc: typing.SupportsInt | typing.SupportsIndex, rx: typing.SupportsInt | typing.SupportsIndex, ry: typing.SupportsInt | typing.SupportsIndex, circle: bool, filled: bool, color: numpy.ndarray) -> typing.Any:
    """
    Draws a midpoint circle or ellipse; returns the outline pixels (n, 2) or the filled spans (n, 3): y, x0, x1.
    """
def raster_draw_line(image: numpy.ndarray, x0: typing.SupportsInt | typing.SupportsIndex, y0: typing.SupportsInt | typing.SupportsIndex, x1: typing.SupportsInt | typing.SupportsIndex, y1: typing.SupportsInt | typing.SupportsIndex, color: numpy.ndarray, algorithm: str) -> numpy.typing.NDArray[numpy.int32]:
    """
    Draws a line; returns the (x, y) pixels painted.
    """
def raster_draw_lines(image: numpy.ndarray, segments: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], color: numpy.ndarray, algorithm: str) -> int:
    """
    Draws n lines; returns the number of pixels painted (with repeats).
    """
def raster_draw_polygon(image: numpy.ndarray, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], rule: str, color: numpy.ndarray) -> int:
    """
    Scan-line fills the polygon; returns the number of pixels painted.
    """
def raster_fill(image: numpy.ndarray, seed_x: typing.SupportsInt | typing.SupportsIndex, seed_y: typing.SupportsInt | typing.SupportsIndex, color: numpy.ndarray, connectivity: typing.SupportsInt | typing.SupportsIndex, method: str, boundary: typing.Any, paint: bool) -> tuple[int, numpy.typing.NDArray[numpy.uint8]]:
    """
    Flood fill (boundary None) or boundary fill from a seed; returns (count, (H, W) uint8 mask).
    """
def raster_line_pixels(x0: typing.SupportsInt | typing.SupportsIndex, y0: typing.SupportsInt | typing.SupportsIndex, x1: typing.SupportsInt | typing.SupportsIndex, y1: typing.SupportsInt | typing.SupportsIndex, algorithm: str) -> numpy.typing.NDArray[numpy.int32]:
    """
    Every (x, y) pixel of the line, unclipped.
    """
def raster_polygon_spans(height: typing.SupportsInt | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int64], rule: str) -> numpy.typing.NDArray[numpy.int32]:
    """
    Scan-line spans (n, 3): y, x0, x1 of the polygon's pixels in an image of the given size.
    """
def raster_wu_line(image: numpy.ndarray, x0: typing.SupportsFloat | typing.SupportsIndex, y0: typing.SupportsFloat | typing.SupportsIndex, x1: typing.SupportsFloat | typing.SupportsIndex, y1: typing.SupportsFloat | typing.SupportsIndex, color: numpy.ndarray, color_values: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex]) -> tuple[numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float64]]:
    """
    Blends Wu's anti-aliased line; returns ((n, 2) pixels, (n,) weights).
    """
def read_mesh(path: bytes | str, format: str = '', weld: bool = False) -> dict:
    """
    Reads an OBJ, OFF, STL or PLY file into a dict of numpy arrays: vertices, face_offsets, face_indices, warnings, and where present vertex_normals, vertex_colors, texcoords + corner_texcoords, normals + corner_normals, tags. Raises shapekit.errors.MeshFormatError.
    """
def read_mesh_bytes(data: bytes, format: str, weld: bool = False, name: str = '<bytes>') -> dict:
    """
    read_mesh on bytes in memory; `name` stands for the path in error messages.
    """
def read_xyz(path: bytes | str) -> tuple[numpy.typing.NDArray[numpy.float64], typing.Any]:
    ...
def render_clip_to_screen(clip: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.int32], int, int]:
    """
    Clip triangles in homogeneous space and map them to screen space: (corners (m,3,4) [x_px, y_px, z_ndc, 1/w], attributes (m,3,k), face_id (m,), clipped_away, clipped_pieces).
    """
def render_rasterize(clip: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = True, depth_test: bool = True, count_coverage: bool = False) -> dict:
    """
    Clip (near plane, guard band), project and z-buffer triangles given in clip space.
    """
def render_rasterize_screen(corners: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], attributes: typing.Any, face_id: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = False, depth_test: bool = True, count_coverage: bool = False) -> dict:
    """
    Z-buffer triangles already in screen space (corners (m,3,4): x_px, y_px, z_ndc, 1/w).
    """
def render_shade_image(mode: str, face: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], attributes: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], face_normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], vertex_base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], background: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], as_float: bool, ambient: typing.SupportsFloat | typing.SupportsIndex, diffuse: typing.SupportsFloat | typing.SupportsIndex, specular: typing.SupportsFloat | typing.SupportsIndex, shininess: typing.SupportsFloat | typing.SupportsIndex, eye: typing.Any, forward: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_kind: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], light_vector: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_rgb: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], specular_model: str = 'blinn') -> typing.Any:
    """
    An (H, W, 3) image shaded from the face-id and attribute buffers (uint8, or float32 with as_float).
    """
def render_shade_points(normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], visibility: typing.Any, ambient: typing.SupportsFloat | typing.SupportsIndex, diffuse: typing.SupportsFloat | typing.SupportsIndex, specular: typing.SupportsFloat | typing.SupportsIndex, shininess: typing.SupportsFloat | typing.SupportsIndex, eye: typing.Any, forward: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_kind: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], light_vector: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_rgb: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], specular_model: str = 'blinn') -> numpy.typing.NDArray[numpy.float64]:
    """
    Phong/Blinn colours (n, 3) float64 of points with unit normals.
    """
def render_visible_surface(algorithm: str, clip: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = True, quads: typing.Any = None) -> dict:
    """
    Clip and project triangles given in clip space, then decide visibility with `algorithm` ('zbuffer', 'scanline', 'warnock', 'painter' or 'abuffer'; the A-buffer wants attributes r, g, b, opacity first).
    """
def render_world_to_clip(vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    (n, 4) homogeneous clip coordinates M @ (v, 1) of (n, 3) points.
    """
def require_regular_file(path: bytes | str) -> None:
    """
    Raises MeshFormatError (FileNotFoundError, IsADirectoryError, ...) unless path is an existing regular file.
    """
def sample_elimination(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], target: typing.SupportsInt | typing.SupportsIndex, area: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.int32]:
    ...
def screened_poisson_implicit(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex, screening: typing.SupportsFloat | typing.SupportsIndex = 4.0, scale: typing.SupportsFloat | typing.SupportsIndex = 1.1, samples_per_node: typing.SupportsFloat | typing.SupportsIndex = 0.15, density_weights: bool = True, smoothing: typing.SupportsInt | typing.SupportsIndex = 0) -> tuple[numpy.typing.NDArray[numpy.float64], typing.Annotated[list[float], "FixedSize(3)"], float, float]:
    ...
def screened_poisson_reconstruction(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], depth: typing.SupportsInt | typing.SupportsIndex = 8, screening: typing.SupportsFloat | typing.SupportsIndex = 4.0, scale: typing.SupportsFloat | typing.SupportsIndex = 1.1, samples_per_node: typing.SupportsFloat | typing.SupportsIndex = 0.15, density_weights: bool = True, band_cells: typing.SupportsInt | typing.SupportsIndex = 3, band_iterations: typing.SupportsInt | typing.SupportsIndex = 10, noise_cells: typing.SupportsFloat | typing.SupportsIndex = 0.35, smoothing: typing.SupportsInt | typing.SupportsIndex = 0) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32], dict]:
    ...
def subdivide(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, levels: typing.SupportsInt | typing.SupportsIndex, boundary: str, face_varying: str, triangle_rule: str, crease_method: str, crease_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], crease_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], corner_vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], corner_sharpness: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], holes: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], vertex_data: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, fvar_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32] | None = None, fvar_values: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, limit: bool = False) -> dict:
    """
    Uniform subdivision on OpenSubdiv Far (use shapekit.subdivide).
    """
def subdivide_extra(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], scheme: str, levels: typing.SupportsInt | typing.SupportsIndex) -> dict:
    ...
def surface_voxels(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], voxel_size: typing.SupportsFloat | typing.SupportsIndex, origin: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]) -> numpy.typing.NDArray[numpy.int32]:
    ...
def topology(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: numpy.ndarray, indices: numpy.ndarray) -> dict:
    """
    Topology report of the mesh as stored: a dict with the fields of shapekit.topology.Topology.
    points (n, 3) float64; faces in CSR form (offsets (m + 1,), indices), int32.
    """
def version() -> str:
    """
    shapekit's version, as the core was built.
    """
def voxel_downsample(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], voxel_size: typing.SupportsFloat | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.int32]]:
    ...
def warp_image(image: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], destination: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], source: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], a: typing.SupportsFloat | typing.SupportsIndex, b: typing.SupportsFloat | typing.SupportsIndex, p: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float32]:
    """
    Beier-Neely warp of an image by line pairs: (height, width, channels) float32.
    """
def write_mesh(path: bytes | str, mesh: dict, format: str = '', binary: bool = True) -> None:
    """
    Writes a dict in read_mesh's layout as OBJ, OFF, STL or PLY (format from the extension if empty).
    """
def write_xyz(path: bytes | str, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
    ...
