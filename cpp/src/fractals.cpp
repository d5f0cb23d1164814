// Fractal geometry (see fractals.hpp).
#include "shapekit/fractals.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "shapekit/error.hpp"
#include "splitmix.hpp"

namespace shapekit::fractals {

void check_size(double bytes, double max_bytes, const char* what) {
  if (bytes > max_bytes) {
    std::ostringstream message;
    message.precision(3);
    message << what << " would need about " << bytes / (1 << 20) << " MiB, more than the limit of "
            << max_bytes / (1 << 20) << " MiB (max_bytes); lower the depth";
    throw InvalidInput(message.str());
  }
}

namespace {

void check_depth(int depth) {
  if (depth < 0 || depth > 60) throw InvalidInput("depth must be in 0..60, got " + std::to_string(depth));
}

void check_finite(const double* v, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) throw InvalidInput(std::string(what) + " value " + std::to_string(i) + " is not finite");
}

void check_hurst(double hurst, double sigma) {
  if (!(hurst > 0 && hurst < 1))
    throw InvalidInput("the roughness exponent H must lie in (0, 1), got " + std::to_string(hurst));
  if (!(sigma >= 0) || !std::isfinite(sigma))
    throw InvalidInput("sigma must be finite and >= 0, got " + std::to_string(sigma));
}

}  // namespace

namespace {

// Box-Muller on two hashes of the counter under the hashed seed `key`.
inline double keyed_gaussian(std::uint64_t key, std::uint64_t index) {
  const std::uint64_t h1 = splitmix64(key + 2 * index), h2 = splitmix64(key + 2 * index + 1);
  const double u1 = static_cast<double>((h1 >> 11) + 1) * 0x1.0p-53;  // (0, 1]: log is finite
  const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

double gaussian(std::uint64_t seed, std::uint64_t index) { return keyed_gaussian(splitmix64(seed), index); }

std::vector<double> koch(const double* base, std::size_t n_base, bool closed, int depth, double max_bytes) {
  check_depth(depth);
  check_finite(base, 2 * n_base, "Koch base point");
  if (n_base < 2) throw InvalidInput("a Koch base needs at least 2 points, got " + std::to_string(n_base));
  const std::size_t segments = closed ? n_base : n_base - 1;
  check_size(16.0 * (static_cast<double>(segments) * std::pow(4.0, depth) + 1), max_bytes, "the Koch curve");
  // Levels are built as open polylines (a closed base repeats its first point at the end).
  std::vector<double> current(base, base + 2 * n_base);
  if (closed) current.insert(current.end(), base, base + 2);
  const double c = 0.5, s = std::sqrt(3.0) / 2;  // rotation by +60 degrees: the bump is on the left
  for (int level = 0; level < depth; ++level) {
    const std::size_t n_seg = current.size() / 2 - 1;
    std::vector<double> next(2 * (4 * n_seg + 1));
    tbb::parallel_for(std::size_t(0), n_seg, [&](std::size_t i) {
      const double px = current[2 * i], py = current[2 * i + 1];
      const double dx = (current[2 * i + 2] - px) / 3, dy = (current[2 * i + 3] - py) / 3;
      const double ax = px + dx, ay = py + dy;
      double* out = next.data() + 8 * i;
      out[0] = px, out[1] = py;
      out[2] = ax, out[3] = ay;
      out[4] = ax + (c * dx - s * dy), out[5] = ay + (s * dx + c * dy);
      out[6] = px + 2 * dx, out[7] = py + 2 * dy;
    });
    next[next.size() - 2] = current[current.size() - 2];
    next[next.size() - 1] = current[current.size() - 1];
    current.swap(next);
  }
  if (closed) current.resize(current.size() - 2);
  return current;
}

TriangleMesh sierpinski_triangle(const double corners[9], int depth, double max_bytes) {
  check_depth(depth);
  check_finite(corners, 9, "Sierpinski corner");
  check_size(std::pow(3.0, depth) * (9 * 8 + 3 * sizeof(Index)) * 1.5, max_bytes, "the Sierpinski triangle");
  std::vector<double> tris(corners, corners + 9);  // 9 doubles per triangle
  for (int level = 0; level < depth; ++level) {
    const std::size_t n = tris.size() / 9;
    std::vector<double> next(27 * n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t t) {
      const double* v = tris.data() + 9 * t;
      double mid[3][3];  // ab, bc, ca
      for (int e = 0; e < 3; ++e)
        for (int k = 0; k < 3; ++k) mid[e][k] = 0.5 * (v[3 * e + k] + v[3 * ((e + 1) % 3) + k]);
      const double* child[3][3] = {{v, mid[0], mid[2]}, {mid[0], v + 3, mid[1]}, {mid[2], mid[1], v + 6}};
      double* out = next.data() + 27 * t;
      for (int c = 0; c < 3; ++c)
        for (int corner = 0; corner < 3; ++corner)
          for (int k = 0; k < 3; ++k) out[9 * c + 3 * corner + k] = child[c][corner][k];
    });
    tris.swap(next);
  }
  TriangleMesh mesh;
  mesh.points = std::move(tris);
  mesh.triangles.resize(mesh.points.size() / 3);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) mesh.triangles[i] = static_cast<Index>(i);
  return mesh;
}

