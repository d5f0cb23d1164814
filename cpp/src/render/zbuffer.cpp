// The z-buffer rasterizer (see render.hpp for the pipeline and its conventions).
#include "shapekit/render.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "render/screen_setup.hpp"
#include "shapekit/error.hpp"

namespace shapekit::render {

namespace {

using namespace detail;

constexpr double kMaxScreen = double(1 << 20);  // pixels; snapped products stay below 2^58
constexpr std::size_t kChunk = 2048;            // triangles per clipping task

void check_size(const RasterOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width > kMaxImageSize || o.height > kMaxImageSize)
    throw InvalidInput("image size must be between 1 x 1 and " + std::to_string(kMaxImageSize) + " x " +
                       std::to_string(kMaxImageSize) + " pixels, got " + std::to_string(o.width) + " x " +
                       std::to_string(o.height));
}

// Signed distance of a clip-space point to clip plane `plane` (inside when >= 0).
inline double plane_distance(const double* v, int plane) {
  switch (plane) {
    case 0: return v[2] + v[3];                // near: z >= -w
    case 1: return kGuardBand * v[3] - v[0];   // guard band: x <= G w
    case 2: return kGuardBand * v[3] + v[0];   // x >= -G w
    case 3: return kGuardBand * v[3] - v[1];   // y <= G w
    default: return kGuardBand * v[3] + v[1];  // y >= -G w
  }
}
constexpr int kPlanes = 5;

inline bool lex_less(const double* a, const double* b) {
  for (int i = 0; i < 4; ++i)
    if (a[i] != b[i]) return a[i] < b[i];
  return false;
}

// Sutherland-Hodgman against one plane; vertices have `stride` doubles (x, y, z, w, attributes...).
void clip_polygon(const std::vector<double>& in, std::vector<double>& out, std::size_t stride, int plane) {
  out.clear();
  const std::size_t n = in.size() / stride;
  for (std::size_t i = 0; i < n; ++i) {
    const double* cur = &in[i * stride];
    const double* nxt = &in[((i + 1) % n) * stride];
    const double dc = plane_distance(cur, plane), dn = plane_distance(nxt, plane);
    if (dc >= 0) out.insert(out.end(), cur, cur + stride);
    if ((dc >= 0) != (dn >= 0)) {
      // Intersect from the lexicographically smaller endpoint: shared edges clip identically.
      const bool swap = lex_less(nxt, cur);
      const double* a = swap ? nxt : cur;
      const double* b = swap ? cur : nxt;
      const double da = swap ? dn : dc, db = swap ? dc : dn;
      const double t = da / (da - db);
      for (std::size_t k = 0; k < stride; ++k) out.push_back(a[k] + t * (b[k] - a[k]));
    }
  }
}

// Appends one screen-space triangle built from three clip-space vertices (stride doubles each).
bool emit_triangle(const double* v0, const double* v1, const double* v2, std::size_t n_attr, Index face, double half_w,
                   double half_h, ScreenTriangles& out) {
  const double* v[3] = {v0, v1, v2};
  double corner[12];
  for (int c = 0; c < 3; ++c) {
    const double w = v[c][3];
    if (!(w > 0)) return false;
    const double iw = 1.0 / w;
    corner[4 * c + 0] = (v[c][0] * iw + 1.0) * half_w;
    corner[4 * c + 1] = (1.0 - v[c][1] * iw) * half_h;
    corner[4 * c + 2] = v[c][2] * iw;
    corner[4 * c + 3] = iw;
  }
  out.corners.insert(out.corners.end(), corner, corner + 12);
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < n_attr; ++k) out.attributes.push_back(static_cast<float>(v[c][4 + k]));
  out.face_id.push_back(face);
  return true;
}

// The set-up's winding test on snapped corners (x, y first of 4 doubles each): a back face
// has positive area in y-down pixels. Degenerate triangles are left to the set-up.
bool back_facing(const double* p0, const double* p1, const double* p2) {
  const std::int64_t x0 = snap(p0[0]), y0 = snap(p0[1]), x1 = snap(p1[0]), y1 = snap(p1[1]);
  const std::int64_t x2 = snap(p2[0]), y2 = snap(p2[1]);
  return (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0) > 0;
}

}  // namespace

