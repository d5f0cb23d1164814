// 2D raster algorithms: lines, circles, ellipses, polygon scan-line fill (see raster.hpp).
#include "shapekit/raster.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "shapekit/error.hpp"

namespace shapekit::raster {

namespace {

void check_coordinate(std::int64_t v, const char* what) {
  if (v > kMaxCoordinate || v < -kMaxCoordinate)
    throw InvalidInput(std::string(what) + " " + std::to_string(v) +
                       " is outside +-2^28, the supported coordinate range");
}

void check_finite(double v, const char* what) {
  if (!std::isfinite(v)) throw InvalidInput(std::string(what) + " is not finite (" + std::to_string(v) + ")");
}

// Steps i in [lo, hi] of a primitive.
struct StepRange {
  std::int64_t lo, hi;
  bool empty() const { return lo > hi; }
};

// The sub-range of steps where the monotone coordinate g(i) lies in [a, b] (binary search:
// O(log n), which is what lets a long line start at its first visible pixel).
template <class G>
StepRange restrict_steps(StepRange r, G g, std::int64_t a, std::int64_t b) {
  if (r.empty()) return r;
  auto first_true = [&](auto pred) {
    std::int64_t lo = r.lo, hi = r.hi + 1;
    while (lo < hi) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      if (pred(mid))
        hi = mid;
      else
        lo = mid + 1;
    }
    return lo;
  };
  if (g(r.hi) >= g(r.lo))
    return {first_true([&](std::int64_t i) { return g(i) >= a; }),
            first_true([&](std::int64_t i) { return g(i) > b; }) - 1};
  return {first_true([&](std::int64_t i) { return g(i) <= b; }),
          first_true([&](std::int64_t i) { return g(i) < a; }) - 1};
}

template <class X, class Y>
StepRange visible_steps(std::int64_t n_steps, X x_of, Y y_of, const Bounds* bounds) {
  StepRange r{0, n_steps};
  // Both ends inside: so is every step between (the coordinates are monotone), no search.
  if (bounds && bounds->inside(x_of(0), y_of(0)) && bounds->inside(x_of(n_steps), y_of(n_steps))) return r;
  if (!bounds) {
    if (n_steps + 1 > kMaxListedPixels)
      throw InvalidInput("the line has " + std::to_string(n_steps + 1) +
                         " pixels, more than the 2^27 that can be listed; "
                         "draw it into an image (which clips it) instead");
    return r;
  }
  r = restrict_steps(r, x_of, 0, bounds->width - 1);
  return restrict_steps(r, y_of, 0, bounds->height - 1);
}

int sign(std::int64_t v) { return v < 0 ? -1 : 1; }

}  // namespace