TriangleMesh sierpinski_tetrahedron(const double corners[12], int depth, double max_bytes) {
  check_depth(depth);
  check_finite(corners, 12, "tetrahedron corner");
  check_size(std::pow(4.0, depth) * (12 * 8 + 12 * sizeof(Index)) * 1.5, max_bytes, "the Sierpinski tetrahedron");
  std::vector<double> tets(corners, corners + 12);
  for (int level = 0; level < depth; ++level) {
    const std::size_t n = tets.size() / 12;
    std::vector<double> next(48 * n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t t) {
      const double* v = tets.data() + 12 * t;
      double* out = next.data() + 48 * t;
      for (int c = 0; c < 4; ++c)  // the child at corner c: halfway from c to every corner
        for (int j = 0; j < 4; ++j)
          for (int k = 0; k < 3; ++k) out[12 * c + 3 * j + k] = 0.5 * (v[3 * c + k] + v[3 * j + k]);
    });
    tets.swap(next);
  }
  TriangleMesh mesh;
  mesh.points = std::move(tets);
  const std::size_t n = mesh.points.size() / 12;
  static constexpr Index faces[4][3] = {
      {0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};  // outward for positive orientation
  mesh.triangles.resize(12 * n);
  for (std::size_t t = 0; t < n; ++t)
    for (int f = 0; f < 4; ++f)
      for (int k = 0; k < 3; ++k) mesh.triangles[12 * t + 3 * f + k] = static_cast<Index>(4 * t) + faces[f][k];
  return mesh;
}

