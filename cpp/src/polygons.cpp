// Polygon predicates and geometric manifold checks (see polygons.hpp).
#include "shapekit/polygons.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "shapekit/error.hpp"

namespace shapekit::polygons {

namespace {

using Vec3 = std::array<double, 3>;

Vec3 sub(const double* a, const double* b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

void check_points(const double* p, std::size_t n, int dim) {
  for (std::size_t i = 0; i < n * dim; ++i)
    if (!std::isfinite(p[i])) throw InvalidInput("point " + std::to_string(i / dim) + " is not finite");
}

void check_tolerance(double tolerance) {
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw InvalidInput("the tolerance must be finite and >= 0, got " + std::to_string(tolerance));
}

// Orientation of c relative to a -> b: +1 left, -1 right, 0 on the line (exact for the sign of
// the double product; the inputs are the caller's coordinates).
int orient(const double* a, const double* b, const double* c) {
  const double d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  return (d > 0) - (d < 0);
}

bool on_segment(const double* a, const double* b, const double* c) {  // c collinear with a, b
  return std::min(a[0], b[0]) <= c[0] && c[0] <= std::max(a[0], b[0]) && std::min(a[1], b[1]) <= c[1] &&
         c[1] <= std::max(a[1], b[1]);
}

// Whether the closed segments ab and cd share a point: a proper crossing, or an endpoint of
// one on the other.
bool segments_meet(const double* a, const double* b, const double* c, const double* d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) || (o3 == 0 && on_segment(c, d, a)) ||
         (o4 == 0 && on_segment(c, d, b));
}

// Cells of a uniform grid keyed by their integer coordinates.
struct Grid {
  double origin[3], cell;
  std::unordered_map<std::uint64_t, std::vector<Index>> cells;
  std::uint64_t key(long long i, long long j, long long k) const {
    return (static_cast<std::uint64_t>(i & 0x1fffff) << 42) | (static_cast<std::uint64_t>(j & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(k & 0x1fffff);
  }
  long long coord(double x, int axis) const { return static_cast<long long>(std::floor((x - origin[axis]) / cell)); }
};

// A cell of the items' mean size, but no smaller than 2^-20 of the box's extent (the keys hold
// 21 bits per axis).
double cell_size(const double* lo, const double* hi, double mean_size) {
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
  return std::max({mean_size, extent / (1 << 20), 1e-300});
}

// Rows sorted lexicographically, repeats removed, flattened row-major.
template <std::size_t K>
std::vector<Index> sorted_unique_rows(std::vector<std::array<Index, K>> rows) {
  std::sort(rows.begin(), rows.end());
  rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  std::vector<Index> out;
  out.reserve(K * rows.size());
  for (const auto& r : rows) out.insert(out.end(), r.begin(), r.end());
  return out;
}

}  // namespace

std::vector<Index> self_intersections(const double* xy, std::size_t n, std::size_t max_pairs) {
  if (n < 3) throw InvalidInput("a polygon needs at least 3 points, got " + std::to_string(n));
  check_points(xy, n, 2);
  // Sort the edges by their smallest x and sweep: only edges whose x ranges overlap are tested.
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto lo_x = [&](Index e) { return std::min(xy[2 * e], xy[2 * ((e + 1) % n)]); };
  auto hi_x = [&](Index e) { return std::max(xy[2 * e], xy[2 * ((e + 1) % n)]); };
  std::sort(order.begin(), order.end(),
            [&](Index a, Index b) { return lo_x(a) < lo_x(b) || (lo_x(a) == lo_x(b) && a < b); });
  std::vector<Index> pairs;
  for (std::size_t s = 0; s < n; ++s) {
    const Index e = order[s];
    const double* a = xy + 2 * e;
    const double* b = xy + 2 * ((e + 1) % n);
    for (std::size_t t = s + 1; t < n && lo_x(order[t]) <= hi_x(e); ++t) {
      const Index f = order[t];
      const double* c = xy + 2 * f;
      const double* d = xy + 2 * ((f + 1) % n);
      const Index i = std::min(e, f), j = std::max(e, f);
      const bool adjacent = j == i + 1 || (i == 0 && static_cast<std::size_t>(j) == n - 1);
      bool bad;
      if (adjacent) {
        // They share the point `shared`; they meet wrongly when one has no length or they fold
        // back along one line (the far ends on the same side of the shared point).
        const double* shared = (j == i + 1) ? xy + 2 * j : xy;
        const double* p = (j == i + 1) ? xy + 2 * i : xy + 2 * (n - 1);
        const double* q = (j == i + 1) ? xy + 2 * ((j + 1) % n) : xy + 2;
        const bool point_edge = (p[0] == shared[0] && p[1] == shared[1]) || (q[0] == shared[0] && q[1] == shared[1]);
        bad = point_edge || (orient(p, shared, q) == 0 &&
                             (q[0] - shared[0]) * (p[0] - shared[0]) + (q[1] - shared[1]) * (p[1] - shared[1]) > 0);
      } else {
        bad = segments_meet(a, b, c, d);
      }
      if (bad) {
        pairs.push_back(i);
        pairs.push_back(j);
        if (max_pairs && pairs.size() / 2 >= max_pairs) break;
      }
    }
    if (max_pairs && pairs.size() / 2 >= max_pairs) break;
  }
  std::vector<std::array<Index, 2>> rows(pairs.size() / 2);
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = {pairs[2 * k], pairs[2 * k + 1]};
  return sorted_unique_rows(std::move(rows));
}

std::vector<Index> t_vertices(const double* points, std::size_t n_points, const Index* edges, std::size_t n_edges,
                              double tolerance) {
  check_points(points, n_points, 3);
  check_tolerance(tolerance);
  for (std::size_t i = 0; i < 2 * n_edges; ++i)
    if (edges[i] < 0 || static_cast<std::size_t>(edges[i]) >= n_points)
      throw InvalidInput("edge " + std::to_string(i / 2) + " refers to vertex " + std::to_string(edges[i]) +
                         " but there are " + std::to_string(n_points) + " vertices");
  if (n_points == 0 || n_edges == 0) return {};
  double lo[3] = {points[0], points[1], points[2]}, hi[3] = {points[0], points[1], points[2]};
  for (std::size_t v = 0; v < n_points; ++v)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], points[3 * v + a]), hi[a] = std::max(hi[a], points[3 * v + a]);
  double mean = 0;
  for (std::size_t e = 0; e < n_edges; ++e)
    mean += std::sqrt(dot(sub(points + 3 * edges[2 * e], points + 3 * edges[2 * e + 1]),
                          sub(points + 3 * edges[2 * e], points + 3 * edges[2 * e + 1])));
  Grid grid{{lo[0], lo[1], lo[2]}, cell_size(lo, hi, std::max(mean / n_edges, 4 * tolerance)), {}};
  for (std::size_t v = 0; v < n_points; ++v) {
    const double* p = points + 3 * v;
    grid.cells[grid.key(grid.coord(p[0], 0), grid.coord(p[1], 1), grid.coord(p[2], 2))].push_back(
        static_cast<Index>(v));
  }
  tbb::enumerable_thread_specific<std::vector<std::array<Index, 3>>> found;
  tbb::parallel_for(std::size_t(0), n_edges, [&](std::size_t e) {
    const Index u = edges[2 * e], w = edges[2 * e + 1];
    const double* a = points + 3 * u;
    const double* b = points + 3 * w;
    const Vec3 d = sub(b, a);
    const double length2 = dot(d, d);
    if (length2 <= 4 * tolerance * tolerance) return;  // no inside left
    const double length = std::sqrt(length2);
    long long c0[3], c1[3];
    for (int k = 0; k < 3; ++k) {
      c0[k] = grid.coord(std::min(a[k], b[k]) - tolerance, k);
      c1[k] = grid.coord(std::max(a[k], b[k]) + tolerance, k);
    }
    // An edge whose box covers more cells than there are vertices tests the vertices directly.
    const double n_cells = double(c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (c1[2] - c0[2] + 1);
    auto test = [&](Index v) {
      if (v == u || v == w) return;
      const Vec3 r = sub(points + 3 * v, a);
      const double s = dot(r, d) / length;  // distance along the edge from a
      if (s <= tolerance || s >= length - tolerance) return;
      const Vec3 c = cross(r, d);
      if (dot(c, c) <= tolerance * tolerance * length2) found.local().push_back({v, std::min(u, w), std::max(u, w)});
    };
    if (n_cells > static_cast<double>(n_points)) {
      for (std::size_t v = 0; v < n_points; ++v) test(static_cast<Index>(v));
      return;
    }
    for (long long i = c0[0]; i <= c1[0]; ++i)
      for (long long j = c0[1]; j <= c1[1]; ++j)
        for (long long k = c0[2]; k <= c1[2]; ++k) {
          const auto it = grid.cells.find(grid.key(i, j, k));
          if (it != grid.cells.end())
            for (const Index v : it->second) test(v);
        }
  });
  std::vector<std::array<Index, 3>> rows;
  for (const auto& local : found) rows.insert(rows.end(), local.begin(), local.end());
  return sorted_unique_rows(std::move(rows));
}

namespace {

struct Triangle {
  Index face;
  const double* p[3];
  Vec3 normal;  // unit
  double lo[3], hi[3];
};

// True when the coplanar triangles overlap by more than tol along every separating-axis
// candidate (the 6 in-plane edge normals): then their interiors share area.
bool coplanar_overlap(const Triangle& s, const Triangle& t, double tol) {
  for (const Triangle* owner : {&s, &t})
    for (int e = 0; e < 3; ++e) {
      const Vec3 edge = sub(owner->p[(e + 1) % 3], owner->p[e]);
      Vec3 axis = cross(owner->normal, edge);
      const double len = std::sqrt(dot(axis, axis));
      if (len == 0) return false;  // a degenerate triangle has no area to share
      for (double& x : axis) x /= len;
      double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
      for (int k = 0; k < 3; ++k) {
        const double x = dot(axis, Vec3{s.p[k][0], s.p[k][1], s.p[k][2]});
        const double y = dot(axis, Vec3{t.p[k][0], t.p[k][1], t.p[k][2]});
        a0 = std::min(a0, x), a1 = std::max(a1, x), b0 = std::min(b0, y), b1 = std::max(b1, y);
      }
      if (std::min(a1, b1) - std::max(a0, b0) <= tol) return false;
    }
  return true;
}

// Every vertex of each triangle within tol of the other's plane.
bool coplanar(const Triangle& s, const Triangle& t, double tol) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(dot(s.normal, sub(t.p[k], s.p[0]))) > tol || std::abs(dot(t.normal, sub(s.p[k], t.p[0]))) > tol)
      return false;
  return true;
}

}  // namespace