namespace {
// clip_to_screen into `all`, whose memory (like the per-vertex scratch) is reused across frames.
void clip_into(const double* clip, std::size_t n_vertices, const Index* triangles, std::size_t n_triangles,
               const Index* face_id, const float* attributes, std::size_t n_attributes, int width, int height,
               RasterStats* stats, bool cull_backfaces, ScreenTriangles& all) {
  RasterOptions o;
  o.width = width;
  o.height = height;
  check_size(o);
  for (std::size_t i = 0; i < n_vertices * 4; ++i)
    if (!std::isfinite(clip[i])) throw InvalidInput("clip-space vertex " + std::to_string(i / 4) + " is not finite");
  for (std::size_t i = 0; i < n_triangles * 3; ++i)
    if (triangles[i] < 0 || static_cast<std::size_t>(triangles[i]) >= n_vertices)
      throw InvalidInput("triangle " + std::to_string(i / 3) + " has vertex index " + std::to_string(triangles[i]) +
                         " out of range (" + std::to_string(n_vertices) + " vertices)");
  if (attributes)
    for (std::size_t i = 0; i < n_vertices * n_attributes; ++i)
      if (!std::isfinite(attributes[i]))
        throw InvalidInput("attribute of vertex " + std::to_string(i / n_attributes) + " is not finite");

  const double half_w = 0.5 * width, half_h = 0.5 * height;
  const std::size_t stride = 4 + n_attributes;

  // Each vertex is projected once, with an outcode of the clip planes it lies outside of
  // (bit 5: w <= 0). Triangles with all outcodes 0 take the projected corners directly.
  constexpr std::uint8_t kNotPositiveW = 1 << kPlanes;
  // The calling thread's scratch, bound to references here: a thread_local named inside the
  // parallel lambdas would be each worker thread's own.
  thread_local std::vector<double> projected_scratch;
  thread_local std::vector<std::uint8_t> outcode_scratch, emitted_scratch;
  std::vector<double>& projected = projected_scratch;
  std::vector<std::uint8_t>& outcode = outcode_scratch;
  std::vector<std::uint8_t>& emitted = emitted_scratch;
  projected.resize(4 * n_vertices);
  outcode.resize(n_vertices);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_vertices, 8192),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t v = r.begin(); v != r.end(); ++v) {
                        const double* c = clip + 4 * v;
                        std::uint8_t code = c[3] > 0 ? 0 : kNotPositiveW;
                        for (int p = 0; p < kPlanes; ++p) code |= std::uint8_t(plane_distance(c, p) < 0) << p;
                        outcode[v] = code;
                        if (code) continue;
                        const double iw = 1.0 / c[3];
                        projected[4 * v + 0] = (c[0] * iw + 1.0) * half_w;
                        projected[4 * v + 1] = (1.0 - c[1] * iw) * half_h;
                        projected[4 * v + 2] = c[2] * iw;
                        projected[4 * v + 3] = iw;
                      }
                    });

  // Pass 1: classify; triangles crossing a plane are clipped into per-chunk piece lists.
  constexpr std::uint8_t kInside = 0xFF;
  const std::size_t n_chunks = (n_triangles + kChunk - 1) / kChunk;
  std::vector<ScreenTriangles> parts(n_chunks);
  emitted.resize(n_triangles);  // kInside, or the number of clipped pieces
  std::vector<std::size_t> chunk_count(n_chunks, 0);
  std::vector<std::array<std::int64_t, 3>> part_stats(n_chunks, {0, 0, 0});  // clipped away, pieces, culled
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_chunks), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<double> poly, tmp;
    for (std::size_t chunk = r.begin(); chunk != r.end(); ++chunk) {
      ScreenTriangles& out = parts[chunk];
      out.n_attributes = n_attributes;
      const std::size_t begin = chunk * kChunk, end = std::min(n_triangles, begin + kChunk);
      std::size_t count = 0;
      for (std::size_t t = begin; t < end; ++t) {
        const Index* tri = triangles + 3 * t;
        const std::uint8_t a = outcode[tri[0]], b = outcode[tri[1]], c = outcode[tri[2]];
        emitted[t] = 0;
        if ((a & b & c) & ~kNotPositiveW) {  // all three outside one plane
          ++part_stats[chunk][0];
          continue;
        }
        if (!(a | b | c)) {
          if (cull_backfaces && back_facing(&projected[4 * std::size_t(tri[0])], &projected[4 * std::size_t(tri[1])],
                                            &projected[4 * std::size_t(tri[2])])) {
            ++part_stats[chunk][2];
            continue;
          }
          emitted[t] = kInside;
          ++count;
          continue;
        }
        const Index face = face_id ? face_id[t] : static_cast<Index>(t);
        poly.resize(0);
        for (int k = 0; k < 3; ++k) {
          const std::size_t v = static_cast<std::size_t>(tri[k]);
          poly.insert(poly.end(), clip + 4 * v, clip + 4 * v + 4);
          for (std::size_t j = 0; j < n_attributes; ++j) poly.push_back(attributes[v * n_attributes + j]);
        }
        for (int p = 0; p < kPlanes && !poly.empty(); ++p) {
          clip_polygon(poly, tmp, stride, p);
          poly.swap(tmp);
        }
        const std::size_t n = poly.size() / stride;
        std::uint8_t pieces = 0;
        for (std::size_t i = 1; i + 1 < n; ++i)
          pieces += emit_triangle(&poly[0], &poly[i * stride], &poly[(i + 1) * stride], n_attributes, face, half_w,
                                  half_h, out);
        if (!pieces) ++part_stats[chunk][0];
        part_stats[chunk][1] += pieces;
        emitted[t] = pieces;
        count += pieces;
      }
      chunk_count[chunk] = count;
    }
  });

  // Pass 2: every chunk writes its triangles, in input order, at its own offset.
  all.n_attributes = n_attributes;
  std::vector<std::size_t> start(n_chunks + 1, 0);
  for (std::size_t c = 0; c < n_chunks; ++c) {
    start[c + 1] = start[c] + chunk_count[c];
    if (stats) {
      stats->clipped_away += part_stats[c][0];
      stats->clipped_pieces += part_stats[c][1];
      stats->culled += part_stats[c][2];
    }
  }
  const std::size_t total = start[n_chunks];
  const std::size_t k = n_attributes;
  all.corners.resize(total * 12);
  all.attributes.resize(total * 3 * k);
  all.face_id.resize(total);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_chunks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t chunk = r.begin(); chunk != r.end(); ++chunk) {
      const ScreenTriangles& part = parts[chunk];
      std::size_t o = start[chunk], piece = 0;
      const std::size_t begin = chunk * kChunk, end = std::min(n_triangles, begin + kChunk);
      for (std::size_t t = begin; t < end; ++t) {
        if (emitted[t] == kInside) {
          const Index* tri = triangles + 3 * t;
          for (int c = 0; c < 3; ++c) {
            std::copy_n(&projected[4 * std::size_t(tri[c])], 4, &all.corners[12 * o + 4 * c]);
            if (k) std::copy_n(attributes + std::size_t(tri[c]) * k, k, &all.attributes[(3 * o + c) * k]);
          }
          all.face_id[o++] = face_id ? face_id[t] : static_cast<Index>(t);
          continue;
        }
        for (std::uint8_t i = 0; i < emitted[t]; ++i, ++piece, ++o) {
          std::copy_n(&part.corners[12 * piece], 12, &all.corners[12 * o]);
          std::copy_n(&part.attributes[3 * k * piece], 3 * k, &all.attributes[3 * k * o]);
          all.face_id[o] = part.face_id[piece];
        }
      }
    }
  });
  if (stats) stats->input_triangles += static_cast<std::int64_t>(n_triangles);
}
}  // namespace

