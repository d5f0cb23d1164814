// Surface voxelization by the separating-axis triangle/box test (no OpenVDB: plain arrays).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/volume.hpp"

namespace shapekit {

namespace {

struct Vec {
  double x, y, z;
  double operator[](int a) const { return a == 0 ? x : a == 1 ? y : z; }
};
Vec operator-(const Vec& a, const Vec& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec cross(const Vec& a, const Vec& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(const Vec& a, const Vec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Whether triangle (v0, v1, v2), given relative to a box's centre, meets the closed box of
// half side 1/2: no separating axis among the box's three, the triangle's normal n and the
// nine cross products of a box axis with a triangle edge.
bool triangle_meets_box(const Vec& v0, const Vec& v1, const Vec& v2, const Vec& n) {
  constexpr double h = 0.5;
  for (int a = 0; a < 3; ++a)
    if (std::min({v0[a], v1[a], v2[a]}) > h || std::max({v0[a], v1[a], v2[a]}) < -h) return false;
  if (std::abs(dot(n, v0)) > h * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z))) return false;
  const Vec edges[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Vec box_axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const Vec& f : edges)
    for (const Vec& e : box_axes) {
      const Vec axis = cross(e, f);
      const double p0 = dot(axis, v0), p1 = dot(axis, v1), p2 = dot(axis, v2);
      const double r = h * (std::abs(axis.x) + std::abs(axis.y) + std::abs(axis.z));
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  return true;
}

// First and last voxel index whose closed cell [i - 1/2, i + 1/2] meets [lo, hi].
std::int64_t first_voxel(double lo) { return std::int64_t(std::ceil(lo - 0.5)); }
std::int64_t last_voxel(double hi) { return std::int64_t(std::floor(hi + 0.5)); }

// Calls mark(i, j, k) for every voxel the triangle (index space) meets. The candidates: over
// the voxel columns of the triangle's box along its dominant normal axis w, the voxels the
// plane can reach within the column's footprint, each then tested exactly. A degenerate
// triangle (a segment or a point) takes the columns along its box's shortest side.
template <class Mark>
void voxelize_triangle(const Vec& a, const Vec& b, const Vec& c, Mark&& mark) {
  const Vec n = cross(b - a, c - a);
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = std::min({a[k], b[k], c[k]}), hi[k] = std::max({a[k], b[k], c[k]});
  const double an[3] = {std::abs(n.x), std::abs(n.y), std::abs(n.z)};
  int w = an[0] >= an[1] && an[0] >= an[2] ? 0 : an[1] >= an[2] ? 1 : 2;
  const bool flat = !(an[w] > 0);
  if (flat) {
    w = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] < hi[w] - lo[w]) w = k;
  }
  const int u = (w + 1) % 3, v = (w + 2) % 3;
  const double spread = flat ? 0.0 : 0.5 * (an[u] + an[v]) / an[w];
  std::int64_t idx[3];
  for (idx[u] = first_voxel(lo[u]); idx[u] <= last_voxel(hi[u]); ++idx[u])
    for (idx[v] = first_voxel(lo[v]); idx[v] <= last_voxel(hi[v]); ++idx[v]) {
      double w_lo = lo[w], w_hi = hi[w];
      if (!flat) {
        const double centre = a[w] - (n[u] * (double(idx[u]) - a[u]) + n[v] * (double(idx[v]) - a[v])) / n[w];
        w_lo = std::max(w_lo, centre - spread);
        w_hi = std::min(w_hi, centre + spread);
      }
      for (idx[w] = first_voxel(w_lo); idx[w] <= last_voxel(w_hi); ++idx[w]) {
        const Vec centre{double(idx[0]), double(idx[1]), double(idx[2])};
        if (triangle_meets_box(a - centre, b - centre, c - centre, n)) mark(idx[0], idx[1], idx[2]);
      }
    }
}

constexpr int kKeyBits = 21;
constexpr double kIndexLimit = 1073741824.0;  // 2^30
// Past this many voxels in the mesh's box the voxels are collected as sorted keys, below it in a
// bitmap of the box (at most 32 MiB).
constexpr double kBitmapLimit = double(std::uint64_t(1) << 28);

}  // namespace

std::vector<std::int32_t> surface_voxels(const double* points, std::size_t n_vertices, FaceListView faces,
                                         double voxel_size, const std::array<double, 3>& origin) {
  if (!std::isfinite(voxel_size) || voxel_size <= 0)
    throw InvalidInput("voxel_size must be finite and > 0, got " + std::to_string(voxel_size));
  for (double o : origin)
    if (!std::isfinite(o)) throw InvalidInput("the origin must be finite");
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  if (faces.n_faces == 0 || n_vertices == 0) return {};
  const double scale = 1.0 / voxel_size;
  auto at = [&](Index i) {
    const double* p = points + 3 * std::size_t(i);
    return Vec{(p[0] - origin[0]) * scale, (p[1] - origin[1]) * scale, (p[2] - origin[2]) * scale};
  };
  // The index box of the used vertices.
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t f = 0; f < faces.n_faces; ++f)
    for (Index q = faces.offsets[f]; q < faces.offsets[f + 1]; ++q) {
      const Vec p = at(faces.indices[q]);
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
  std::array<std::int64_t, 3> first{}, dims{};
  double box_voxels = 1;
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(lo[k]) < kIndexLimit && std::abs(hi[k]) < kIndexLimit))
      throw InvalidInput("surface voxels: a vertex lies beyond voxel index +-2^30 at voxel_size " +
                         std::to_string(voxel_size) + "; use a larger voxel size or an origin nearer the mesh");
    first[k] = first_voxel(lo[k]);
    dims[k] = last_voxel(hi[k]) - first[k] + 1;
    if (dims[k] > (std::int64_t(1) << kKeyBits))
      throw InvalidInput("surface voxels: the mesh spans " + std::to_string(dims[k]) + " voxels along axis " +
                         std::to_string(k) + ", more than 2^21; use a larger voxel size");
    box_voxels *= double(dims[k]);
  }
  auto for_triangles = [&](auto&& mark) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.n_faces, 2048), [&](const auto& r) {
      interruption_point();
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const Index* c = faces.indices + faces.offsets[f];
        const Vec a = at(c[0]);
        for (Index i = 1; i + 1 < faces.size(f); ++i) voxelize_triangle(a, at(c[i]), at(c[i + 1]), mark);
      }
    });
  };
  const std::uint64_t ny = std::uint64_t(dims[1]), nz = std::uint64_t(dims[2]);
  std::vector<std::int32_t> out;
  auto emit = [&](std::size_t slot, std::uint64_t i, std::uint64_t j, std::uint64_t k) {
    out[3 * slot] = std::int32_t(std::int64_t(i) + first[0]);
    out[3 * slot + 1] = std::int32_t(std::int64_t(j) + first[1]);
    out[3 * slot + 2] = std::int32_t(std::int64_t(k) + first[2]);
  };
  if (box_voxels <= kBitmapLimit) {
    const std::size_t n_bits = std::size_t(box_voxels), n_words = (n_bits + 63) / 64;
    std::unique_ptr<std::atomic<std::uint64_t>[]> bits(new std::atomic<std::uint64_t>[n_words]);
    tbb::parallel_for(std::size_t(0), n_words, [&](std::size_t w) { bits[w].store(0, std::memory_order_relaxed); });
    for_triangles([&](std::int64_t i, std::int64_t j, std::int64_t k) {
      const std::uint64_t bit =
          (std::uint64_t(i - first[0]) * ny + std::uint64_t(j - first[1])) * nz + std::uint64_t(k - first[2]);
      const std::uint64_t m = std::uint64_t(1) << (bit & 63);
      std::atomic<std::uint64_t>& word = bits[bit >> 6];
      if (!(word.load(std::memory_order_relaxed) & m)) word.fetch_or(m, std::memory_order_relaxed);
    });
    constexpr std::size_t kChunk = 4096;
    const std::size_t n_chunks = (n_words + kChunk - 1) / kChunk;
    std::vector<std::size_t> start(n_chunks + 1, 0);
    tbb::parallel_for(std::size_t(0), n_chunks, [&](std::size_t c) {
      std::size_t count = 0;
      for (std::size_t w = c * kChunk; w < std::min(n_words, (c + 1) * kChunk); ++w)
        count += std::size_t(__builtin_popcountll(bits[w].load(std::memory_order_relaxed)));
      start[c + 1] = count;
    });
    for (std::size_t c = 0; c < n_chunks; ++c) start[c + 1] += start[c];
    out.resize(3 * start.back());
    tbb::parallel_for(std::size_t(0), n_chunks, [&](std::size_t c) {
      std::size_t slot = start[c];
      for (std::size_t w = c * kChunk; w < std::min(n_words, (c + 1) * kChunk); ++w)
        for (std::uint64_t word = bits[w].load(std::memory_order_relaxed); word; word &= word - 1) {
          const std::uint64_t bit = 64 * std::uint64_t(w) + std::uint64_t(__builtin_ctzll(word));
          emit(slot++, bit / (ny * nz), bit / nz % ny, bit % nz);
        }
    });
    return out;
  }
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> local;
  for_triangles([&](std::int64_t i, std::int64_t j, std::int64_t k) {
    local.local().push_back(std::uint64_t(i - first[0]) << (2 * kKeyBits) | std::uint64_t(j - first[1]) << kKeyBits |
                            std::uint64_t(k - first[2]));
  });
  std::vector<std::uint64_t> keys;
  for (auto& l : local) keys.insert(keys.end(), l.begin(), l.end());
  tbb::parallel_sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  out.resize(3 * keys.size());
  constexpr std::uint64_t kMask = (std::uint64_t(1) << kKeyBits) - 1;
  tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t s) {
    emit(s, keys[s] >> (2 * kKeyBits), keys[s] >> kKeyBits & kMask, keys[s] & kMask);
  });
  return out;
}

}  // namespace shapekit