TriangleMesh pyramid_subdivision(const double* points, std::size_t n_points, const Index* triangles,
                                 std::size_t n_triangles, int depth, double height, double max_bytes) {
  check_depth(depth);
  check_finite(points, 3 * n_points, "pyramid input point");
  if (!std::isfinite(height)) throw InvalidInput("pyramid height is not finite");
  for (std::size_t i = 0; i < 3 * n_triangles; ++i)
    if (triangles[i] < 0 || static_cast<std::size_t>(triangles[i]) >= n_points)
      throw InvalidInput("triangle " + std::to_string(i / 3) + " refers to vertex " + std::to_string(triangles[i]) +
                         " but there are " + std::to_string(n_points) + " vertices");
  const double final_faces = static_cast<double>(n_triangles) * std::pow(6.0, depth);
  check_size(final_faces * (3 * sizeof(Index) + 1.5 * 24 + 3 * 8), max_bytes, "the pyramid subdivision");
  TriangleMesh mesh{std::vector<double>(points, points + 3 * n_points),
                    std::vector<Index>(triangles, triangles + 3 * n_triangles)};
  const double apex_scale = height * std::sqrt(2.0 / 3.0);
  for (int level = 0; level < depth; ++level) {
    const std::size_t nv = mesh.points.size() / 3, nf = mesh.triangles.size() / 3;
    // Edges keyed (min, max), sorted: midpoint of edge e is vertex nv + e, apex of face f is nv + E + f.
    std::vector<std::uint64_t> keys(3 * nf);
    auto key = [](Index a, Index b) {
      return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
    };
    for (std::size_t f = 0; f < nf; ++f)
      for (int e = 0; e < 3; ++e) keys[3 * f + e] = key(mesh.triangles[3 * f + e], mesh.triangles[3 * f + (e + 1) % 3]);
    std::vector<std::uint64_t> edges(keys);
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    const std::size_t ne = edges.size();
    if (static_cast<double>(nv + ne + nf) > 2147483647.0)
      throw InvalidInput("the pyramid subdivision exceeds 2^31 vertices");
    std::vector<double> pts(3 * (nv + ne + nf));
    std::copy(mesh.points.begin(), mesh.points.end(), pts.begin());
    for (std::size_t e = 0; e < ne; ++e) {
      const auto a = static_cast<std::size_t>(edges[e] >> 32), b = static_cast<std::size_t>(edges[e] & 0xffffffffu);
      for (int k = 0; k < 3; ++k) pts[3 * (nv + e) + k] = 0.5 * (mesh.points[3 * a + k] + mesh.points[3 * b + k]);
    }
    std::vector<Index> tris(18 * nf);
    tbb::parallel_for(std::size_t(0), nf, [&](std::size_t f) {
      Index m[3];
      for (int e = 0; e < 3; ++e)
        m[e] = static_cast<Index>(nv + (std::lower_bound(edges.begin(), edges.end(), keys[3 * f + e]) - edges.begin()));
      const double* p0 = &pts[3 * m[0]];
      const double* p1 = &pts[3 * m[1]];
      const double* p2 = &pts[3 * m[2]];
      const double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
      const double v[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
      const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      double edge_mean = 0;
      for (int e = 0; e < 3; ++e) {
        const double* a = &pts[3 * m[e]];
        const double* b = &pts[3 * m[(e + 1) % 3]];
        edge_mean +=
            std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
      }
      edge_mean /= 3;
      const double lift = len > 0 ? apex_scale * edge_mean / len : 0.0;  // a degenerate face gets a flat apex
      const Index apex = static_cast<Index>(nv + ne + f);
      for (int k = 0; k < 3; ++k) pts[3 * apex + k] = (p0[k] + p1[k] + p2[k]) / 3 + lift * n[k];
      const Index a = mesh.triangles[3 * f], b = mesh.triangles[3 * f + 1], c = mesh.triangles[3 * f + 2];
      const Index out[18] = {a,    m[0], m[2], m[0], b,    m[1], m[2], m[1], c,
                             m[0], m[1], apex, m[1], m[2], apex, m[2], m[0], apex};
      std::copy(out, out + 18, tris.begin() + 18 * f);
    });
    mesh.points.swap(pts);
    mesh.triangles.swap(tris);
  }
  return mesh;
}

std::vector<double> midpoint_displacement_1d(int depth, double hurst, double sigma, std::uint64_t seed,
                                             double max_bytes) {
  check_depth(depth);
  check_hurst(hurst, sigma);
  check_size(8.0 * (std::pow(2.0, depth) + 1), max_bytes, "the midpoint-displacement profile");
  const std::size_t n = std::size_t(1) << depth;
  std::vector<double> x(n + 1, 0.0);
  x[n] = sigma * gaussian(seed, n);
  const double scale = sigma * std::sqrt((1 - std::pow(2.0, 2 * hurst - 2)) / 2);
  for (int k = 1; k <= depth; ++k) {
    const std::size_t step = n >> (k - 1), half = step / 2;
    const double delta = scale * std::pow(2.0, -k * hurst);
    tbb::parallel_for(std::size_t(0), n / step, [&](std::size_t j) {
      const std::size_t i = j * step + half;
      x[i] = 0.5 * (x[i - half] + x[i + half]) + delta * gaussian(seed, i);
    });
  }
  return x;
}

std::vector<double> terrain(int depth, double hurst, double sigma, std::uint64_t seed, bool diamond_square,
                            double max_bytes) {
  check_depth(depth);
  check_hurst(hurst, sigma);
  check_size(8.0 * std::pow(std::pow(2.0, depth) + 1, 2), max_bytes, "the terrain");
  const std::size_t n = std::size_t(1) << depth, side = n + 1;
  const std::uint64_t key = splitmix64(seed);
  std::vector<double> z(side * side, 0.0);
  auto at = [&](std::size_t row, std::size_t col) -> double& { return z[row * side + col]; };
  for (std::size_t corner : {std::size_t(0), n, n * side, n * side + n}) z[corner] = sigma * gaussian(seed, corner);
  const double shrink = std::pow(0.5, 0.5 * hurst);
  double delta = sigma;
  for (std::size_t cell = n; cell > 1; cell /= 2) {
    const std::size_t half = cell / 2;
    delta *= shrink;
    // Square centres from their four corners.
    tbb::parallel_for(std::size_t(0), n / cell, [&](std::size_t j) {
      const std::size_t row = j * cell + half;
      for (std::size_t col = half; col < n; col += cell) {
        const double mean = 0.25 * (at(row - half, col - half) + at(row - half, col + half) +
                                    at(row + half, col - half) + at(row + half, col + half));
        at(row, col) = mean + delta * keyed_gaussian(key, row * side + col);
      }
    });
    delta *= shrink;
    // Edge midpoints: rows at multiples of half; on even rows (multiples of cell) the columns
    // between corners (horizontal edges), on odd rows the corner columns (vertical edges).
    tbb::parallel_for(std::size_t(0), n / half + 1, [&](std::size_t j) {
      const std::size_t row = j * half;
      const bool horizontal = (j % 2) == 0;
      for (std::size_t col = horizontal ? half : 0; col <= n; col += cell) {
        double sum = 0;
        int count = 0;
        auto add = [&](std::size_t r, std::size_t c) { sum += at(r, c), ++count; };
        if (horizontal) {
          add(row, col - half), add(row, col + half);
          if (diamond_square && row >= half) add(row - half, col);
          if (diamond_square && row + half <= n) add(row + half, col);
        } else {
          add(row - half, col), add(row + half, col);
          if (diamond_square && col >= half) add(row, col - half);
          if (diamond_square && col + half <= n) add(row, col + half);
        }
        at(row, col) = sum / count + delta * keyed_gaussian(key, row * side + col);
      }
    });
  }
  return z;
}

namespace {

// Cell keys: 2D packs two 31-bit cell indices, 3D three 21-bit ones.
struct CellGrid {
  int dim;
  const double* origin;
  double size;
  std::int64_t limit;

  std::uint64_t key(const std::int64_t* cell) const {
    std::uint64_t k = 0;
    const int bits = dim == 2 ? 31 : 21;
    for (int a = 0; a < dim; ++a) {
      if (cell[a] < 0 || cell[a] >= limit)
        throw InvalidInput("box size " + std::to_string(size) + " gives cell index " + std::to_string(cell[a]) +
                           " on axis " + std::to_string(a) +
                           ": a point lies below the origin or the boxes are too small");
      k = (k << bits) | static_cast<std::uint64_t>(cell[a]);
    }
    return k;
  }
};

void check_box_input(const double* points, std::size_t n, int dim, const double* origin, const double* sizes,
                     std::size_t n_sizes) {
  if (dim != 2 && dim != 3)
    throw InvalidInput("box counting needs 2-D or 3-D points, got dimension " + std::to_string(dim));
  check_finite(points, n * dim, "box-counting point coordinate");
  check_finite(origin, dim, "box-counting origin");
  for (std::size_t s = 0; s < n_sizes; ++s)
    if (!(sizes[s] > 0) || !std::isfinite(sizes[s]))
      throw InvalidInput("box size " + std::to_string(s) + " must be positive and finite, got " +
                         std::to_string(sizes[s]));
}

std::int64_t count_unique(std::vector<std::uint64_t>& keys) {
  std::sort(keys.begin(), keys.end());
  return std::unique(keys.begin(), keys.end()) - keys.begin();
}

template <class CountOne>
std::vector<std::int64_t> per_size(int dim, const double* origin, const double* sizes, std::size_t n_sizes,
                                   CountOne fn) {
  std::vector<std::int64_t> counts(n_sizes);
  const std::int64_t limit = std::int64_t(1) << (dim == 2 ? 31 : 21);
  tbb::parallel_for(std::size_t(0), n_sizes, [&](std::size_t s) {
    counts[s] = fn(CellGrid{dim, origin, sizes[s], limit});
  });
  return counts;
}

}  // namespace

std::vector<std::int64_t> box_count_points(const double* points, std::size_t n, int dim, const double* origin,
                                           const double* sizes, std::size_t n_sizes) {
  check_box_input(points, n, dim, origin, sizes, n_sizes);
  return per_size(dim, origin, sizes, n_sizes, [&](const CellGrid& grid) {
    std::vector<std::uint64_t> keys(n);
    std::int64_t cell[3];
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < dim; ++a)
        cell[a] = static_cast<std::int64_t>(std::floor((points[i * dim + a] - origin[a]) / grid.size));
      keys[i] = grid.key(cell);
    }
    return count_unique(keys);
  });
}