ScreenTriangles clip_to_screen(const double* clip, std::size_t n_vertices, const Index* triangles,
                               std::size_t n_triangles, const Index* face_id, const float* attributes,
                               std::size_t n_attributes, int width, int height, RasterStats* stats,
                               bool cull_backfaces) {
  ScreenTriangles all;
  clip_into(clip, n_vertices, triangles, n_triangles, face_id, attributes, n_attributes, width, height, stats,
            cull_backfaces, all);
  return all;
}

namespace detail {

void validate_screen(const ScreenTriangles& tris, const RasterOptions& options) {
  check_size(options);
  const std::size_t n = tris.size(), k = tris.n_attributes;
  if (tris.corners.size() != n * 12 || tris.attributes.size() != n * 3 * k)
    throw InvalidInput("screen triangles: corner or attribute array size does not match the triangle count");
  if (n >= std::numeric_limits<std::uint32_t>::max()) throw InvalidInput("too many triangles");
  for (std::size_t i = 0; i < n * 12; ++i) {
    const double v = tris.corners[i];
    if (!std::isfinite(v) || ((i % 4) < 2 && std::abs(v) > kMaxScreen))
      throw InvalidInput("screen triangle " + std::to_string(i / 12) + " has a non-finite or out-of-range coordinate " +
                         std::to_string(v) + " (|x|, |y| must be <= 2^20 pixels)");
  }
}

Keep setup_triangle(const double* c, std::uint32_t t, int W, int H, bool cull_backfaces, Setup& s) {
  for (int i = 0; i < 3; ++i) {
    s.X[i] = static_cast<std::int32_t>(snap(c[4 * i]));
    s.Y[i] = static_cast<std::int32_t>(snap(c[4 * i + 1]));
  }
  using I64 = std::int64_t;
  const I64 area = (I64(s.X[1]) - s.X[0]) * (I64(s.Y[2]) - s.Y[0]) - (I64(s.Y[1]) - s.Y[0]) * (I64(s.X[2]) - s.X[0]);
  if (area == 0) return kDegenerate;
  // Positive area in y-down pixels = clockwise in NDC (y up): a back face.
  const bool back = area > 0;
  if (back && cull_backfaces) return kCulled;
  s.corner[0] = 0;
  s.corner[1] = 1;
  s.corner[2] = 2;
  if (!back) {  // make the winding positive in pixel space
    std::swap(s.X[1], s.X[2]);
    std::swap(s.Y[1], s.Y[2]);
    std::swap(s.corner[1], s.corner[2]);
  }
  for (int i = 0; i < 3; ++i) {
    s.fx[i] = c[4 * s.corner[i]];
    s.fy[i] = c[4 * s.corner[i] + 1];
  }
  double farea = (s.fx[1] - s.fx[0]) * (s.fy[2] - s.fy[0]) - (s.fy[1] - s.fy[0]) * (s.fx[2] - s.fx[0]);
  if (!(farea > 0)) {  // snapping flipped or collapsed a sliver: interpolate on the snapped corners
    for (int i = 0; i < 3; ++i) {
      s.fx[i] = double(s.X[i]) / double(kSub);
      s.fy[i] = double(s.Y[i]) / double(kSub);
    }
    farea = (s.fx[1] - s.fx[0]) * (s.fy[2] - s.fy[0]) - (s.fy[1] - s.fy[0]) * (s.fx[2] - s.fx[0]);
  }
  s.inv_farea = 1.0 / farea;
  const I64 minx = std::min({s.X[0], s.X[1], s.X[2]}), maxx = std::max({s.X[0], s.X[1], s.X[2]});
  const I64 miny = std::min({s.Y[0], s.Y[1], s.Y[2]}), maxy = std::max({s.Y[0], s.Y[1], s.Y[2]});
  // Pixel i is sampled at i * 256 + 128: first i with sample >= min, last with sample <= max.
  const I64 ix0 = std::max<I64>(0, floor_div(minx - kHalf + kSub - 1, kSub));
  const I64 ix1 = std::min<I64>(W - 1, floor_div(maxx - kHalf, kSub));
  const I64 iy0 = std::max<I64>(0, floor_div(miny - kHalf + kSub - 1, kSub));
  const I64 iy1 = std::min<I64>(H - 1, floor_div(maxy - kHalf, kSub));
  if (ix0 > ix1 || iy0 > iy1) return kOffScreen;  // off screen or between samples
  s.x0 = int(ix0), s.x1 = int(ix1), s.y0 = int(iy0), s.y1 = int(iy1);
  s.tri = t;
  return kKept;
}

const Setup* setup_all(const ScreenTriangles& tris, const RasterOptions& options, std::vector<std::uint8_t>& keep,
                       RasterStats& stats) {
  const std::size_t n = tris.size();
  thread_local std::vector<Setup> scratch;
  if (scratch.size() < n) scratch.resize(n);  // grows only: the next frame reuses the pages
  Setup* setups = scratch.data();
  keep.assign(n, kOffScreen);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t)
      keep[t] = setup_triangle(&tris.corners[12 * t], static_cast<std::uint32_t>(t), options.width, options.height,
                               options.cull_backfaces, setups[t]);
  });
  for (std::size_t t = 0; t < n; ++t) {
    stats.degenerate += keep[t] == kDegenerate;
    stats.culled += keep[t] == kCulled;
    stats.rasterized += keep[t] == kKept;
  }
  return setups;
}

