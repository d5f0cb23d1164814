#pragma once
// Triangle set-up shared by every visible-surface algorithm (internal to the core): vertex
// snapping to 1/256 pixel, orientation, back-face and degeneracy tests, the pixel bounding
// box, and the exact top-left coverage and depth of a pixel centre. Every algorithm decides
// coverage with these same integer edge functions, so they all cover exactly the pixels the
// z-buffer covers and differ only in how they decide which covering surface is visible.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "shapekit/render.hpp"

namespace shapekit::render::detail {

constexpr std::int64_t kSub = std::int64_t{1} << kSubpixelBits;  // 256
constexpr std::int64_t kHalf = kSub / 2;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

struct Setup {
  std::int32_t X[3], Y[3];  // snapped (|v| <= 2^28): coverage only; products are taken in int64
  double fx[3], fy[3];      // unsnapped: barycentrics for interpolation (exact plane depths)
  double inv_farea;
  int x0, x1, y0, y1;  // pixel bounding box, inclusive, clamped to the image
  std::uint32_t tri;   // index into the screen triangles
  std::uint8_t corner[3];
};

enum Keep : std::uint8_t { kOffScreen = 0, kKept = 1, kDegenerate = 2, kCulled = 3 };

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {  // b > 0
  std::int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}

// Checks the screen triangles (sizes, finite, |x|, |y| <= 2^20) and the image size.
void validate_screen(const ScreenTriangles& tris, const RasterOptions& options);

// Sets up triangle t (12 doubles of corners); returns its Keep class (s is valid for kKept).
Keep setup_triangle(const double* corners, std::uint32_t t, int width, int height, bool cull_backfaces, Setup& s);

// All triangles in parallel; fills keep[t] and counts the classes into stats. The set-ups
// live in scratch memory of the calling thread, valid until its next setup_all: a frame of a
// million triangles needs ~100 MB, and fresh pages from the kernel (faulted in and zeroed
// every frame) cost more than the set-up itself.
const Setup* setup_all(const ScreenTriangles& tris, const RasterOptions& options, std::vector<std::uint8_t>& keep,
                       RasterStats& stats);

// The start of a visible-surface algorithm on screen triangles from outside: validate_screen,
// then setup_all (the set-ups, each triangle's Keep class and the classes' counts).
struct ScreenSetup {
  RasterStats stats;
  std::vector<std::uint8_t> keep;
  const Setup* setups = nullptr;
  ScreenSetup(const ScreenTriangles& tris, const RasterOptions& options) {
    validate_screen(tris, options);
    setups = setup_all(tris, options, keep, stats);
  }
};

// floor(v * 256 + 0.5) as an integer, inline (|v| <= 2^20 pixels): vertex snapping.
inline std::int64_t snap(double v) {
  const double t = v * double(kSub) + 0.5;
  const auto i = static_cast<std::int64_t>(t);
  return i - (t < double(i));
}

// Triangles binned to kTileSize tiles: tile i holds triangles[start[i] .. start[i + 1]) in input order.
struct TileBins {
  int tiles_x = 0, tiles_y = 0;
  std::vector<std::int64_t> start;
  std::vector<std::uint32_t> triangles;
};
// margin widens every bounding box by that many pixels (the A-buffer's subsamples reach past
// the pixel-centre box).
TileBins bin_to_tiles(const Setup* setups, const std::vector<std::uint8_t>& keep, int width, int height,
                      int margin = 0);

// Edge e of s (opposite corner e) as an affine function of the integer pixel (x, y):
// covered iff c + dx * x + dy * y >= 0 for all three edges (bias of the top-left rule included).
struct EdgeFunctions {
  std::int64_t c[3], dx[3], dy[3];
};
inline EdgeFunctions edge_functions(const Setup& s) {
  EdgeFunctions f;
  for (int e = 0; e < 3; ++e) {
    const int a = (e + 1) % 3, b = (e + 2) % 3;
    const std::int64_t ex = std::int64_t(s.X[b]) - s.X[a], ey = std::int64_t(s.Y[b]) - s.Y[a];
    const bool top_left = ey < 0 || (ey == 0 && ex > 0);
    // E(px, py) = ex (py - Ya) - ey (px - Xa) at the sample px = 256 x + 128, py = 256 y + 128.
    f.c[e] = ex * (kHalf - s.Y[a]) - ey * (kHalf - s.X[a]) + (top_left ? 0 : -1);
    f.dx[e] = -ey * kSub;
    f.dy[e] = ex * kSub;
  }
  return f;
}

inline bool covers(const EdgeFunctions& f, int x, int y) {
  for (int e = 0; e < 3; ++e)
    if (f.c[e] + f.dx[e] * x + f.dy[e] * y < 0) return false;
  return true;
}

// The covered pixel columns [xl, xr] of row y (clamped to the bounding box); false if none.
// Exact: each edge bounds x from one side by an integer division of its edge function.
inline bool row_span(const Setup& s, const EdgeFunctions& f, int y, int& xl, int& xr) {
  std::int64_t lo = s.x0, hi = s.x1;
  for (int e = 0; e < 3; ++e) {
    const std::int64_t c = f.c[e] + f.dy[e] * y, d = f.dx[e];  // c + d x >= 0
    if (d > 0)
      lo = std::max(lo, -floor_div(c, d));  // x >= ceil(-c / d)
    else if (d < 0)
      hi = std::min(hi, floor_div(c, -d));  // x <= floor(c / -d)
    else if (c < 0)
      return false;
  }
  xl = int(lo), xr = int(hi);
  return lo <= hi;
}

// Barycentrics (of the setup's corner order) of the centre of pixel (x, y).
inline void barycentrics(const Setup& s, double cx, double cy, double b[3]) {
  b[0] = ((s.fx[2] - s.fx[1]) * (cy - s.fy[1]) - (s.fy[2] - s.fy[1]) * (cx - s.fx[1])) * s.inv_farea;
  b[1] = ((s.fx[0] - s.fx[2]) * (cy - s.fy[2]) - (s.fy[0] - s.fy[2]) * (cx - s.fx[2])) * s.inv_farea;
  b[2] = ((s.fx[1] - s.fx[0]) * (cy - s.fy[0]) - (s.fy[1] - s.fy[0]) * (cx - s.fx[0])) * s.inv_farea;
}

// NDC depth of the triangle's plane at the centre of pixel (x, y) (the z-buffer's arithmetic).
inline double depth_at(const Setup& s, const double* corners, int x, int y) {
  double b[3];
  barycentrics(s, x + 0.5, y + 0.5, b);
  return b[0] * corners[4 * s.corner[0] + 2] + b[1] * corners[4 * s.corner[1] + 2] +
         b[2] * corners[4 * s.corner[2] + 2];
}

// Perspective-correct attributes of triangle s at the centre of (x, y) into out[k].
void interpolate_attributes(const ScreenTriangles& tris, const Setup& s, int x, int y, float* out);

// Depth, face ids and attributes of an image from the winning screen triangle of each pixel
// (kNone: empty) and its depth: the deferred resolve every per-pixel algorithm shares.
RasterResult resolve(const ScreenTriangles& tris, const Setup* setups, const std::vector<std::uint32_t>& winner,
                     const std::vector<double>& depth, const RasterOptions& options, const RasterStats& stats);

}  // namespace shapekit::render::detail