std::vector<std::int64_t> box_count_polyline(const double* points, std::size_t n, int dim, bool closed,
                                             const double* origin, const double* sizes, std::size_t n_sizes) {
  check_box_input(points, n, dim, origin, sizes, n_sizes);
  const std::size_t n_segments = n < 2 ? 0 : (closed ? n : n - 1);
  return per_size(dim, origin, sizes, n_sizes, [&](const CellGrid& grid) {
    std::vector<std::uint64_t> keys;
    std::int64_t cell[3];
    if (n == 1) {
      for (int a = 0; a < dim; ++a)
        cell[a] = static_cast<std::int64_t>(std::floor((points[a] - origin[a]) / grid.size));
      keys.push_back(grid.key(cell));
    }
    for (std::size_t s = 0; s < n_segments; ++s) {
      const double* p = points + s * dim;
      const double* q = points + ((s + 1) % n) * dim;
      double ua[3], ub[3];
      for (int a = 0; a < dim; ++a) ua[a] = (p[a] - origin[a]) / grid.size, ub[a] = (q[a] - origin[a]) / grid.size;
      auto cell_at = [&](double t) {
        for (int a = 0; a < dim; ++a) cell[a] = static_cast<std::int64_t>(std::floor(ua[a] + t * (ub[a] - ua[a])));
        keys.push_back(grid.key(cell));
      };
      if (std::equal(ua, ua + dim, ub)) {  // a repeated point is a cell of its own
        cell_at(0.0);
        continue;
      }
      // Per axis, the next grid line crossed (by its integer coordinate) and the last one.
      std::int64_t next_line[3], last_line[3];
      int step[3];
      for (int a = 0; a < dim; ++a) {
        step[a] = ub[a] > ua[a] ? 1 : -1;
        if (ub[a] > ua[a])
          next_line[a] = static_cast<std::int64_t>(std::floor(ua[a])) + 1,
          last_line[a] = static_cast<std::int64_t>(std::ceil(ub[a])) - 1;
        else if (ub[a] < ua[a])
          next_line[a] = static_cast<std::int64_t>(std::ceil(ua[a])) - 1,
          last_line[a] = static_cast<std::int64_t>(std::floor(ub[a])) + 1;
        else
          next_line[a] = 0, last_line[a] = 0, step[a] = 0;
      }
      auto crossing = [&](int a) {
        if (step[a] == 0 || (step[a] > 0 ? next_line[a] > last_line[a] : next_line[a] < last_line[a])) return 2.0;
        return (static_cast<double>(next_line[a]) - ua[a]) / (ub[a] - ua[a]);
      };
      // Walk the crossings in order (Amanatides-Woo); each interval of positive length names a cell by its midpoint.
      double t_prev = 0.0;
      for (;;) {
        int axis = 0;
        double t_next = crossing(0);
        for (int a = 1; a < dim; ++a) {
          const double t = crossing(a);
          if (t < t_next) t_next = t, axis = a;
        }
        const double t_end = std::min(t_next, 1.0);
        if (t_end > t_prev) cell_at(0.5 * (t_prev + t_end));
        if (t_next > 1.0) break;
        t_prev = t_next;
        next_line[axis] += step[axis];
      }
    }
    return count_unique(keys);
  });
}

