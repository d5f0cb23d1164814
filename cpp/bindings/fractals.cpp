// Bindings of the fractal generators and box counting (shapekit::fractals). GIL released.
#include "shapekit/fractals.hpp"

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using namespace shapekit::fractals;

py::tuple mesh_to_numpy(TriangleMesh&& mesh) {
  return py::make_tuple(to_numpy_rows(std::move(mesh.points), 3), to_numpy_rows(std::move(mesh.triangles), 3));
}

const double* fixed_points(const PointArray& a, py::ssize_t rows, py::ssize_t cols, const char* name) {
  if (a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols)
    throw InvalidInput(std::string(name) + " must have shape (" + std::to_string(rows) + ", " + std::to_string(cols) +
                       ")");
  return a.data();
}

int affine_dim(const PointArray& maps) {
  if (maps.ndim() != 3 || (maps.shape(1) != 2 && maps.shape(1) != 3) || maps.shape(2) != maps.shape(1) + 1)
    throw InvalidInput("affine maps must have shape (k, 2, 3) or (k, 3, 4): rows [A | b]");
  return static_cast<int>(maps.shape(1));
}

struct BoxInput {
  const double* points;
  std::size_t n;
  int dim;
  const double* origin;
  const double* sizes;
  std::size_t n_sizes;
};

BoxInput box_input(const PointArray& points, const PointArray& origin, const PointArray& sizes) {
  if (points.ndim() != 2 || (points.shape(1) != 2 && points.shape(1) != 3))
    throw InvalidInput("points must have shape (n, 2) or (n, 3)");
  const int dim = static_cast<int>(points.shape(1));
  if (origin.ndim() != 1 || origin.shape(0) != dim) throw InvalidInput("origin must have one value per axis");
  if (sizes.ndim() != 1) throw InvalidInput("sizes must be 1-D");
  return {points.data(), static_cast<std::size_t>(points.shape(0)), dim, origin.data(),
          sizes.data(),  static_cast<std::size_t>(sizes.shape(0))};
}

}  // namespace

