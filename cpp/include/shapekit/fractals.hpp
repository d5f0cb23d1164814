#pragma once
// Fractal geometry: Koch curves, Sierpinski triangle and tetrahedron, pyramid (Koch surface)
// subdivision, random midpoint displacement and diamond-square terrain, box counting.
//
// Every generator estimates its output size first and throws InvalidInput with that estimate
// when it exceeds max_bytes, so a depth that cannot fit in memory is refused, not attempted.
// The random generators are counter-based: the Gaussian for grid point i is a pure function
// of (seed, i) (splitmix64 hashes and Box-Muller), so results do not depend on the order of
// evaluation or the number of threads, and a numpy implementation reproduces them.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::fractals {

// Throws InvalidInput naming `what` and the estimate when bytes > max_bytes.
void check_size(double bytes, double max_bytes, const char* what);

// Koch curve: every segment of the polyline base (n_base (x, y) points; closed adds the
// segment back to the first point) replaced `depth` times by four segments of a third of its
// length, the middle two forming an equilateral bump to the left of the direction of travel.
// Returns 2 * (segments * 4^depth [+ 1 if open]) doubles: a closed curve does not repeat its
// first point. O(output).
std::vector<double> koch(const double* base, std::size_t n_base, bool closed, int depth, double max_bytes);

struct TriangleMesh {
  std::vector<double> points;    // (n, 3)
  std::vector<Index> triangles;  // (m, 3)
};

// Sierpinski triangle: the three corner triangles of the midpoint subdivision kept, depth
// times: 3^depth triangles, each with its own three vertices (the triangles meet only at
// corners, which a half-edge mesh cannot share), area (3/4)^depth of the initial one.
TriangleMesh sierpinski_triangle(const double corners[9], int depth, double max_bytes);

// Sierpinski tetrahedron: the four corner tetrahedra at half size kept, depth times:
// 4^depth closed tetrahedra (4 outward triangles each, own vertices), volume (1/2)^depth.
// The corners are ordered so that (b - a) x (c - a) . (d - a) > 0.
TriangleMesh sierpinski_tetrahedron(const double corners[12], int depth, double max_bytes);

// Triangle-to-pyramid subdivision (the Koch surface): each triangle is split at its edge
// midpoints into four; the middle one is replaced by the three sides of a pyramid whose apex
// stands on its centroid at height * sqrt(2/3) * (mean edge of the middle triangle) along its
// normal (height = 1: a regular tetrahedron on an equilateral face). Midpoints are shared
// between neighbouring triangles, so a closed input stays closed with the same Euler
// characteristic: V' = V + E + F, F' = 6 F per level. O(output) per level.
TriangleMesh pyramid_subdivision(const double* points, std::size_t n_points, const Index* triangles,
                                 std::size_t n_triangles, int depth, double height, double max_bytes);

// The text's 3D pyramid fractal: every step inserts a single point per triangle and replaces the
// triangle (a, b, c) by (a, b, p), (b, c, p), (c, a, p). The point stands over a position inside
// the triangle, at a height along the unit normal of size * (height + roughness * g_h), size
// being sqrt(2/3) * the triangle's mean edge (height = 1 raises a regular tetrahedron on an
// equilateral face). The position has barycentric weights proportional to exp(position * g_k),
// k = 0..2 (position = 0: the centroid). g are counter-based Gaussians: for step s and face f
// the counters are 4 * (sum of the faces of earlier steps + f) + 0..3 under seed + s, so with
// roughness = position = 0 the result is the regular (deterministic) mountain and otherwise a
// natural one that reproduces for a seed. V' = V + F, F' = 3 F per step.
TriangleMesh pyramid_fractal(const double* points, std::size_t n_points, const Index* triangles,
                             std::size_t n_triangles, int depth, double height, double roughness, double position,
                             std::uint64_t seed, double max_bytes);