namespace {

// Both lines as the course text draws them: from the endpoint with the smaller major
// coordinate (x for |dx| >= |dy|, else y) one pixel per major step, the minor coordinate the
// nearest to the exact line, exact halves going away from that start (Bresenham's listing:
// p = 0 steps) or towards it (the incremental line: "if D1 < D2 the upper pixel, otherwise
// the lower"). Starting from the same end whichever comes first makes the pixels independent
// of the endpoints' order; they are listed from (x0, y0). The exact minor offset of step i is
// floor((2 i |d_minor| + |d_major| - t) / (2 |d_major|)), t = 0 (away) or 1 (towards): integer
// arithmetic, so halves are exact on the longest lines (2 i |d_minor| < 2^59).
void text_line_into(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds,
                    bool halves_towards_start, Pixels& out) {
  for (auto [v, name] : {std::pair{x0, "x0"}, {y0, "y0"}, {x1, "x1"}, {y1, "y1"}}) check_coordinate(v, name);
  const bool x_major = std::abs(x1 - x0) >= std::abs(y1 - y0);
  const bool reversed = x_major ? x1 < x0 : y1 < y0;
  if (reversed) std::swap(x0, x1), std::swap(y0, y1);
  const std::int64_t major_len = x_major ? x1 - x0 : y1 - y0;  // >= 0 after the swap
  const std::int64_t minor_len = std::abs(x_major ? y1 - y0 : x1 - x0);
  const int s_minor = sign(x_major ? y1 - y0 : x1 - x0);
  const std::int64_t major0 = x_major ? x0 : y0, minor0 = x_major ? y0 : x0;
  const std::int64_t twice_major = 2 * std::max<std::int64_t>(major_len, 1);
  const std::int64_t bias = halves_towards_start ? major_len - 1 : major_len;
  auto minor_offset = [&](std::int64_t i) {
    return major_len == 0 ? std::int64_t(0) : (2 * i * minor_len + bias) / twice_major;
  };
  auto major_at = [&](std::int64_t i) { return major0 + i; };
  auto minor_at = [&](std::int64_t i) { return minor0 + s_minor * minor_offset(i); };
  const StepRange r = x_major ? visible_steps(major_len, major_at, minor_at, bounds)
                              : visible_steps(major_len, minor_at, major_at, bounds);
  if (r.empty()) return;
  const std::size_t first = out.size();
  out.reserve(first + static_cast<std::size_t>(2 * (r.hi - r.lo + 1)));
  // The incremental integer loop (Bresenham's error term), started at step r.lo.
  const std::int64_t numerator = 2 * r.lo * minor_len + bias;
  std::int64_t minor = major_len == 0 ? 0 : numerator / twice_major;
  std::int64_t error = major_len == 0 ? 0 : numerator % twice_major;
  for (std::int64_t i = r.lo; i <= r.hi; ++i) {
    const std::int64_t a = major0 + i, b = minor0 + s_minor * minor;
    out.push_back(static_cast<std::int32_t>(x_major ? a : b));
    out.push_back(static_cast<std::int32_t>(x_major ? b : a));
    error += 2 * minor_len;
    if (error >= twice_major) {
      error -= twice_major;
      ++minor;
    }
  }
  if (reversed) {  // list from the caller's (x0, y0): reverse the (x, y) pairs
    std::reverse(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
    for (std::size_t k = first; k + 1 < out.size(); k += 2) std::swap(out[k], out[k + 1]);
  }
}

}  // namespace

Pixels bresenham_line(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds) {
  Pixels out;
  bresenham_line_into(x0, y0, x1, y1, bounds, out);
  return out;
}

void bresenham_line_into(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds,
                         Pixels& out) {
  text_line_into(x0, y0, x1, y1, bounds, false, out);
}

Pixels dda_line(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds) {
  Pixels out;
  dda_line_into(x0, y0, x1, y1, bounds, out);
  return out;
}

void dda_line_into(std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const Bounds* bounds,
                   Pixels& out) {
  text_line_into(x0, y0, x1, y1, bounds, true, out);
}

WeightedPixels wu_line(double x0, double y0, double x1, double y1, const Bounds& bounds) {
  for (auto [v, name] : {std::pair{x0, "x0"}, {y0, "y0"}, {x1, "x1"}, {y1, "y1"}}) check_finite(v, name);
  WeightedPixels out;
  // Liang-Barsky against the image grown by two pixels.
  {
    const double dx = x1 - x0, dy = y1 - y0;
    double t0 = 0, t1 = 1;
    int edge0 = -1, edge1 = -1;
    const double edge[4] = {-2, static_cast<double>(bounds.width) + 1, -2, static_cast<double>(bounds.height) + 1};
    const double p[4] = {-dx, dx, -dy, dy};
    const double q[4] = {x0 - edge[0], edge[1] - x0, y0 - edge[2], edge[3] - y0};
    for (int k = 0; k < 4; ++k) {
      if (p[k] == 0) {
        if (q[k] < 0) return out;
      } else {
        const double t = q[k] / p[k];
        if (p[k] < 0 && t > t0) t0 = t, edge0 = k;
        if (p[k] > 0 && t < t1) t1 = t, edge1 = k;
      }
    }
    if (t0 > t1) return out;
    // The clipped end on its edge exactly, the other coordinate from the slope: x0 + t dx would
    // cancel catastrophically for far endpoints (1e20 + t * -2e20 is off by ~1e4 pixels).
    auto on_edge = [&](int k, double& x, double& y) {
      if (k < 2) {
        x = edge[k];
        y = y0 + (x - x0) * (dy / dx);
      } else {
        y = edge[k];
        x = x0 + (y - y0) * (dx / dy);
      }
    };
    double cx0 = x0, cy0 = y0, cx1 = x1, cy1 = y1;
    if (edge0 >= 0) on_edge(edge0, cx0, cy0);
    if (edge1 >= 0) on_edge(edge1, cx1, cy1);
    x0 = cx0, y0 = cy0, x1 = cx1, y1 = cy1;
  }
  const bool steep = std::abs(y1 - y0) > std::abs(x1 - x0);
  if (steep) std::swap(x0, y0), std::swap(x1, y1);
  if (x0 > x1) std::swap(x0, x1), std::swap(y0, y1);
  const double dx = x1 - x0, dy = y1 - y0;
  const double gradient = dx == 0 ? 1.0 : dy / dx;
  auto plot = [&](std::int64_t major, std::int64_t minor, double w) {
    const std::int64_t x = steep ? minor : major, y = steep ? major : minor;
    if (w > 0 && bounds.inside(x, y)) {
      out.pixels.push_back(static_cast<std::int32_t>(x));
      out.pixels.push_back(static_cast<std::int32_t>(y));
      out.weights.push_back(w);
    }
  };
  auto fpart = [](double v) { return v - std::floor(v); };
  auto endpoint = [&](double x, double y, bool first) {
    const double x_end = std::floor(x + 0.5);
    const double y_end = y + gradient * (x_end - x);
    const double x_gap = first ? 1 - fpart(x + 0.5) : fpart(x + 0.5);
    const auto px = static_cast<std::int64_t>(x_end), py = static_cast<std::int64_t>(std::floor(y_end));
    plot(px, py, (1 - fpart(y_end)) * x_gap);
    plot(px, py + 1, fpart(y_end) * x_gap);
    return std::pair{px, y_end};
  };
  const auto [first_x, first_y] = endpoint(x0, y0, true);
  const auto [last_x, last_y] = endpoint(x1, y1, false);
  (void)last_y;
  for (std::int64_t x = first_x + 1; x < last_x; ++x) {
    const double y = first_y + gradient * static_cast<double>(x - first_x);
    const auto iy = static_cast<std::int64_t>(std::floor(y));
    plot(x, iy, 1 - fpart(y));
    plot(x, iy + 1, fpart(y));
  }
  return out;
}

namespace {

void check_center_radius(std::int64_t xc, std::int64_t yc, std::initializer_list<std::int64_t> radii) {
  check_coordinate(xc, "centre x");
  check_coordinate(yc, "centre y");
  for (std::int64_t r : radii) {
    if (r < 0) throw InvalidInput("radius " + std::to_string(r) + " is negative");
    check_coordinate(r, "radius");
  }
}

// Calls emit(x, y) for the first octant of the midpoint circle, x from 0 while x <= y.
template <class Emit>
void circle_octant(std::int64_t r, Emit emit) {
  std::int64_t x = 0, y = r;
  while (x <= y) {
    emit(x, y);
    ++x;
    if (x * x + y * (y - 1) >= r * r) --y;
  }
}

// Calls emit(x, y) for the first quadrant of the midpoint ellipse, from (0, ry) to (rx, 0).
template <class Emit>
void ellipse_quadrant(std::int64_t rx, std::int64_t ry, Emit emit) {
  if (rx == 0 || ry == 0) {
    for (std::int64_t x = 0; x <= rx; ++x) emit(x, 0);
    for (std::int64_t y = 1; y <= ry; ++y) emit(0, y);
    return;
  }
  using Wide = __int128;  // 4 rx^2 ry^2 exceeds int64 for semi-axes above 2^15
  const Wide rx2 = Wide(rx) * rx, ry2 = Wide(ry) * ry;
  std::int64_t x = 0, y = ry;
  Wide px = 0, py = 2 * rx2 * y;
  Wide p = 4 * ry2 - 4 * rx2 * ry + rx2;  // 4 * (ry^2 - rx^2 ry + rx^2 / 4)
  emit(x, y);
  while (px < py) {
    ++x;
    px += 2 * ry2;
    if (p < 0) {
      p += 4 * (ry2 + px);
    } else {
      --y;
      py -= 2 * rx2;
      p += 4 * (ry2 + px - py);
    }
    emit(x, y);
  }
  // 4 * (ry^2 (x + 1/2)^2 + rx^2 (y - 1)^2 - rx^2 ry^2)
  p = ry2 * (2 * Wide(x) + 1) * (2 * Wide(x) + 1) + 4 * rx2 * (Wide(y) - 1) * (Wide(y) - 1) - 4 * rx2 * ry2;
  while (y > 0) {
    --y;
    py -= 2 * rx2;
    if (p > 0) {
      p += 4 * (rx2 - py);
    } else {
      ++x;
      px += 2 * ry2;
      p += 4 * (rx2 - py + px);
    }
    emit(x, y);
  }
}

// Mirrored pixels (given by offsets from the centre), clipped, unique, sorted by (y, x).
Pixels unique_pixels(std::vector<std::pair<std::int64_t, std::int64_t>>& yx) {
  std::sort(yx.begin(), yx.end());
  yx.erase(std::unique(yx.begin(), yx.end()), yx.end());
  Pixels out;
  out.reserve(2 * yx.size());
  for (auto [y, x] : yx) out.push_back(static_cast<std::int32_t>(x)), out.push_back(static_cast<std::int32_t>(y));
  return out;
}

// Spans from per-row half widths (rows of the image; -1 = the primitive misses the row).
std::vector<Span> spans_from_half_widths(std::int64_t xc, const std::vector<std::int64_t>& half, const Bounds& b) {
  std::vector<Span> spans;
  for (std::int64_t y = 0; y < b.height; ++y) {
    if (half[y] < 0) continue;
    const std::int64_t x0 = std::max<std::int64_t>(0, xc - half[y]), x1 = std::min(b.width - 1, xc + half[y]);
    if (x0 <= x1)
      spans.push_back({static_cast<std::int32_t>(y), static_cast<std::int32_t>(x0), static_cast<std::int32_t>(x1)});
  }
  return spans;
}

}  // namespace

Pixels circle_outline(std::int64_t xc, std::int64_t yc, std::int64_t r, const Bounds* bounds) {
  check_center_radius(xc, yc, {r});
  if (!bounds && 8 * r + 1 > kMaxListedPixels)
    throw InvalidInput("radius " + std::to_string(r) + " has too many pixels to list");
  std::vector<std::pair<std::int64_t, std::int64_t>> yx;
  circle_octant(r, [&](std::int64_t x, std::int64_t y) {
    for (auto [u, v] : {std::pair{x, y}, {y, x}})
      for (std::int64_t su : {-1, 1})
        for (std::int64_t sv : {-1, 1}) {
          const std::int64_t px = xc + su * u, py = yc + sv * v;
          if (!bounds || bounds->inside(px, py)) yx.emplace_back(py, px);
        }
  });
  return unique_pixels(yx);
}

std::vector<Span> circle_spans(std::int64_t xc, std::int64_t yc, std::int64_t r, const Bounds& bounds) {
  check_center_radius(xc, yc, {r});
  std::vector<std::int64_t> half(static_cast<std::size_t>(bounds.height), -1);
  auto widen = [&](std::int64_t row, std::int64_t w) {
    if (row >= 0 && row < bounds.height) half[row] = std::max(half[row], w);
  };
  circle_octant(r, [&](std::int64_t x, std::int64_t y) {
    widen(yc + y, x), widen(yc - y, x), widen(yc + x, y), widen(yc - x, y);
  });
  return spans_from_half_widths(xc, half, bounds);
}

Pixels ellipse_outline(std::int64_t xc, std::int64_t yc, std::int64_t rx, std::int64_t ry, const Bounds* bounds) {
  check_center_radius(xc, yc, {rx, ry});
  if (!bounds && 4 * (rx + ry) + 1 > kMaxListedPixels) throw InvalidInput("the ellipse has too many pixels to list");
  std::vector<std::pair<std::int64_t, std::int64_t>> yx;
  ellipse_quadrant(rx, ry, [&](std::int64_t x, std::int64_t y) {
    for (std::int64_t sx : {-1, 1})
      for (std::int64_t sy : {-1, 1}) {
        const std::int64_t px = xc + sx * x, py = yc + sy * y;
        if (!bounds || bounds->inside(px, py)) yx.emplace_back(py, px);
      }
  });
  return unique_pixels(yx);
}

std::vector<Span> ellipse_spans(std::int64_t xc, std::int64_t yc, std::int64_t rx, std::int64_t ry,
                                const Bounds& bounds) {
  check_center_radius(xc, yc, {rx, ry});
  std::vector<std::int64_t> half(static_cast<std::size_t>(bounds.height), -1);
  ellipse_quadrant(rx, ry, [&](std::int64_t x, std::int64_t y) {
    for (std::int64_t row : {yc - y, yc + y})
      if (row >= 0 && row < bounds.height) half[row] = std::max(half[row], x);
  });
  return spans_from_half_widths(xc, half, bounds);
}

std::vector<Span> polygon_spans(const double* points, std::size_t n_points, const std::int64_t* ring_offsets,
                                std::size_t n_rings, FillRule rule, const Bounds& bounds) {
  struct Edge {
    double x_lo, y_lo, x_hi, y_hi;
    std::int64_t first_row, last_row;  // rows y with y_lo <= y < y_hi
    int direction;                     // +1 when the ring runs towards larger y
  };
  for (std::size_t i = 0; i < 2 * n_points; ++i)
    if (!std::isfinite(points[i]))
      throw InvalidInput("polygon point " + std::to_string(i / 2) + " has a non-finite coordinate " +
                         std::to_string(points[i]));
  if (ring_offsets[0] != 0 || static_cast<std::size_t>(ring_offsets[n_rings]) != n_points)
    throw InvalidInput("ring offsets must start at 0 and end at the number of points");
  // Rows far outside the image are clamped before conversion so that huge coordinates stay exact enough.
  auto row_ceil = [&](double v) {
    return static_cast<std::int64_t>(std::ceil(std::clamp(v, -2.0, static_cast<double>(bounds.height) + 2.0)));
  };
  std::vector<Edge> edges;
  for (std::size_t r = 0; r < n_rings; ++r) {
    const std::int64_t begin = ring_offsets[r], end = ring_offsets[r + 1];
    if (end < begin) throw InvalidInput("ring " + std::to_string(r) + " has decreasing offsets");
    for (std::int64_t i = begin; i < end; ++i) {
      const double* a = points + 2 * i;
      const double* b = points + 2 * (i + 1 < end ? i + 1 : begin);
      if (a[1] == b[1]) continue;  // horizontal edges cross no row's sample line
      const bool up = b[1] > a[1];
      const double* lo = up ? a : b;
      const double* hi = up ? b : a;
      Edge e{lo[0], lo[1], hi[0], hi[1], row_ceil(lo[1]), row_ceil(hi[1]) - 1, up ? 1 : -1};
      e.first_row = std::max<std::int64_t>(e.first_row, 0);
      e.last_row = std::min(e.last_row, bounds.height - 1);
      if (e.first_row <= e.last_row) edges.push_back(e);
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) { return a.first_row < b.first_row; });
  std::vector<Span> spans;
  std::vector<const Edge*> active;
  std::vector<std::pair<double, int>> crossings;
  std::size_t next = 0;
  for (std::int64_t y = edges.empty() ? bounds.height : edges.front().first_row; y < bounds.height; ++y) {
    while (next < edges.size() && edges[next].first_row <= y) active.push_back(&edges[next++]);
    active.erase(std::remove_if(active.begin(), active.end(), [&](const Edge* e) { return e->last_row < y; }),
                 active.end());
    if (active.empty()) {
      if (next == edges.size()) break;
      continue;
    }
    crossings.clear();
    const double yd = static_cast<double>(y);
    for (const Edge* e : active)
      crossings.emplace_back(e->x_lo + (yd - e->y_lo) * (e->x_hi - e->x_lo) / (e->y_hi - e->y_lo), e->direction);
    std::sort(crossings.begin(), crossings.end());
    int winding = 0;
    for (std::size_t k = 0; k + 1 < crossings.size(); ++k) {
      winding += crossings[k].second;
      const bool inside = rule == FillRule::EvenOdd ? ((k + 1) % 2 == 1) : winding != 0;
      if (!inside) continue;
      const double width = static_cast<double>(bounds.width);
      const auto x0 = static_cast<std::int64_t>(std::ceil(std::clamp(crossings[k].first, -1.0, width)));
      const auto x1 = static_cast<std::int64_t>(std::ceil(std::clamp(crossings[k + 1].first, -1.0, width))) - 1;
      const std::int64_t c0 = std::max<std::int64_t>(x0, 0), c1 = std::min(x1, bounds.width - 1);
      if (c0 <= c1)
        spans.push_back({static_cast<std::int32_t>(y), static_cast<std::int32_t>(c0), static_cast<std::int32_t>(c1)});
    }
  }
  return spans;
}

}  // namespace shapekit::raster