namespace {

void check_triangles(const Index* triangles, std::size_t n_triangles, std::size_t n_points) {
  for (std::size_t i = 0; i < 3 * n_triangles; ++i)
    if (triangles[i] < 0 || static_cast<std::size_t>(triangles[i]) >= n_points)
      throw InvalidInput("triangle " + std::to_string(i / 3) + " refers to vertex " + std::to_string(triangles[i]) +
                         " but there are " + std::to_string(n_points) + " vertices");
}

void check_affine_maps(const double* maps, std::size_t k, int dim) {
  if (dim != 2 && dim != 3) throw InvalidInput("affine maps must act on 2 or 3 dimensions, got " + std::to_string(dim));
  if (k == 0) throw InvalidInput("an iterated function system needs at least one map");
  const std::size_t per = static_cast<std::size_t>(dim) * (dim + 1);
  for (std::size_t i = 0; i < k * per; ++i)
    if (!std::isfinite(maps[i]))
      throw InvalidInput("map " + std::to_string(i / per) + " has a value that is not finite");
}

inline void apply_affine(const double* map, int dim, const double* x, double* out) {
  for (int r = 0; r < dim; ++r) {
    const double* row = map + r * (dim + 1);
    double v = row[dim];
    for (int c = 0; c < dim; ++c) v += row[c] * x[c];
    out[r] = v;
  }
}

inline double keyed_uniform(std::uint64_t key, std::uint64_t index) {
  return static_cast<double>(splitmix64(key + index) >> 11) * 0x1.0p-53;
}

}  // namespace

