// Scan-line visible-surface algorithm (Wylie, Romney, Evans and Erdahl; Watkins): rows of
// the image in bands of kBand rows (threaded); per row an active polygon list from a y-sorted
// edge table, and an active edge list of each active polygon's entering and leaving crossings
// sorted by x; the sweep along the row keeps the set of polygons the span is inside.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "render/screen_setup.hpp"
#include "shapekit/visible_surface.hpp"

namespace shapekit::render {

using namespace detail;

namespace {
constexpr int kBand = 16;

struct Crossing {
  int x;  // first pixel inside (enter) or first pixel past the span (leave)
  bool enter;
  std::uint32_t tri;
  bool operator<(const Crossing& o) const { return x < o.x || (x == o.x && enter < o.enter); }
};
}  // namespace

RasterResult scanline(const ScreenTriangles& tris, const RasterOptions& options) {
  const ScreenSetup screen(tris, options);
  const int W = options.width, H = options.height;
  const Setup* const setups = screen.setups;
  const std::size_t n = tris.size();

  // Edge table: polygons bucketed by the band of their first row, in input order.
  const int n_bands = (H + kBand - 1) / kBand;
  std::vector<std::vector<std::uint32_t>> band(n_bands);
  for (std::size_t t = 0; t < n; ++t)
    if (screen.keep[t] == kKept)
      for (int b = setups[t].y0 / kBand; b <= setups[t].y1 / kBand; ++b) band[b].push_back(std::uint32_t(t));

  std::vector<std::uint32_t> winner(std::size_t(W) * H, kNone);
  std::vector<double> depth(std::size_t(W) * H, INFINITY);
  tbb::parallel_for(tbb::blocked_range<int>(0, n_bands, 1), [&](const tbb::blocked_range<int>& r) {
    std::vector<std::uint32_t> table, active;
    std::vector<Crossing> edges;
    std::vector<std::uint32_t> inside;
    for (int b = r.begin(); b != r.end(); ++b) {
      const int row0 = b * kBand, row1 = std::min(H, row0 + kBand);
      table = band[b];  // sorted by first row (stable: input order within a row)
      std::stable_sort(table.begin(), table.end(), [&](std::uint32_t a, std::uint32_t c) {
        return std::max(setups[a].y0, row0) < std::max(setups[c].y0, row0);
      });
      active.clear();
      std::size_t next = 0;
      for (int y = row0; y < row1; ++y) {
        // Active polygon list: add polygons starting on this row, drop those that ended.
        while (next < table.size() && std::max(setups[table[next]].y0, row0) <= y) active.push_back(table[next++]);
        active.erase(std::remove_if(active.begin(), active.end(), [&](std::uint32_t t) { return setups[t].y1 < y; }),
                     active.end());
        // Active edge list: exact span crossings of every active polygon on this row.
        edges.clear();
        for (std::uint32_t t : active) {
          int xl, xr;
          if (row_span(setups[t], edge_functions(setups[t]), y, xl, xr)) {
            edges.push_back({xl, true, t});
            edges.push_back({xr + 1, false, t});
          }
        }
        std::sort(edges.begin(), edges.end());
        inside.clear();
        const std::size_t row = std::size_t(y) * W;
        for (std::size_t e = 0; e < edges.size();) {
          const int x = edges[e].x;
          for (; e < edges.size() && edges[e].x == x; ++e) {
            if (edges[e].enter) {
              inside.push_back(edges[e].tri);
            } else {
              inside.erase(std::find(inside.begin(), inside.end(), edges[e].tri));
            }
          }
          if (inside.empty() || e == edges.size()) continue;
          const int x_end = std::min(edges[e].x, W) - 1;  // the span piece [x, x_end] has a fixed set
          if (x > x_end) continue;
          auto nearest = [&](int px, double& best_z) {
            std::uint32_t best = kNone;
            best_z = INFINITY;
            for (std::uint32_t t : inside) {
              const double z = depth_at(setups[t], &tris.corners[12 * std::size_t(t)], px, y);
              if (z <= 1.0 && (z < best_z || (z == best_z && t < best))) best_z = z, best = t;
            }
            return best;
          };
          double z0, z1;
          const std::uint32_t w0 = nearest(x, z0);
          const std::uint32_t w1 = inside.size() == 1 || x == x_end ? w0 : nearest(x_end, z1);
          if (w0 == w1 && w0 != kNone) {
            // Depth differences are linear along the row: nearest at both ends, nearest throughout.
            const Setup& s = setups[w0];
            const double* c = &tris.corners[12 * std::size_t(w0)];
            for (int px = x; px <= x_end; ++px) {
              winner[row + px] = w0;
              depth[row + px] = depth_at(s, c, px, y);
            }
          } else {
            for (int px = x; px <= x_end; ++px) {
              double z;
              const std::uint32_t t = nearest(px, z);
              winner[row + px] = t;
              depth[row + px] = z;
            }
          }
        }
      }
    }
  });
  return resolve(tris, setups, winner, depth, options, screen.stats);
}

}  // namespace shapekit::render
