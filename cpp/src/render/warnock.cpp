// Warnock's area subdivision. A region (a rectangle of pixels, represented by the pixel
// centres it holds) is classified against its candidate polygons: none left, one left, or a
// surrounding polygon in front of every other one settle it; otherwise it splits in four.
// Image tiles are the first level of the subdivision (processed in parallel).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "render/screen_setup.hpp"
#include "shapekit/visible_surface.hpp"

namespace shapekit::render {

using namespace detail;

namespace {

class Subdivision {
 public:
  Subdivision(const ScreenTriangles& tris, const Setup* setups, int W, std::vector<std::uint32_t>& winner,
              std::vector<double>& depth)
      : tris_(tris), setups_(setups), W_(W), winner_(winner), depth_(depth) {}

  void region(int x0, int y0, int x1, int y1, const std::vector<std::uint32_t>& candidates) {
    // Keep polygons that may cover a pixel centre of the region: bounding boxes overlap and
    // no edge has all four corner centres outside (a convex polygon and a rectangle).
    std::vector<std::uint32_t> here;
    std::vector<std::uint32_t> surrounding;
    for (std::uint32_t t : candidates) {
      const Setup& s = setups_[t];
      if (s.x1 < x0 || s.x0 > x1 || s.y1 < y0 || s.y0 > y1) continue;
      const EdgeFunctions f = edge_functions(s);
      bool outside = false, all_in = true;
      for (int e = 0; e < 3 && !outside; ++e) {
        int n_in = 0;
        for (int c = 0; c < 4; ++c) {
          const int x = c & 1 ? x1 : x0, y = c & 2 ? y1 : y0;
          n_in += f.c[e] + f.dx[e] * x + f.dy[e] * y >= 0;
        }
        outside = n_in == 0;
        all_in &= n_in == 4;
      }
      if (outside) continue;
      here.push_back(t);
      if (all_in) surrounding.push_back(t);
    }
    if (here.empty()) return;  // disjoint from every polygon
    if (here.size() == 1 || (x0 == x1 && y0 == y1)) return fill_nearest(x0, y0, x1, y1, here);
    // A surrounding polygon nearer than every other polygon anywhere in the region: depths
    // are affine, so their extremes over the region lie at its corner centres.
    for (std::uint32_t s : surrounding) {
      const double s_far = extreme(s, x0, y0, x1, y1, true);
      if (!(s_far <= 1.0)) continue;
      bool front = true;
      for (std::uint32_t t : here)
        if (t != s && !(extreme(t, x0, y0, x1, y1, false) > s_far)) {
          front = false;
          break;
        }
      if (front) return fill_nearest(x0, y0, x1, y1, {s});
    }
    const int xm = (x0 + x1) / 2, ym = (y0 + y1) / 2;
    region(x0, y0, xm, ym, here);
    if (xm < x1) region(xm + 1, y0, x1, ym, here);
    if (ym < y1) region(x0, ym + 1, xm, y1, here);
    if (xm < x1 && ym < y1) region(xm + 1, ym + 1, x1, y1, here);
  }

 private:
  double extreme(std::uint32_t t, int x0, int y0, int x1, int y1, bool farthest) const {
    const double* c = &tris_.corners[12 * std::size_t(t)];
    double out = farthest ? -INFINITY : INFINITY;
    for (int k = 0; k < 4; ++k) {
      const double z = depth_at(setups_[t], c, k & 1 ? x1 : x0, k & 2 ? y1 : y0);
      out = farthest ? std::max(out, z) : std::min(out, z);
    }
    return out;
  }

  // The settled cases and single pixels: the nearest covering polygon at each centre.
  void fill_nearest(int x0, int y0, int x1, int y1, const std::vector<std::uint32_t>& polys) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        std::uint32_t best = kNone;
        double best_z = INFINITY;
        for (std::uint32_t t : polys) {
          const Setup& s = setups_[t];
          if (x < s.x0 || x > s.x1 || y < s.y0 || y > s.y1 || !covers(edge_functions(s), x, y)) continue;
          const double z = depth_at(s, &tris_.corners[12 * std::size_t(t)], x, y);
          if (z <= 1.0 && (z < best_z || (z == best_z && t < best))) best_z = z, best = t;
        }
        if (best == kNone) continue;
        winner_[std::size_t(y) * W_ + x] = best;
        depth_[std::size_t(y) * W_ + x] = best_z;
      }
  }

  const ScreenTriangles& tris_;
  const Setup* setups_;
  int W_;
  std::vector<std::uint32_t>& winner_;
  std::vector<double>& depth_;
};

}  // namespace

RasterResult warnock(const ScreenTriangles& tris, const RasterOptions& options) {
  const ScreenSetup screen(tris, options);
  const int W = options.width, H = options.height;
  const Setup* const setups = screen.setups;
  const TileBins tiles = bin_to_tiles(setups, screen.keep, W, H);
  std::vector<std::uint32_t> winner(std::size_t(W) * H, kNone);
  std::vector<double> depth(std::size_t(W) * H, INFINITY);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles.tiles_x * tiles.tiles_y, 1), [&](const tbb::blocked_range<int>& r) {
        Subdivision sub(tris, setups, W, winner, depth);
        for (int tile = r.begin(); tile != r.end(); ++tile) {
          const int x0 = (tile % tiles.tiles_x) * kTileSize, y0 = (tile / tiles.tiles_x) * kTileSize;
          const std::vector<std::uint32_t> polys(tiles.triangles.begin() + tiles.start[tile],
                                                 tiles.triangles.begin() + tiles.start[tile + 1]);
          sub.region(x0, y0, std::min(W - 1, x0 + kTileSize - 1), std::min(H - 1, y0 + kTileSize - 1), polys);
        }
      });
  return resolve(tris, setups, winner, depth, options, screen.stats);
}

}  // namespace shapekit::render