std::vector<Index> overlapping_faces(const double* points, std::size_t n_points, FaceListView faces, double tolerance) {
  check_points(points, n_points, 3);
  check_tolerance(tolerance);
  std::vector<Triangle> tris;
  tris.reserve(faces.n_corners());
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const Index first = faces.offsets[f], last = faces.offsets[f + 1];
    for (Index c = first; c < last; ++c)
      if (faces.indices[c] < 0 || static_cast<std::size_t>(faces.indices[c]) >= n_points)
        throw InvalidInput("face " + std::to_string(f) + " refers to vertex " + std::to_string(faces.indices[c]) +
                           " but there are " + std::to_string(n_points) + " vertices");
    for (Index c = first + 1; c + 1 < last; ++c) {
      Triangle t{static_cast<Index>(f),
                 {points + 3 * faces.indices[first], points + 3 * faces.indices[c], points + 3 * faces.indices[c + 1]},
                 {},
                 {},
                 {}};
      Vec3 n = cross(sub(t.p[1], t.p[0]), sub(t.p[2], t.p[0]));
      const double len = std::sqrt(dot(n, n));
      if (len == 0) continue;  // no area, nothing to overlap
      for (int k = 0; k < 3; ++k) {
        t.normal[k] = n[k] / len;
        t.lo[k] = std::min({t.p[0][k], t.p[1][k], t.p[2][k]}) - tolerance;
        t.hi[k] = std::max({t.p[0][k], t.p[1][k], t.p[2][k]}) + tolerance;
      }
      tris.push_back(t);
    }
  }
  if (tris.empty()) return {};
  double lo[3] = {tris[0].lo[0], tris[0].lo[1], tris[0].lo[2]}, hi[3] = {tris[0].hi[0], tris[0].hi[1], tris[0].hi[2]};
  double mean = 0;
  for (const Triangle& t : tris) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], t.lo[k]), hi[k] = std::max(hi[k], t.hi[k]);
    mean += std::max({t.hi[0] - t.lo[0], t.hi[1] - t.lo[1], t.hi[2] - t.lo[2]});
  }
  Grid grid{{lo[0], lo[1], lo[2]}, cell_size(lo, hi, mean / tris.size()), {}};
  // A triangle much larger than the cells (over kMaxCells of them) is not hashed but tested
  // against every triangle, which bounds the grid's size whatever the mix of sizes.
  constexpr double kMaxCells = 4096;
  std::vector<Index> large;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const Triangle& t = tris[i];
    long long c0[3], c1[3];
    for (int k = 0; k < 3; ++k) c0[k] = grid.coord(t.lo[k], k), c1[k] = grid.coord(t.hi[k], k);
    if (double(c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (c1[2] - c0[2] + 1) > kMaxCells) {
      large.push_back(static_cast<Index>(i));
      continue;
    }
    for (long long a = c0[0]; a <= c1[0]; ++a)
      for (long long b = c0[1]; b <= c1[1]; ++b)
        for (long long c = c0[2]; c <= c1[2]; ++c) grid.cells[grid.key(a, b, c)].push_back(static_cast<Index>(i));
  }
  std::vector<const std::vector<Index>*> buckets;
  buckets.reserve(grid.cells.size());
  for (const auto& kv : grid.cells)
    if (kv.second.size() > 1) buckets.push_back(&kv.second);
  tbb::enumerable_thread_specific<std::vector<std::array<Index, 2>>> found;
  auto test = [&](const Triangle& s, const Triangle& t) {
    if (s.face == t.face) return;
    for (int a = 0; a < 3; ++a)
      if (s.hi[a] < t.lo[a] || t.hi[a] < s.lo[a]) return;
    if (coplanar(s, t, tolerance) && coplanar_overlap(s, t, tolerance))
      found.local().push_back({std::min(s.face, t.face), std::max(s.face, t.face)});
  };
  tbb::parallel_for(std::size_t(0), buckets.size(), [&](std::size_t k) {
    const auto& bucket = *buckets[k];
    for (std::size_t x = 0; x < bucket.size(); ++x)
      for (std::size_t y = x + 1; y < bucket.size(); ++y) test(tris[bucket[x]], tris[bucket[y]]);
  });
  tbb::parallel_for(std::size_t(0), large.size(), [&](std::size_t k) {
    for (std::size_t i = 0; i < tris.size(); ++i)
      if (static_cast<Index>(i) != large[k]) test(tris[large[k]], tris[i]);
  });
  std::vector<std::array<Index, 2>> rows;
  for (const auto& local : found) rows.insert(rows.end(), local.begin(), local.end());
  return sorted_unique_rows(std::move(rows));
}