void interpolate_attributes(const ScreenTriangles& tris, const Setup& s, int x, int y, float* out) {
  const std::size_t k = tris.n_attributes;
  double b[3];
  barycentrics(s, x + 0.5, y + 0.5, b);
  const double* c = &tris.corners[12 * std::size_t(s.tri)];
  const double q0 = b[0] * c[4 * s.corner[0] + 3], q1 = b[1] * c[4 * s.corner[1] + 3],
               q2 = b[2] * c[4 * s.corner[2] + 3];
  const double inv_q = 1.0 / (q0 + q1 + q2);
  const float* attr = &tris.attributes[std::size_t(s.tri) * 3 * k];
  const float* a0 = attr + s.corner[0] * k;
  const float* a1 = attr + s.corner[1] * k;
  const float* a2 = attr + s.corner[2] * k;
  for (std::size_t j = 0; j < k; ++j) out[j] = static_cast<float>((q0 * a0[j] + q1 * a1[j] + q2 * a2[j]) * inv_q);
}

RasterResult resolve(const ScreenTriangles& tris, const Setup* setups, const std::vector<std::uint32_t>& winner,
                     const std::vector<double>& depth, const RasterOptions& options, const RasterStats& stats) {
  const int W = options.width, H = options.height;
  const std::size_t k = tris.n_attributes, n_pixels = std::size_t(W) * H;
  RasterResult result;
  result.stats = stats;
  result.depth.resize(n_pixels);
  result.face.resize(n_pixels);
  result.attributes.assign(n_pixels * k, 0.0f);
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 8), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t p = std::size_t(y) * W + x;
        const std::uint32_t t = winner[p];
        result.depth[p] = t == kNone ? std::numeric_limits<float>::infinity() : static_cast<float>(depth[p]);
        result.face[p] = t == kNone ? -1 : tris.face_id[t];
        if (t != kNone && k) interpolate_attributes(tris, setups[t], x, y, &result.attributes[p * k]);
      }
  });
  return result;
}