TriangleMesh pyramid_fractal(const double* points, std::size_t n_points, const Index* triangles,
                             std::size_t n_triangles, int depth, double height, double roughness, double position,
                             std::uint64_t seed, double max_bytes) {
  check_depth(depth);
  check_finite(points, 3 * n_points, "pyramid input point");
  if (!std::isfinite(height) || !std::isfinite(roughness) || !std::isfinite(position))
    throw InvalidInput("pyramid height, roughness and position must be finite");
  check_triangles(triangles, n_triangles, n_points);
  const double final_faces = static_cast<double>(n_triangles) * std::pow(3.0, depth);
  check_size(final_faces * (3 * sizeof(Index) + 0.5 * 24) * 1.5 + 24.0 * n_points, max_bytes, "the pyramid fractal");
  if (static_cast<double>(n_points) + final_faces > 2147483647.0)
    throw InvalidInput("the pyramid fractal exceeds 2^31 vertices");
  TriangleMesh mesh{std::vector<double>(points, points + 3 * n_points),
                    std::vector<Index>(triangles, triangles + 3 * n_triangles)};
  const double size_scale = std::sqrt(2.0 / 3.0);
  std::uint64_t counter_base = 0;
  for (int level = 0; level < depth; ++level) {
    const std::size_t nv = mesh.points.size() / 3, nf = mesh.triangles.size() / 3;
    const std::uint64_t key = splitmix64(seed + static_cast<std::uint64_t>(level));
    mesh.points.resize(3 * (nv + nf));
    std::vector<Index> tris(9 * nf);
    tbb::parallel_for(std::size_t(0), nf, [&](std::size_t f) {
      const Index* t = &mesh.triangles[3 * f];
      const double* p[3] = {&mesh.points[3 * t[0]], &mesh.points[3 * t[1]], &mesh.points[3 * t[2]]};
      const std::uint64_t counter = 4 * (counter_base + f);
      double w[3], w_sum = 0;
      for (int k = 0; k < 3; ++k)
        w_sum += (w[k] = position == 0 ? 1.0 : std::exp(position * keyed_gaussian(key, counter + k)));
      const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
      const double v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
      const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      double edge_mean = 0;
      for (int e = 0; e < 3; ++e) {
        const double* a = p[e];
        const double* b = p[(e + 1) % 3];
        edge_mean +=
            std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
      }
      const double g = roughness == 0 ? 0.0 : keyed_gaussian(key, counter + 3);
      const double rise = size_scale * edge_mean / 3 * (height + roughness * g);
      const double lift = len > 0 ? rise / len : 0.0;  // a degenerate face gets its point in its own line
      double* apex = &mesh.points[3 * (nv + f)];
      for (int k = 0; k < 3; ++k) apex[k] = (w[0] * p[0][k] + w[1] * p[1][k] + w[2] * p[2][k]) / w_sum + lift * n[k];
      const Index a = static_cast<Index>(nv + f);
      const Index out[9] = {t[0], t[1], a, t[1], t[2], a, t[2], t[0], a};
      std::copy(out, out + 9, tris.begin() + 9 * f);
    });
    counter_base += nf;
    mesh.triangles.swap(tris);
  }
  return mesh;
}

