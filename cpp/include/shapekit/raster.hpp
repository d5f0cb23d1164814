#pragma once
// 2D raster algorithms on images held in memory as rows of pixels with C channels each.
//
// Conventions: pixel (x, y) is column x, row y (row 0 at the top) and its centre is the
// integer point (x, y), as in Bresenham's and Wu's papers and scikit-image's draw module.
// Every function clips to the image: pixels outside [0, W) x [0, H) are never touched and
// never returned, and the work is proportional to the visible pixels (lines and circles jump
// to their first visible step), not to the primitive's size.
//
// The geometry (which pixels, which weights) is independent of the pixel type; the painting
// and the fill predicates are templates on it (ImageView<T>).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace shapekit::raster {

// Coordinates are limited so that every integer decision variable stays inside int64.
constexpr std::int64_t kMaxCoordinate = std::int64_t(1) << 28;
// A request to list more pixels than this (without an image to clip to) is refused.
constexpr std::int64_t kMaxListedPixels = std::int64_t(1) << 27;

struct Bounds {
  std::int64_t width = 0, height = 0;
  bool inside(std::int64_t x, std::int64_t y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

// Flat (x, y) pairs.
using Pixels = std::vector<std::int32_t>;

// A horizontal run of pixels y, x0..x1 inclusive, already clipped.
struct Span {
  std::int32_t y, x0, x1;
};

// Bresenham's integer line from (x0, y0) to (x1, y1), both ends included, every octant:
// max(|dx|, |dy|) + 1 pixels before clipping, listed from (x0, y0). As the course text's
// listing: drawn from the endpoint with the smaller major coordinate (so the pixels do not
// depend on which endpoint comes first), step i of it on
// minor = minor0 + s * floor((2 i |d_minor| + |d_major|) / (2 |d_major|)): exact halves round
// away from that start (the listing steps when its decision variable is 0), which lets the
// loop start at the first visible step. bounds == nullptr lists every pixel (refused beyond
// kMaxListedPixels). O(visible pixels).
Pixels bresenham_line(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds);

// The incremental line (digital differential analyser) as the course text states it: from the
// same start, the minor coordinate advanced by the slope each step and the nearest pixel
// shaded, an exact half going to the start's side ("if D1 < D2 the upper pixel, otherwise the
// lower"): floor((2 i |d_minor| + |d_major| - 1) / (2 |d_major|)), evaluated exactly. Differs
// from Bresenham only at exact halves. O(visible pixels).
Pixels dda_line(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds);

// The same two, appending to `out` (reused across many lines, no allocation per line).
void bresenham_line_into(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds,
                         Pixels& out);
void dda_line_into(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds,
                   Pixels& out);

// Xiaolin Wu's anti-aliased line between real endpoints: pixel pairs straddling the line
// with weights summing to ~1 per major-axis step (the endpoint pixels weighted by their
// coverage). The segment is first clipped (Liang-Barsky) to the image grown by two pixels,
// so that clipping never changes a visible weight. O(visible length).
struct WeightedPixels {
  Pixels pixels;
  std::vector<double> weights;
};
WeightedPixels wu_line(double x0, double y0, double x1, double y1, const Bounds& bounds);

// The midpoint circle of integer radius r >= 0: one octant by the integer decision variable
// p = (x + 1)^2 + y (y - 1) - r^2 (keep y while p < 0), mirrored eight ways. Outline pixels are
// unique; the filled disc is, per row, every pixel between the outline's extremes. O(r).
Pixels circle_outline(std::int64_t xc, std::int64_t yc, std::int64_t r, const Bounds* bounds);
std::vector<Span> circle_spans(std::int64_t xc, std::int64_t yc, std::int64_t r, const Bounds& bounds);

// The midpoint ellipse with integer semi-axes rx, ry >= 0 (axis-aligned): region 1 where the
// slope is above -1 steps x, region 2 steps y, decision variables scaled by 4 to stay integer;
// mirrored four ways. rx == 0 or ry == 0 is the straight segment. O(rx + ry).
Pixels ellipse_outline(std::int64_t xc, std::int64_t yc, std::int64_t rx, std::int64_t ry, const Bounds* bounds);
std::vector<Span> ellipse_spans(std::int64_t xc, std::int64_t yc, std::int64_t rx, std::int64_t ry,
                                const Bounds& bounds);

enum class FillRule { EvenOdd, NonZero };

// Scan-line fill of polygons with several rings (points: n (x, y) pairs; ring r is points
// ring_offsets[r] .. ring_offsets[r + 1] - 1, implicitly closed). Pixel centre (x, y) is inside
// when the edges crossing row y at x_c <= x (edge spans y_lo <= y < y_hi, x_c from the lower
// endpoint) give odd parity (even-odd) or a non-zero sum of directions (non-zero). An edge
// table sorted by y_lo feeds an active edge list. O(E log E + rows * active log active + pixels).
std::vector<Span> polygon_spans(const double* points, std::size_t n_points, const std::int64_t* ring_offsets,
                                std::size_t n_rings, FillRule rule, const Bounds& bounds);

// ----------------------------------------------------------------------------- images
template <class T>
struct ImageView {
  T* data;
  std::int64_t height, width, channels;
  T* at(std::int64_t x, std::int64_t y) const { return data + (y * width + x) * channels; }
  Bounds bounds() const { return {width, height}; }
};

template <class T>
void paint_pixels(const ImageView<T>& image, const Pixels& pixels, const T* color) {
  for (std::size_t i = 0; i + 1 < pixels.size(); i += 2)
    std::copy(color, color + image.channels, image.at(pixels[i], pixels[i + 1]));
}

template <class T>
void paint_spans(const ImageView<T>& image, const std::vector<Span>& spans, const T* color) {
  for (const Span& s : spans)
    for (std::int64_t x = s.x0; x <= s.x1; ++x) std::copy(color, color + image.channels, image.at(x, s.y));
}

// pixel = pixel * (1 - w) + color * w per channel; integer types round and saturate.
template <class T>
void blend_pixels(const ImageView<T>& image, const WeightedPixels& wp, const double* color) {
  for (std::size_t k = 0; k < wp.weights.size(); ++k) {
    const double w = std::clamp(wp.weights[k], 0.0, 1.0);
    T* p = image.at(wp.pixels[2 * k], wp.pixels[2 * k + 1]);
    for (std::int64_t c = 0; c < image.channels; ++c) {
      const double v = static_cast<double>(p[c]) * (1.0 - w) + color[c] * w;
      if constexpr (std::is_integral_v<T>) {
        const double lo = static_cast<double>(std::numeric_limits<T>::min());
        const double hi = static_cast<double>(std::numeric_limits<T>::max());
        p[c] = static_cast<T>(std::clamp(std::floor(v + 0.5), lo, hi));
      } else {
        p[c] = static_cast<T>(v);
      }
    }
  }
}

// --------------------------------------------------------------------------- region fill
enum class Connectivity { Four = 4, Eight = 8 };
enum class FillMethod { Span, Queue };

// Marks in `mask` (width * height bytes, 1 = filled) the pixels connected to the seed for
// which inside(x, y) holds (it may be asked more than once per pixel, so it should be cheap;
// the bindings precompute it as one byte per pixel; painting comes after, from the mask).
// Span: Smith's/Heckbert's scan-line seed fill: a popped seed is grown into its whole run on
// its row, then the rows above and below are scanned over that run (widened by one pixel each
// side for 8-connectivity) and one seed is pushed per run found. Queue: breadth-first over
// single pixels. Both keep their work list on the heap (no recursion), O(filled pixels).
// Returns the number of pixels marked; a seed outside the image or not inside marks none.
template <class Inside>
std::int64_t fill_region(const Bounds& b, std::int64_t seed_x, std::int64_t seed_y, Connectivity conn,
                         FillMethod method, Inside inside, std::vector<std::uint8_t>& mask) {
  mask.assign(static_cast<std::size_t>(b.width * b.height), 0);
  if (!b.inside(seed_x, seed_y) || !inside(seed_x, seed_y)) return 0;
  const std::int64_t W = b.width, H = b.height;
  auto open = [&](std::int64_t x, std::int64_t y) { return !mask[y * W + x] && inside(x, y); };
  std::int64_t filled = 0;
  if (method == FillMethod::Queue) {
    struct Cell {
      std::int32_t x, y;  // kept apart: no division per pixel to recover them
    };
    std::vector<Cell> queue{{static_cast<std::int32_t>(seed_x), static_cast<std::int32_t>(seed_y)}};
    mask[seed_y * W + seed_x] = 1;
    const int n_neighbours = conn == Connectivity::Four ? 4 : 8;
    static constexpr int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::int64_t x = queue[head].x, y = queue[head].y;
      for (int k = 0; k < n_neighbours; ++k) {
        const std::int64_t nx = x + dx[k], ny = y + dy[k];
        if (b.inside(nx, ny) && open(nx, ny)) {
          mask[ny * W + nx] = 1;
          queue.push_back({static_cast<std::int32_t>(nx), static_cast<std::int32_t>(ny)});
        }
      }
    }
    return static_cast<std::int64_t>(queue.size());
  }
  const std::int64_t widen = conn == Connectivity::Eight ? 1 : 0;
  struct Seed {
    std::int64_t x, y;
  };
  std::vector<Seed> stack{{seed_x, seed_y}};
  while (!stack.empty()) {
    const Seed s = stack.back();
    stack.pop_back();
    if (!open(s.x, s.y)) continue;
    std::int64_t left = s.x, right = s.x;
    while (left > 0 && open(left - 1, s.y)) --left;
    while (right + 1 < W && open(right + 1, s.y)) ++right;
    for (std::int64_t x = left; x <= right; ++x) mask[s.y * W + x] = 1;
    filled += right - left + 1;
    for (const std::int64_t y : {s.y - 1, s.y + 1}) {
      if (y < 0 || y >= H) continue;
      bool in_run = false;
      for (std::int64_t x = std::max<std::int64_t>(0, left - widen); x <= std::min(W - 1, right + widen); ++x) {
        const bool o = open(x, y);
        if (o && !in_run) stack.push_back({x, y});
        in_run = o;
      }
    }
  }
  return filled;
}

template <class T>
bool same_color(const T* a, const T* b, std::int64_t channels) {
  return std::equal(a, a + channels, b);
}

}  // namespace shapekit::raster
