"""
The z-buffer rasterizer, the visible-surface algorithms and shading (shapekit.rendering).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BspTree', 'Buffers', 'Stats', 'clip_to_screen', 'rasterize', 'rasterize_screen', 'shade_image', 'shade_points', 'visible_surface', 'world_to_clip']
class Stats:
    """
    Triangle counts of one rasterization: input, clipped away, pieces made by clipping, culled, degenerate, rasterized; the painter's tested pairs, reorders, splits, unresolved orders and painted pieces, and the A-buffer's fragments and deepest list (None for the other algorithms).
    """
    @property
    def clipped_away(self) -> int:
        ...
    @property
    def clipped_pieces(self) -> int:
        ...
    @property
    def culled(self) -> int:
        ...
    @property
    def degenerate(self) -> int:
        ...
    @property
    def fragments(self) -> int | None:
        ...
    @property
    def input_triangles(self) -> int:
        ...
    @property
    def max_fragments(self) -> int | None:
        ...
    @property
    def painted(self) -> int | None:
        ...
    @property
    def rasterized(self) -> int:
        ...
    @property
    def reordered(self) -> int | None:
        ...
    @property
    def splits(self) -> int | None:
        ...
    @property
    def tested_pairs(self) -> int | None:
        ...
    @property
    def unresolved(self) -> int | None:
        ...
class Buffers:
    """
    Per pixel: depth (H, W) float32 NDC (inf empty), face (H, W) int32 (-1 empty), attributes (H, W, k) float32, coverage (H, W) int32 when counted and rgba (H, W, 4) float32 from the A-buffer (else None); stats, the triangle counts.
    """
    @property
    def attributes(self) -> numpy.typing.NDArray[numpy.float32]:
        ...
    @property
    def coverage(self) -> numpy.typing.NDArray[numpy.int32] | None:
        ...
    @property
    def depth(self) -> numpy.typing.NDArray[numpy.float32]:
        ...
    @property
    def face(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def rgba(self) -> numpy.typing.NDArray[numpy.float32] | None:
        ...
    @property
    def stats(self) -> Stats:
        ...
class BspTree:
    def __init__(self, vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32]) -> None:
        ...
    def back_to_front(self, eye: typing.Any) -> numpy.typing.NDArray[numpy.uint32]:
        """
        Piece indices back to front seen from eye.
        """
    def render(self, clip_matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], eye: typing.Any, face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = True) -> Buffers:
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
def clip_to_screen(clip: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.int32], int, int]:
    """
    Clip triangles in homogeneous space and map them to screen space: (corners (m,3,4) [x_px, y_px, z_ndc, 1/w], attributes (m,3,k), face_id (m,), clipped_away, clipped_pieces).
    """
def rasterize(clip: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = True, depth_test: bool = True, count_coverage: bool = False) -> Buffers:
    """
    Clip (near plane, guard band), project and z-buffer triangles given in clip space.
    """
def rasterize_screen(corners: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], attributes: typing.Any, face_id: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = False, depth_test: bool = True, count_coverage: bool = False) -> Buffers:
    """
    Z-buffer triangles already in screen space (corners (m,3,4): x_px, y_px, z_ndc, 1/w).
    """
def shade_image(mode: str, face: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], attributes: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], face_normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], vertex_base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], background: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], as_float: bool, ambient: typing.SupportsFloat | typing.SupportsIndex, diffuse: typing.SupportsFloat | typing.SupportsIndex, specular: typing.SupportsFloat | typing.SupportsIndex, shininess: typing.SupportsFloat | typing.SupportsIndex, eye: typing.Any, forward: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_kind: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], light_vector: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_rgb: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], specular_model: str = 'blinn') -> typing.Any:
    """
    An (H, W, 3) image shaded from the face-id and attribute buffers (uint8, or float32 with as_float).
    """
def shade_points(normals: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], base: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], visibility: typing.Any, ambient: typing.SupportsFloat | typing.SupportsIndex, diffuse: typing.SupportsFloat | typing.SupportsIndex, specular: typing.SupportsFloat | typing.SupportsIndex, shininess: typing.SupportsFloat | typing.SupportsIndex, eye: typing.Any, forward: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_kind: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], light_vector: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], light_rgb: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], specular_model: str = 'blinn') -> numpy.typing.NDArray[numpy.float64]:
    """
    Phong/Blinn colours (n, 3) float64 of points with unit normals.
    """
def visible_surface(algorithm: str, clip: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], face_id: typing.Any, attributes: typing.Any, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, cull_backfaces: bool = True, quads: typing.Any = None) -> Buffers:
    """
    Clip and project triangles given in clip space, then decide visibility with `algorithm` ('zbuffer', 'scanline', 'warnock', 'painter' or 'abuffer'; the A-buffer wants attributes r, g, b, opacity first).
    """
def world_to_clip(vertices: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
    """
    (n, 4) homogeneous clip coordinates M @ (v, 1) of (n, 3) points.
    """