void bilinear_coordinates(const double* quad, const double* p, int dim, int iterations, double uv[2]) {
  double e[3] = {0, 0, 0}, f[3] = {0, 0, 0}, g[3] = {0, 0, 0};
  const double *a = quad, *b = quad + dim, *c = quad + 2 * dim, *d = quad + 3 * dim;
  for (int k = 0; k < dim; ++k) e[k] = b[k] - a[k], f[k] = d[k] - a[k], g[k] = a[k] - b[k] + c[k] - d[k];
  double u = 0.5, v = 0.5;
  for (int it = 0; it < iterations; ++it) {
    double j11 = 0, j12 = 0, j22 = 0, r1 = 0, r2 = 0;
    for (int k = 0; k < dim; ++k) {
      const double residual = a[k] + u * e[k] + v * f[k] + u * v * g[k] - p[k];
      const double du = e[k] + v * g[k], dv = f[k] + u * g[k];  // the Jacobian's columns
      j11 += du * du, j12 += du * dv, j22 += dv * dv;
      r1 += du * residual, r2 += dv * residual;
    }
    const double det = j11 * j22 - j12 * j12;
    const double su = (j22 * r1 - j12 * r2) / det, sv = (j11 * r2 - j12 * r1) / det;
    u -= su, v -= sv;
  }
  uv[0] = u, uv[1] = v;
}

std::vector<double> bilinear_coordinates(const double* quads, const double* points, std::size_t n, int dim,
                                         int iterations) {
  if (dim != 2 && dim != 3) throw InvalidInput("bilinear quads need 2 or 3 coordinates per corner");
  std::vector<double> uv(2 * n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    bilinear_coordinates(quads + 4 * dim * i, points + dim * i, dim, iterations, &uv[2 * i]);
  });
  return uv;
}

}  // namespace shapekit::polygons