std::vector<double> ifs_points(const double* points, std::size_t n, int dim, const double* maps, std::size_t k,
                               int depth, double max_bytes) {
  check_depth(depth);
  check_affine_maps(maps, k, dim);
  check_finite(points, n * dim, "IFS start point");
  check_size(8.0 * dim * n * std::pow(static_cast<double>(k), depth) * 1.5, max_bytes, "the IFS point set");
  const std::size_t per = static_cast<std::size_t>(dim) * (dim + 1);
  std::vector<double> current(points, points + n * dim);
  for (int level = 0; level < depth; ++level) {
    const std::size_t m = current.size() / dim;
    std::vector<double> next(k * m * dim);
    tbb::parallel_for(std::size_t(0), k * m, [&](std::size_t i) {
      apply_affine(maps + (i / m) * per, dim, &current[(i % m) * dim], &next[i * dim]);
    });
    current.swap(next);
  }
  return current;
}

std::vector<double> chaos_game(const double* maps, std::size_t k, int dim, const double* probabilities,
                               const double* start, std::size_t n_points, std::size_t skip, std::uint64_t seed,
                               double max_bytes) {
  check_affine_maps(maps, k, dim);
  check_finite(start, dim, "chaos game start point");
  check_size(8.0 * dim * n_points, max_bytes, "the chaos game");
  std::vector<double> cumulative(k);
  double total = 0;
  for (std::size_t j = 0; j < k; ++j) {
    if (!(probabilities[j] >= 0) || !std::isfinite(probabilities[j]))
      throw InvalidInput("probability " + std::to_string(j) + " must be finite and >= 0, got " +
                         std::to_string(probabilities[j]));
    cumulative[j] = (total += probabilities[j]);
  }
  if (!(total > 0)) throw InvalidInput("the map probabilities sum to zero");
  const std::size_t per = static_cast<std::size_t>(dim) * (dim + 1);
  const std::uint64_t key = splitmix64(seed);
  std::vector<double> out(n_points * dim);
  double x[3] = {0, 0, 0}, y[3];
  std::copy(start, start + dim, x);
  for (std::size_t i = 0; i < skip + n_points; ++i) {
    const double u = keyed_uniform(key, i) * total;
    const std::size_t j =
        std::min<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin(), k - 1);
    apply_affine(maps + j * per, dim, x, y);
    std::copy(y, y + dim, x);
    if (i >= skip) std::copy(x, x + dim, out.begin() + (i - skip) * dim);
  }
  return out;
}

