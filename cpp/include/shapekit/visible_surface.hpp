#pragma once
// The seeds' visible-surface algorithms beside the z-buffer (render.hpp). Each takes the
// same screen-space triangles (clip_to_screen's output: clipped, projected, with attributes)
// and the same coverage rule (snapped integer edge functions, top-left rule, pixel centres,
// far plane per pixel), so each returns the z-buffer's RasterResult: the same face ids,
// depths and attributes except where two surfaces' depths tie within rounding. They differ in
// how visibility is decided:
//   scanline  - per row an active polygon list and an active edge list of span crossings;
//               depth compared along each span piece, once at its two ends when one surface
//               is nearer at both (depths are linear, so it is nearer throughout).
//               O(H * (a log a) + covered pixels * depth complexity), a = active polygons.
//   painter   - Newell-Newell-Sancha depth sort: order by farthest z, the five tests (x
//               extents, y extents, P behind Q's plane, Q in front of P's plane, projections
//               disjoint), reorder, split a polygon by the other's plane on cyclic overlap or
//               interpenetration, then paint far to near without a depth test.
//               O(n log n + n * k) tests, k = polygons overlapping in depth; O(n^2) worst case.
//   bsp       - a binary space partitioning tree of the triangles' planes (world space),
//               built once; back-to-front traversal for any eye point, then painting.
//               Build O(n^2) worst case (O(n log n) for scenes that split well), traversal O(n).
//   warnock   - area subdivision: a region is empty, filled by its only polygon, or filled by
//               a surrounding polygon in front of all others; otherwise it is split in four
//               down to single pixels. Image tiles are the first level (threaded).
//               O(regions * polygons per region).
//   abuffer   - per-pixel fragment lists with 4x4 coverage masks and opacity: transparent
//               surfaces and anti-aliased edges (Carpenter's A-buffer).
//               O(covered pixels * (fragments + 16 log fragments)).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "shapekit/render.hpp"

namespace shapekit::render {

RasterResult scanline(const ScreenTriangles& tris, const RasterOptions& options);
RasterResult warnock(const ScreenTriangles& tris, const RasterOptions& options);

struct PainterStats {
  std::int64_t tested_pairs = 0;  // pairs that overlap in depth and went through the tests
  std::int64_t reordered = 0;     // polygons moved in front of the current one
  std::int64_t splits = 0;        // polygons split by another's plane
  std::int64_t unresolved = 0;    // orders forced when no split was possible (coplanar ties)
  std::int64_t painted = 0;       // pieces painted
};
RasterResult painter(const ScreenTriangles& tris, const RasterOptions& options, PainterStats* stats = nullptr);

// A BSP tree of triangles in world space; a piece is a convex part of one input triangle,
// its corners given by barycentric weights of that triangle's three vertices.
class BspTree {
 public:
  BspTree(const double* vertices, std::size_t n_vertices, const Index* triangles, std::size_t n_triangles);
  // Pieces back to front as seen from the homogeneous eye (x, y, z, 1) or, for a parallel
  // projection, the direction towards the viewer (dx, dy, dz, 0).
  std::vector<std::uint32_t> back_to_front(const double eye[4]) const;
  // Renders the tree through clip_matrix (4x4 row-major, world -> clip) with per-vertex
  // attributes (n_vertices x n_attributes, or null) and face ids (per triangle, or null).
  RasterResult render(const double clip_matrix[16], const double eye[4], const Index* face_id, const float* attributes,
                      std::size_t n_attributes, const RasterOptions& options) const;
  std::size_t n_pieces() const { return pieces_.size(); }
  std::size_t n_nodes() const { return nodes_.size(); }
  std::size_t n_triangles() const { return triangles_.size() / 3; }
  std::int64_t splits() const { return splits_; }
  int depth() const { return depth_; }

  struct Piece {
    std::uint32_t source;
    std::vector<double> weights;  // 3 per corner
  };
  struct Node {
    double plane[4];                     // n . p + d, n unit
    std::int64_t front = -1, back = -1;  // child nodes
    std::vector<std::uint32_t> pieces;   // coplanar with the plane
  };

 private:
  std::vector<double> vertices_;
  std::vector<Index> triangles_;
  std::vector<Piece> pieces_;
  std::vector<Node> nodes_;
  std::int64_t splits_ = 0;
  int depth_ = 0;
};

struct ABufferResult {
  RasterResult buffers;        // face id, depth and attributes of the nearest surface at each centre
  std::vector<float> rgba;     // H*W*4, straight (not premultiplied) colour and coverage * opacity
  std::int64_t fragments = 0;  // fragments stored
  int max_fragments = 0;       // deepest pixel list
};
// Quad faces shaded bilinearly (the course text's quadrilaterals) instead of over their fan
// triangles: a fragment of a screen triangle whose face f has quad[f] >= 0 takes its r, g, b,
// opacity from that quad's four corner values, weighted bilinearly at the (u, v) of the
// fragment's world point (polygons::bilinear_coordinates), which the corners' attributes
// position .. position + 2 carry (world x, y, z, interpolated perspective-correctly).
struct BilinearQuads {
  const std::int32_t* quad = nullptr;  // per face id: a row of corners and values, or -1
  std::size_t n_faces = 0;
  const double* corners = nullptr;  // per row: 4 x 3 world corners in winding order
  const float* values = nullptr;    // per row: 4 x 4 r, g, b, opacity
  std::size_t n_quads = 0;
  std::size_t position = 4;  // the first of the three world-position attributes
};
// Attributes 0..3 of every corner are the surface's r, g, b, opacity (in [0, 1]); further
// attributes are only interpolated into buffers.attributes.
ABufferResult abuffer(const ScreenTriangles& tris, const RasterOptions& options, const BilinearQuads* quads = nullptr);

}  // namespace shapekit::render
