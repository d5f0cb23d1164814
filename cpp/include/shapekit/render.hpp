#pragma once
// The z-buffer rasterizer: triangles in OpenGL clip space (or already in screen space) to
// depth, face-id and attribute buffers, threaded over image tiles with TBB.
//
// Pipeline (rasterize_clip):
//  1. Clipping in homogeneous clip space, before the divide (Sutherland-Hodgman per triangle):
//     against the near plane z >= -w (so a triangle crossing it is clipped, never dropped, and
//     every kept vertex has w > 0), and against a guard band |x|, |y| <= kGuardBand * w that only
//     bounds the screen coordinates (it lies far outside the image, so it is never visible).
//     The far plane is a per-fragment test (z_ndc > 1 is discarded). An edge is always
//     intersected from its lexicographically smaller endpoint so that two triangles sharing
//     an edge get bit-identical clip vertices (no cracks along clipped shared edges).
//     Clipped polygons are fan-triangulated; the pieces keep the triangle's face id.
//  2. Divide and viewport: x_px = (x/w + 1) * W/2, y_px = (1 - y/w) * H/2 (row 0 at the top),
//     z = z/w (NDC depth in [-1, 1]), plus 1/w for perspective-correct interpolation.
//  3. Setup: x, y snapped to 1/256 pixel (floor(v * 256 + 0.5)); edge functions are exact
//     64-bit integers. Pixel (i, j) is sampled at its centre (i + 0.5, j + 0.5).
//  4. Coverage with the top-left fill rule: a sample exactly on an edge belongs to the
//     triangle only if that edge is a top edge (horizontal, interior below) or a left edge,
//     so adjacent triangles never leave a gap and never both draw a pixel.
//  5. Depth test (strictly nearer wins, so on equal depth the earlier triangle stays). The
//     barycentrics come from the unsnapped corners (snapping decides coverage only, so the
//     depth of a plane is its exact depth at the pixel centre); depth is linear in screen
//     space, attributes perspective-correct:
//     a = sum(b_i a_i / w_i) / sum(b_i / w_i).
// Memory: the screen triangles and set-ups of a frame stay allocated per calling thread and
// are reused by its next frame (~150 MB after a million triangles): fresh pages cost more
// than the rasterization of a large mesh.
// Triangles wound counter-clockwise in NDC (seen from the camera) are front faces; with
// cull_backfaces the others are skipped. Tiles own their pixels: no locks, and the result
// does not depend on the number of threads (each tile draws its triangles in input order).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::render {

constexpr double kGuardBand = 16.0;   // clip |x|, |y| to this many times w
constexpr int kSubpixelBits = 8;      // 1/256 pixel vertex snapping
constexpr int kMaxImageSize = 16384;  // keeps snapped edge functions well inside int64
constexpr int kTileSize = 32;

struct RasterOptions {
  int width = 0;
  int height = 0;
  bool cull_backfaces = true;
  bool depth_test = true;       // false: later triangles overwrite (painter's algorithm)
  bool count_coverage = false;  // also count, per pixel, every triangle covering it
};

// Triangles in screen space: per corner (x_px, y_px, z_ndc, 1/w), 12 doubles per triangle,
// n_attributes floats per corner (3 * n_attributes per triangle), a face id per triangle.
struct ScreenTriangles {
  std::vector<double> corners;
  std::vector<float> attributes;
  std::vector<Index> face_id;
  std::size_t n_attributes = 0;
  std::size_t size() const { return face_id.size(); }
};

struct RasterStats {
  std::int64_t input_triangles = 0;
  std::int64_t clipped_away = 0;    // entirely outside the near plane or guard band
  std::int64_t clipped_pieces = 0;  // triangles produced by clipping crossing triangles
  std::int64_t culled = 0;          // back faces skipped
  std::int64_t degenerate = 0;      // zero snapped area
  std::int64_t rasterized = 0;      // triangles that reached the pixel loop
};

struct RasterResult {
  std::vector<float> depth;            // H*W, +inf where empty
  std::vector<Index> face;             // H*W, -1 where empty
  std::vector<float> attributes;       // H*W*n_attributes, 0 where empty
  std::vector<std::int32_t> coverage;  // H*W when count_coverage
  RasterStats stats;
};

// clip: n_vertices x 4 doubles (clip space); triangles: n_triangles x 3 vertex indices;
// face_id: n_triangles (or null: the triangle index); attributes: n_vertices x n_attributes
// floats (or null when n_attributes == 0). Throws InvalidInput on bad sizes, indices or NaN.
RasterResult rasterize_clip(const double* clip, std::size_t n_vertices, const Index* triangles, std::size_t n_triangles,
                            const Index* face_id, const float* attributes, std::size_t n_attributes,
                            const RasterOptions& options);

// Screen-space triangles as described above (no clipping: coordinates must be finite and
// within the guard band, |x|, |y| <= 2^24 pixels).
RasterResult rasterize_screen(const ScreenTriangles& tris, const RasterOptions& options);

// Stage 1 + 2 alone: clip and project to screen space (exposed for tests and the reference).
// With cull_backfaces, unclipped back faces (by the snapped winding test of stage 3) are
// dropped here already and counted in stats->culled.
ScreenTriangles clip_to_screen(const double* clip, std::size_t n_vertices, const Index* triangles,
                               std::size_t n_triangles, const Index* face_id, const float* attributes,
                               std::size_t n_attributes, int width, int height, RasterStats* stats,
                               bool cull_backfaces = false);

}  // namespace shapekit::render