// Iterated function system, deterministic: the point set (n, dim) replaced `depth` times by its
// images under all k affine maps (each dim x (dim + 1), row-major [A | b], x -> A x + b).
// Returns k^depth * n points, map-major: the images of the previous level under map 0 first.
std::vector<double> ifs_points(const double* points, std::size_t n, int dim, const double* maps, std::size_t k,
                               int depth, double max_bytes);

// Chaos game: from `start`, `n_points` steps each applying map j with probability
// probabilities[j] (the choice at step i from the counter-based uniform for (seed, i)); the
// first `skip` steps are discarded. Returns n_points points (n_points, dim).
std::vector<double> chaos_game(const double* maps, std::size_t k, int dim, const double* probabilities,
                               const double* start, std::size_t n_points, std::size_t skip, std::uint64_t seed,
                               double max_bytes);

// Initiator and generator: every segment p -> q of the initiator polyline (closed adds the
// segment back to its first point) replaced `depth` times by the generator polyline
// (n_gen (x, y) points from (0, 0) to (1, 0)) carried by the similarity that takes (0, 0) to p
// and (1, 0) to q ((0, 1) goes to the left of the direction of travel). Output as koch().
std::vector<double> generator_curve(const double* initiator, std::size_t n_init, bool closed, const double* generator,
                                    std::size_t n_gen, int depth, double max_bytes);

// Escape-time counts of z -> z^2 + c on a (rows, cols) grid over [x0, x1] x [y0, y1] (row 0 at
// y1, the top of an image; column 0 at x0; samples at cell centres). Mandelbrot (julia =
// false): z0 = 0, c = the grid point; Julia: z0 = the grid point, c = (cr, ci). The count is
// the first n with |z_n| > radius, or max_iter when that does not happen. Threaded over rows.
std::vector<std::int32_t> escape_time(double x0, double x1, double y0, double y1, std::size_t rows, std::size_t cols,
                                      int max_iter, double radius, bool julia, double cr, double ci);

// The standard Gaussian number for counter `index` under `seed`.
double gaussian(std::uint64_t seed, std::uint64_t index);

// Random midpoint displacement of a profile on 2^depth + 1 samples over [0, 1]: X(0) = 0,
// X(1) = sigma g(N), and at level k each new midpoint is the mean of its neighbours plus
// sigma * sqrt((1 - 2^(2H - 2)) / 2) * 2^(-k H) * g(i) (Voss's scaling, so that increments
// at lag L have variance ~ sigma^2 L^(2H)). H in (0, 1) is the roughness (Hurst) exponent.
std::vector<double> midpoint_displacement_1d(int depth, double hurst, double sigma, std::uint64_t seed,
                                             double max_bytes);

// Terrain on a (2^depth + 1)^2 grid (row-major, index = row * (N + 1) + column): corners
// sigma g; at level k the square centres are the mean of their four corners plus a
// displacement, then the edge midpoints are the mean of their two edge ends (midpoint
// displacement) or of their up-to-four diamond neighbours (diamond-square) plus a
// displacement. As in Saupe's MidPointFM2D, the displacement scale starts at sigma and shrinks
// by 2^(-H/2) before each of the two half-steps of a level. O(grid), threaded over rows.
std::vector<double> terrain(int depth, double hurst, double sigma, std::uint64_t seed, bool diamond_square,
                            double max_bytes);

// Box counting: for each box size, the number of grid cells (anchored at origin) that hold a
// point (cell = floor((p - origin) / size) per axis), O(n log n) per size; for a polyline
// (n points, segments between consecutive points; closed adds the last-to-first segment), the
// cells each segment passes through over a positive length (a segment of zero length, or a
// single point, counts its point's cell), found by walking the segment's crossings of the grid lines in order
// (Amanatides and Woo), O(cells crossed). dim is 2 or 3. Sizes run in parallel.
std::vector<std::int64_t> box_count_points(const double* points, std::size_t n, int dim, const double* origin,
                                           const double* sizes, std::size_t n_sizes);
std::vector<std::int64_t> box_count_polyline(const double* points, std::size_t n, int dim, bool closed,
                                             const double* origin, const double* sizes, std::size_t n_sizes);

}  // namespace shapekit::fractals