void bind_fractals(py::module_& parent) {
  py::module_ m =
      parent.def_submodule("fractals", "Fractal curves, surfaces, terrains and dimensions (shapekit.fractals).");
  m.def(
      "koch",
      [](const PointArray& base, bool closed, int depth, double max_bytes) {
        if (base.ndim() != 2 || base.shape(1) != 2) throw InvalidInput("the Koch base must have shape (n, 2)");
        return to_numpy_rows(without_gil([&] { return koch(base.data(), base.shape(0), closed, depth, max_bytes); }),
                             2);
      },
      py::arg("base"), py::arg("closed"), py::arg("depth"), py::arg("max_bytes"),
      "Koch polyline (n, 2) from a base polyline.");
  m.def(
      "sierpinski_triangle",
      [](const PointArray& corners, int depth, double max_bytes) {
        const double* c = fixed_points(corners, 3, 3, "corners");
        return mesh_to_numpy(without_gil([&] { return sierpinski_triangle(c, depth, max_bytes); }));
      },
      py::arg("corners"), py::arg("depth"), py::arg("max_bytes"),
      "Sierpinski triangle: (points (3 * 3^d, 3), triangles (3^d, 3)).");
  m.def(
      "sierpinski_tetrahedron",
      [](const PointArray& corners, int depth, double max_bytes) {
        const double* c = fixed_points(corners, 4, 3, "corners");
        return mesh_to_numpy(without_gil([&] { return sierpinski_tetrahedron(c, depth, max_bytes); }));
      },
      py::arg("corners"), py::arg("depth"), py::arg("max_bytes"),
      "Sierpinski tetrahedron: (points (4 * 4^d, 3), triangles (4 * 4^d, 3)).");
  m.def(
      "pyramid_subdivision",
      [](const PointArray& points, const IndexArray& triangles, int depth, double height, double max_bytes) {
        const double* p = point_data(points, "points");
        if (triangles.ndim() != 2 || triangles.shape(1) != 3) throw InvalidInput("triangles must have shape (m, 3)");
        return mesh_to_numpy(without_gil([&] {
          return pyramid_subdivision(p, points.shape(0), triangles.data(), triangles.shape(0), depth, height,
                                     max_bytes);
        }));
      },
      py::arg("points"), py::arg("triangles"), py::arg("depth"), py::arg("height"), py::arg("max_bytes"),
      "Triangle-to-pyramid subdivision of a triangle mesh.");
  m.def(
      "gaussian",
      [](std::uint64_t seed, const py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>& index) {
        std::vector<double> out(index.size());
        const std::uint64_t* i = index.data();
        for (std::size_t k = 0; k < out.size(); ++k) out[k] = gaussian(seed, i[k]);
        return to_numpy(std::move(out));
      },
      py::arg("seed"), py::arg("index"), "The counter-based standard Gaussians for the given indices.");
  m.def(
      "midpoint_1d",
      [](int depth, double hurst, double sigma, std::uint64_t seed, double max_bytes) {
        return to_numpy(without_gil([&] { return midpoint_displacement_1d(depth, hurst, sigma, seed, max_bytes); }));
      },
      py::arg("depth"), py::arg("hurst"), py::arg("sigma"), py::arg("seed"), py::arg("max_bytes"),
      "Random midpoint displacement profile (2^d + 1,).");
  m.def(
      "terrain",
      [](int depth, double hurst, double sigma, std::uint64_t seed, bool diamond_square, double max_bytes) {
        const py::ssize_t side = (py::ssize_t(1) << std::min(depth, 40)) + 1;
        return to_numpy(without_gil([&] { return terrain(depth, hurst, sigma, seed, diamond_square, max_bytes); }),
                        {side, side});
      },
      py::arg("depth"), py::arg("hurst"), py::arg("sigma"), py::arg("seed"), py::arg("diamond_square"),
      py::arg("max_bytes"), "Heightfield (2^d + 1, 2^d + 1) by midpoint displacement or diamond-square.");
  m.def(
      "box_count",
      [](const PointArray& points, const PointArray& origin, const PointArray& sizes, bool polyline, bool closed) {
        const BoxInput in = box_input(points, origin, sizes);
        return to_numpy(without_gil([&] {
          return polyline ? box_count_polyline(in.points, in.n, in.dim, closed, in.origin, in.sizes, in.n_sizes)
                          : box_count_points(in.points, in.n, in.dim, in.origin, in.sizes, in.n_sizes);
        }));
      },
      py::arg("points"), py::arg("origin"), py::arg("sizes"), py::arg("polyline"), py::arg("closed"),
      "Occupied box counts, one per size.");
  m.def(
      "pyramid_fractal",
      [](const PointArray& points, const IndexArray& triangles, int depth, double height, double roughness,
         double position, std::uint64_t seed, double max_bytes) {
        const double* p = point_data(points, "points");
        if (triangles.ndim() != 2 || triangles.shape(1) != 3) throw InvalidInput("triangles must have shape (m, 3)");
        return mesh_to_numpy(without_gil([&] {
          return pyramid_fractal(p, points.shape(0), triangles.data(), triangles.shape(0), depth, height, roughness,
                                 position, seed, max_bytes);
        }));
      },
      py::arg("points"), py::arg("triangles"), py::arg("depth"), py::arg("height"), py::arg("roughness"),
      py::arg("position"), py::arg("seed"), py::arg("max_bytes"),
      "The pyramid fractal: one point inserted per triangle per step.");
  m.def(
      "ifs_points",
      [](const PointArray& points, const PointArray& maps, int depth, double max_bytes) {
        const int dim = affine_dim(maps);
        if (points.ndim() != 2 || points.shape(1) != dim)
          throw InvalidInput("the start points must have shape (n, " + std::to_string(dim) + ")");
        return to_numpy_rows(without_gil([&] {
                               return ifs_points(points.data(), points.shape(0), dim, maps.data(), maps.shape(0), depth,
                                                 max_bytes);
                             }),
                             dim);
      },
      py::arg("points"), py::arg("maps"), py::arg("depth"), py::arg("max_bytes"),
      "Deterministic IFS: k^depth * n points.");
  m.def(
      "chaos_game",
      [](const PointArray& maps, const PointArray& probabilities, const PointArray& start, std::size_t n_points,
         std::size_t skip, std::uint64_t seed, double max_bytes) {
        const int dim = affine_dim(maps);
        if (probabilities.ndim() != 1 || probabilities.shape(0) != maps.shape(0))
          throw InvalidInput("there must be one probability per map");
        if (start.ndim() != 1 || start.shape(0) != dim)
          throw InvalidInput("the start point must have one value per axis");
        return to_numpy_rows(without_gil([&] {
                               return chaos_game(maps.data(), maps.shape(0), dim, probabilities.data(), start.data(),
                                                 n_points, skip, seed, max_bytes);
                             }),
                             dim);
      },
      py::arg("maps"), py::arg("probabilities"), py::arg("start"), py::arg("n_points"), py::arg("skip"),
      py::arg("seed"), py::arg("max_bytes"), "Chaos game: (n_points, dim).");
  m.def(
      "generator_curve",
      [](const PointArray& initiator, bool closed, const PointArray& generator, int depth, double max_bytes) {
        if (initiator.ndim() != 2 || initiator.shape(1) != 2)
          throw InvalidInput("the initiator must have shape (n, 2)");
        if (generator.ndim() != 2 || generator.shape(1) != 2)
          throw InvalidInput("the generator must have shape (n, 2)");
        return to_numpy_rows(without_gil([&] {
                               return generator_curve(initiator.data(), initiator.shape(0), closed, generator.data(),
                                                      generator.shape(0), depth, max_bytes);
                             }),
                             2);
      },
      py::arg("initiator"), py::arg("closed"), py::arg("generator"), py::arg("depth"), py::arg("max_bytes"),
      "Initiator with every segment replaced by the generator, depth times.");
  m.def(
      "escape_time",
      [](double x0, double x1, double y0, double y1, std::size_t rows, std::size_t cols, int max_iter, double radius,
         bool julia, double cr, double ci) {
        return to_numpy(
            without_gil([&] { return escape_time(x0, x1, y0, y1, rows, cols, max_iter, radius, julia, cr, ci); }),
            {static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
      },
      py::arg("x0"), py::arg("x1"), py::arg("y0"), py::arg("y1"), py::arg("rows"), py::arg("cols"), py::arg("max_iter"),
      py::arg("radius"), py::arg("julia"), py::arg("cr"), py::arg("ci"),
      "Escape-time counts (rows, cols) of z -> z^2 + c.");
}

}  // namespace shapekit::bindings