TileBins bin_to_tiles(const Setup* setups, const std::vector<std::uint8_t>& keep, int W, int H, int margin) {
  // Counting sort in parallel: triangle chunks count their tiles, an exclusive scan over
  // (tile, chunk) gives every chunk its slots, and the chunks fill them. Each bin keeps the
  // input order (painting and the z-buffer's tie rule depend on it).
  TileBins out;
  out.tiles_x = (W + kTileSize - 1) / kTileSize;
  out.tiles_y = (H + kTileSize - 1) / kTileSize;
  const int TW = out.tiles_x;
  const std::size_t n = keep.size(), n_tiles = std::size_t(TW) * out.tiles_y;
  const std::size_t max_chunks = std::max<std::size_t>(1, (std::size_t{1} << 22) / n_tiles);  // bounds the counters
  const std::size_t n_chunks = std::max<std::size_t>(1, std::min(max_chunks, (n + 16383) / 16384));
  const std::size_t per_chunk = (n + n_chunks - 1) / n_chunks;
  std::vector<std::int64_t> count(n_chunks * n_tiles, 0);  // [chunk][tile]
  auto for_tiles = [&](std::size_t t, auto&& f) {
    const Setup& s = setups[t];
    const int x0 = std::max(0, s.x0 - margin), x1 = std::min(W - 1, s.x1 + margin);
    const int y0 = std::max(0, s.y0 - margin), y1 = std::min(H - 1, s.y1 + margin);
    for (int ty = y0 / kTileSize; ty <= y1 / kTileSize; ++ty)
      for (int tx = x0 / kTileSize; tx <= x1 / kTileSize; ++tx) f(std::size_t(ty) * TW + tx);
  };
  tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t c) {
    std::int64_t* mine = &count[c * n_tiles];
    for (std::size_t t = c * per_chunk; t < std::min(n, (c + 1) * per_chunk); ++t)
      if (keep[t] == kKept) for_tiles(t, [&](std::size_t tile) { ++mine[tile]; });
  });
  out.start.assign(n_tiles + 1, 0);
  std::int64_t total = 0;
  for (std::size_t tile = 0; tile < n_tiles; ++tile) {
    out.start[tile] = total;
    for (std::size_t c = 0; c < n_chunks; ++c) {
      const std::int64_t k = count[c * n_tiles + tile];
      count[c * n_tiles + tile] = total;  // becomes this chunk's first slot in the tile
      total += k;
    }
  }
  out.start[n_tiles] = total;
  out.triangles.resize(static_cast<std::size_t>(total));
  tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t c) {
    std::int64_t* slot = &count[c * n_tiles];
    for (std::size_t t = c * per_chunk; t < std::min(n, (c + 1) * per_chunk); ++t)
      if (keep[t] == kKept)
        for_tiles(t, [&](std::size_t tile) { out.triangles[std::size_t(slot[tile]++)] = std::uint32_t(t); });
  });
  return out;
}

}  // namespace detail

