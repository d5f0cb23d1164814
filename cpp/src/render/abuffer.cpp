// The A-buffer (Carpenter 1984): per pixel a list of fragments, each a surface's coverage
// mask over a 4x4 grid of subsamples, its depth and its colour with opacity; the list is
// resolved front to back per subsample, so transparent surfaces blend and partly covered
// edge pixels are anti-aliased. Threaded over image tiles (fragments stay tile-local).
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "render/screen_setup.hpp"
#include "shapekit/error.hpp"
#include "shapekit/polygons.hpp"
#include "shapekit/visible_surface.hpp"

namespace shapekit::render {

using namespace detail;

namespace {

constexpr int kGrid = 4;  // 4 x 4 subsamples at (i + 1/2) / 4 of a pixel
constexpr int kSamples = kGrid * kGrid;

struct Fragment {
  std::uint16_t pixel;  // within the tile
  std::uint16_t mask;   // subsamples covered
  std::uint32_t tri;
  double depth;  // at the pixel centre (the plane, even where the centre is not covered)
  float rgba[4];
  bool centre;  // the centre sample is covered (top-left rule): the z-buffer's sample
};

void check_quads(const BilinearQuads& q, const ScreenTriangles& tris) {
  if (q.position + 3 > tris.n_attributes)
    throw InvalidInput("A-buffer: bilinear quads need the world position in attributes " + std::to_string(q.position) +
                       ".." + std::to_string(q.position + 2) + ", but corners have " +
                       std::to_string(tris.n_attributes));
  for (std::size_t f = 0; f < q.n_faces; ++f)
    if (q.quad[f] >= 0 && std::size_t(q.quad[f]) >= q.n_quads)
      throw InvalidInput("A-buffer: face " + std::to_string(f) + " names quad " + std::to_string(q.quad[f]) + " of " +
                         std::to_string(q.n_quads));
}

// The bilinear r, g, b, opacity of a quad face at the world point in attr[position ..], or
// rgba unchanged for other faces (and where the quad is degenerate).
void bilinear_rgba(const BilinearQuads& q, Index face, const float* attr, float rgba[4]) {
  const std::int32_t row = face >= 0 && std::size_t(face) < q.n_faces ? q.quad[face] : -1;
  if (row < 0) return;
  const double p[3] = {attr[q.position], attr[q.position + 1], attr[q.position + 2]};
  double uv[2];
  polygons::bilinear_coordinates(q.corners + 12 * std::size_t(row), p, 3, 8, uv);
  if (!(std::isfinite(uv[0]) && std::isfinite(uv[1]))) return;
  const double u = uv[0], v = uv[1];
  const double w[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
  const float* c = q.values + 16 * std::size_t(row);
  for (int ch = 0; ch < 4; ++ch)
    rgba[ch] = float(w[0] * c[ch] + w[1] * c[4 + ch] + w[2] * c[8 + ch] + w[3] * c[12 + ch]);
}

}  // namespace

ABufferResult abuffer(const ScreenTriangles& tris, const RasterOptions& options, const BilinearQuads* quads) {
  validate_screen(tris, options);
  if (tris.n_attributes < 4)
    throw InvalidInput("A-buffer: every corner needs at least 4 attributes (r, g, b, opacity), got " +
                       std::to_string(tris.n_attributes));
  if (quads) check_quads(*quads, tris);
  const int W = options.width, H = options.height;
  const std::size_t k = tris.n_attributes;
  RasterStats stats;
  std::vector<std::uint8_t> keep;
  const Setup* const setups = setup_all(tris, options, keep, stats);
  const TileBins tiles = bin_to_tiles(setups, keep, W, H, 1);  // fragments reach one pixel past the box
  std::vector<std::uint32_t> winner(std::size_t(W) * H, kNone);
  std::vector<double> depth(std::size_t(W) * H, INFINITY);
  ABufferResult out;
  out.rgba.assign(std::size_t(W) * H * 4, 0.0f);
  std::atomic<std::int64_t> n_fragments{0};
  std::atomic<int> deepest{0};

  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles.tiles_x * tiles.tiles_y, 1), [&](const tbb::blocked_range<int>& r) {
        std::vector<Fragment> frags;
        std::vector<float> attr(k);
        for (int tile = r.begin(); tile != r.end(); ++tile) {
          const int tx0 = (tile % tiles.tiles_x) * kTileSize, ty0 = (tile / tiles.tiles_x) * kTileSize;
          const int tx1 = std::min(W - 1, tx0 + kTileSize - 1), ty1 = std::min(H - 1, ty0 + kTileSize - 1);
          frags.clear();
          for (std::int64_t b = tiles.start[tile]; b < tiles.start[tile + 1]; ++b) {
            const std::uint32_t t = tiles.triangles[std::size_t(b)];
            const Setup& s = setups[t];
            const EdgeFunctions f = edge_functions(s);
            // Subsample (i, j) sits at offset ((2i + 1) 256 / 8 - 128, ...) from the centre in 1/256 pixel;
            // dx / 256 and dy / 256 are the edge function's steps per 1/256 pixel.
            std::int64_t off[3][kSamples];
            for (int e = 0; e < 3; ++e)
              for (int j = 0; j < kGrid; ++j)
                for (int i = 0; i < kGrid; ++i) {
                  const std::int64_t ox = (2 * i + 1) * kSub / (2 * kGrid) - kHalf,
                                     oy = (2 * j + 1) * kSub / (2 * kGrid) - kHalf;
                  off[e][j * kGrid + i] = f.dx[e] / kSub * ox + f.dy[e] / kSub * oy;
                }
            // Subsamples reach half a pixel beyond the centres: widen the box by one pixel.
            const int x0 = std::max(tx0, s.x0 - 1), x1 = std::min(tx1, s.x1 + 1);
            const int y0 = std::max(ty0, s.y0 - 1), y1 = std::min(ty1, s.y1 + 1);
            const double* c = &tris.corners[12 * std::size_t(t)];
            for (int y = y0; y <= y1; ++y)
              for (int x = x0; x <= x1; ++x) {
                std::uint16_t mask = 0;
                for (int q = 0; q < kSamples; ++q) {
                  bool in = true;
                  for (int e = 0; e < 3 && in; ++e) in = f.c[e] + f.dx[e] * x + f.dy[e] * y + off[e][q] >= 0;
                  mask |= std::uint16_t(in) << q;
                }
                const bool centre = x >= s.x0 && x <= s.x1 && y >= s.y0 && y <= s.y1 && covers(f, x, y);
                if (!mask && !centre) continue;
                const double z = depth_at(s, c, x, y);
                if (!(z <= 1.0)) continue;  // beyond the far plane at this pixel
                Fragment fr;
                fr.pixel = std::uint16_t((y - ty0) * kTileSize + (x - tx0));
                fr.mask = mask;
                fr.tri = t;
                fr.depth = z;
                fr.centre = centre;
                interpolate_attributes(tris, s, x, y, attr.data());
                float rgba[4] = {attr[0], attr[1], attr[2], attr[3]};
                if (quads) bilinear_rgba(*quads, tris.face_id[s.tri], attr.data(), rgba);
                for (int i = 0; i < 4; ++i) fr.rgba[i] = std::clamp(rgba[i], 0.0f, 1.0f);
                frags.push_back(fr);
              }
          }
          // Per pixel: fragments front to back (ties: earlier triangle in front, as the z-buffer).
          std::sort(frags.begin(), frags.end(), [](const Fragment& a, const Fragment& b) {
            if (a.pixel != b.pixel) return a.pixel < b.pixel;
            if (a.depth != b.depth) return a.depth < b.depth;
            return a.tri < b.tri;
          });
          n_fragments += std::int64_t(frags.size());
          for (std::size_t lo = 0; lo < frags.size();) {
            std::size_t hi = lo;
            while (hi < frags.size() && frags[hi].pixel == frags[lo].pixel) ++hi;
            int old = deepest.load();
            while (int(hi - lo) > old && !deepest.compare_exchange_weak(old, int(hi - lo))) {
            }
            const int x = tx0 + frags[lo].pixel % kTileSize, y = ty0 + frags[lo].pixel / kTileSize;
            const std::size_t p = std::size_t(y) * W + x;
            for (std::size_t i = lo; i < hi; ++i)
              if (frags[i].centre) {
                winner[p] = frags[i].tri;
                depth[p] = frags[i].depth;
                break;
              }
            // Front-to-back compositing per subsample: C += T a c, T *= 1 - a.
            double rgb[3] = {0, 0, 0}, transmitted = 0;
            for (int q = 0; q < kSamples; ++q) {
              double T = 1.0;
              for (std::size_t i = lo; i < hi && T > 1e-6; ++i) {
                if (!(frags[i].mask >> q & 1)) continue;
                const double a = frags[i].rgba[3];
                for (int ch = 0; ch < 3; ++ch) rgb[ch] += T * a * frags[i].rgba[ch];
                T *= 1.0 - a;
              }
              transmitted += T;
            }
            const double alpha = 1.0 - transmitted / kSamples;
            float* o = &out.rgba[4 * p];
            for (int ch = 0; ch < 3; ++ch) o[ch] = alpha > 0 ? float(rgb[ch] / kSamples / alpha) : 0.0f;
            o[3] = float(alpha);
            lo = hi;
          }
        }
      });
  out.buffers = resolve(tris, setups, winner, depth, options, stats);
  out.fragments = n_fragments.load();
  out.max_fragments = deepest.load();
  return out;
}

}  // namespace shapekit::render