std::vector<double> generator_curve(const double* initiator, std::size_t n_init, bool closed, const double* generator,
                                    std::size_t n_gen, int depth, double max_bytes) {
  check_depth(depth);
  check_finite(initiator, 2 * n_init, "initiator point");
  check_finite(generator, 2 * n_gen, "generator point");
  if (n_init < 2) throw InvalidInput("an initiator needs at least 2 points, got " + std::to_string(n_init));
  if (n_gen < 2) throw InvalidInput("a generator needs at least 2 points, got " + std::to_string(n_gen));
  const auto off = [](double a, double b) { return std::abs(a - b) > 1e-12; };
  if (off(generator[0], 0) || off(generator[1], 0) || off(generator[2 * n_gen - 2], 1) ||
      off(generator[2 * n_gen - 1], 0))
    throw InvalidInput("a generator must run from (0, 0) to (1, 0)");
  const std::size_t segments = closed ? n_init : n_init - 1, pieces = n_gen - 1;
  check_size(16.0 * (static_cast<double>(segments) * std::pow(static_cast<double>(pieces), depth) + 1) * 1.5, max_bytes,
             "the generator curve");
  std::vector<double> current(initiator, initiator + 2 * n_init);
  if (closed) current.insert(current.end(), initiator, initiator + 2);
  for (int level = 0; level < depth; ++level) {
    const std::size_t n_seg = current.size() / 2 - 1;
    std::vector<double> next(2 * (pieces * n_seg + 1));
    tbb::parallel_for(std::size_t(0), n_seg, [&](std::size_t i) {
      const double px = current[2 * i], py = current[2 * i + 1];
      const double dx = current[2 * i + 2] - px, dy = current[2 * i + 3] - py;
      double* out = next.data() + 2 * pieces * i;
      for (std::size_t g = 0; g < pieces; ++g) {  // the generator's last point is the next segment's first
        const double gx = generator[2 * g], gy = generator[2 * g + 1];
        out[2 * g] = px + gx * dx - gy * dy;
        out[2 * g + 1] = py + gx * dy + gy * dx;
      }
    });
    next[next.size() - 2] = current[current.size() - 2];
    next[next.size() - 1] = current[current.size() - 1];
    current.swap(next);
  }
  if (closed) current.resize(current.size() - 2);
  return current;
}

std::vector<std::int32_t> escape_time(double x0, double x1, double y0, double y1, std::size_t rows, std::size_t cols,
                                      int max_iter, double radius, bool julia, double cr, double ci) {
  if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) || !std::isfinite(y1) || !(x1 > x0) || !(y1 > y0))
    throw InvalidInput("the escape-time window needs finite bounds with x0 < x1 and y0 < y1");
  if (max_iter < 1) throw InvalidInput("max_iter must be >= 1, got " + std::to_string(max_iter));
  if (!(radius > 0) || !std::isfinite(radius)) throw InvalidInput("the escape radius must be finite and > 0");
  if (julia && (!std::isfinite(cr) || !std::isfinite(ci))) throw InvalidInput("the Julia constant c must be finite");
  check_size(4.0 * rows * cols, 16.0 * (1 << 30), "the escape-time grid");
  std::vector<std::int32_t> counts(rows * cols);
  const double r2 = radius * radius, sx = (x1 - x0) / cols, sy = (y1 - y0) / rows;
  tbb::parallel_for(std::size_t(0), rows, [&](std::size_t r) {
    const double y = y1 - (r + 0.5) * sy;
    for (std::size_t c = 0; c < cols; ++c) {
      const double x = x0 + (c + 0.5) * sx;
      double zr = julia ? x : 0.0, zi = julia ? y : 0.0;
      const double ar = julia ? cr : x, ai = julia ? ci : y;
      int n = 0;
      while (n < max_iter && zr * zr + zi * zi <= r2) {
        const double t = zr * zr - zi * zi + ar;
        zi = 2 * zr * zi + ai;
        zr = t;
        ++n;
      }
      counts[r * cols + c] = n;
    }
  });
  return counts;
}

}  // namespace shapekit::fractals