namespace {
RasterResult rasterize_checked_screen(const ScreenTriangles& tris, const RasterOptions& options);
}

RasterResult rasterize_screen(const ScreenTriangles& tris, const RasterOptions& options) {
  validate_screen(tris, options);
  return rasterize_checked_screen(tris, options);
}

namespace {
// clip_to_screen's output needs no validation: finite and inside the guard band by construction.
RasterResult rasterize_checked_screen(const ScreenTriangles& tris, const RasterOptions& options) {
  const int W = options.width, H = options.height;
  const std::size_t k = tris.n_attributes;
  RasterResult result;
  std::vector<std::uint8_t> keep;
  const Setup* const setups = setup_all(tris, options, keep, result.stats);

  const TileBins tiles = bin_to_tiles(setups, keep, W, H);
  const int TW = tiles.tiles_x, TH = tiles.tiles_y;
  const std::vector<std::int64_t>& bin_start = tiles.start;
  const std::vector<std::uint32_t>& bins = tiles.triangles;

  // ---- rasterization, one task per tile
  const std::size_t n_pixels = std::size_t(W) * H;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  result.depth.resize(n_pixels);
  result.face.resize(n_pixels);
  result.attributes.assign(n_pixels * k, 0.0f);
  if (options.count_coverage) result.coverage.assign(n_pixels, 0);

  tbb::parallel_for(tbb::blocked_range<int>(0, TW * TH, 1), [&](const tbb::blocked_range<int>& r) {
    // The tile's depth (double) and winning triangle stay local, in cache.
    double depth[kTileSize * kTileSize];
    std::uint32_t winner[kTileSize * kTileSize];
    for (int tile = r.begin(); tile != r.end(); ++tile) {
      const int tx0 = (tile % TW) * kTileSize, ty0 = (tile / TW) * kTileSize;
      const int tx1 = std::min(W - 1, tx0 + kTileSize - 1), ty1 = std::min(H - 1, ty0 + kTileSize - 1);
      std::fill(depth, depth + kTileSize * kTileSize, kInf);
      std::fill(winner, winner + kTileSize * kTileSize, kNone);
      for (std::int64_t b = bin_start[tile]; b < bin_start[tile + 1]; ++b) {
        const Setup& s = setups[bins[static_cast<std::size_t>(b)]];
        const int x0 = std::max(s.x0, tx0), x1 = std::min(s.x1, tx1);
        const int y0 = std::max(s.y0, ty0), y1 = std::min(s.y1, ty1);
        if (x0 > x1 || y0 > y1) continue;
        const double* c = &tris.corners[12 * std::size_t(s.tri)];
        const double z[3] = {c[4 * s.corner[0] + 2], c[4 * s.corner[1] + 2], c[4 * s.corner[2] + 2]};
        // Edge e is opposite corner e: e0 = (1 -> 2), e1 = (2 -> 0), e2 = (0 -> 1).
        std::int64_t row[3], dx[3], dy[3], bias[3];
        const std::int64_t px = std::int64_t(x0) * kSub + kHalf, py = std::int64_t(y0) * kSub + kHalf;
        for (int e = 0; e < 3; ++e) {
          const int a = (e + 1) % 3, bb = (e + 2) % 3;
          const std::int64_t ex = std::int64_t(s.X[bb]) - s.X[a], ey = std::int64_t(s.Y[bb]) - s.Y[a];
          row[e] = ex * (py - s.Y[a]) - ey * (px - s.X[a]);
          dx[e] = -ey * kSub;
          dy[e] = ex * kSub;
          const bool top_left = ey < 0 || (ey == 0 && ex > 0);
          bias[e] = top_left ? 0 : -1;
        }
        for (int y = y0; y <= y1; ++y) {
          std::int64_t e0 = row[0], e1 = row[1], e2 = row[2];
          for (int x = x0; x <= x1; ++x) {
            if (((e0 + bias[0]) | (e1 + bias[1]) | (e2 + bias[2])) >= 0) {
              const std::size_t p = std::size_t(y - ty0) * kTileSize + (x - tx0);
              if (options.count_coverage) ++result.coverage[std::size_t(y) * W + x];
              // Barycentrics of the pixel centre from the unsnapped corners (edge e opposite corner e).
              const double cx = x + 0.5, cy = y + 0.5;
              const double b0 =
                  ((s.fx[2] - s.fx[1]) * (cy - s.fy[1]) - (s.fy[2] - s.fy[1]) * (cx - s.fx[1])) * s.inv_farea;
              const double b1 =
                  ((s.fx[0] - s.fx[2]) * (cy - s.fy[2]) - (s.fy[0] - s.fy[2]) * (cx - s.fx[2])) * s.inv_farea;
              const double b2 =
                  ((s.fx[1] - s.fx[0]) * (cy - s.fy[0]) - (s.fy[1] - s.fy[0]) * (cx - s.fx[0])) * s.inv_farea;
              const double zz = b0 * z[0] + b1 * z[1] + b2 * z[2];
              if (zz <= 1.0 && (!options.depth_test || zz < depth[p])) {
                depth[p] = zz;
                winner[p] = s.tri;
              }
            }
            e0 += dx[0], e1 += dx[1], e2 += dx[2];
          }
          row[0] += dy[0], row[1] += dy[1], row[2] += dy[2];
        }
      }
      // Deferred resolve: face ids and attributes once per pixel, from the winning triangle.
      for (int y = ty0; y <= ty1; ++y)
        for (int x = tx0; x <= tx1; ++x) {
          const std::size_t local = std::size_t(y - ty0) * kTileSize + (x - tx0);
          const std::size_t p = std::size_t(y) * W + x;
          const std::uint32_t t = winner[local];
          result.depth[p] = static_cast<float>(depth[local]);
          if (t == kNone) {
            result.face[p] = -1;
            continue;
          }
          result.face[p] = tris.face_id[t];
          if (k) interpolate_attributes(tris, setups[t], x, y, &result.attributes[p * k]);
        }
    }
  });

  return result;
}

}  // namespace

RasterResult rasterize_clip(const double* clip, std::size_t n_vertices, const Index* triangles, std::size_t n_triangles,
                            const Index* face_id, const float* attributes, std::size_t n_attributes,
                            const RasterOptions& options) {
  check_size(options);
  RasterStats stats;
  thread_local ScreenTriangles screen;  // reused frame to frame (see setup_all)
  clip_into(clip, n_vertices, triangles, n_triangles, face_id, attributes, n_attributes, options.width, options.height,
            &stats, options.cull_backfaces, screen);
  RasterResult result = rasterize_checked_screen(screen, options);
  result.stats.culled += stats.culled;
  result.stats.input_triangles = stats.input_triangles;
  result.stats.clipped_away = stats.clipped_away;
  result.stats.clipped_pieces = stats.clipped_pieces;
  return result;
}

}  // namespace shapekit::render
