// Bindings of shapekit::pointcloud. Every call takes whole arrays and releases the GIL.
#include "shapekit/pointcloud.hpp"
#include "shapekit/poisson_reconstruction.hpp"

#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using pointcloud::KdTree;

// The tree borrows the points, so the wrapper keeps their (contiguous float64) array alive.
struct PyKdTree {
  PointArray points;
  std::unique_ptr<KdTree> tree;
  explicit PyKdTree(PointArray p) : points(std::move(p)) {
    const double* xyz = point_data(points, "points");
    const auto n = static_cast<std::size_t>(points.shape(0));
    tree = without_gil([&] { return std::make_unique<KdTree>(xyz, n); });
  }
};

const double* normals_data(const PointArray& normals, std::size_t n) {
  const double* data = point_data(normals, "normals");
  if (static_cast<std::size_t>(normals.shape(0)) != n)
    throw InvalidInput("normals has " + std::to_string(normals.shape(0)) + " rows but the cloud has " +
                       std::to_string(n) + " points");
  return data;
}

std::vector<double> copy_normals(const PointArray& normals, std::size_t n) {
  const double* data = normals_data(normals, n);
  return std::vector<double>(data, data + 3 * n);
}

poisson::ScreenedPoissonOptions screened_options(int depth, double screening, double scale, double samples_per_node,
                                                 bool density_weights, int band_cells, int band_iterations,
                                                 int smoothing) {
  poisson::ScreenedPoissonOptions o;
  o.smoothing = smoothing;
  o.depth = depth;
  o.screening = screening;
  o.scale = scale;
  o.samples_per_node = samples_per_node;
  o.density_weights = density_weights;
  o.band_cells = band_cells;
  o.band_iterations = band_iterations;
  return o;
}

// screened_poisson_reconstruction's result, the arrays already numpy.
struct ScreenedPoissonSurface {
  py::array points, triangles;
  std::vector<std::pair<std::string, double>> seconds;
  double isovalue = 0;
  std::vector<std::size_t> unknowns, iterations;
};

}  // namespace

void bind_pointcloud(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "pointcloud",
      "Point clouds: k-d tree queries, normals, filters and Poisson reconstruction (shapekit.pointcloud).");
  py::class_<PyKdTree>(m, "KdTree")
      .def(py::init<PointArray>(), py::arg("points"))
      .def_property_readonly("size", [](const PyKdTree& t) { return t.tree->size(); })
      .def_property_readonly("points", [](const PyKdTree& t) { return t.points; })
      .def(
          "knn",
          [](const PyKdTree& t, const PointArray& queries, std::size_t k) {
            const double* q = point_data(queries, "queries");
            const auto nq = static_cast<std::size_t>(queries.shape(0));
            auto r = without_gil([&] { return t.tree->knn(q, nq, k); });
            const auto width = static_cast<py::ssize_t>(k);
            return py::make_tuple(to_numpy_rows(std::move(r.indices), width),
                                  to_numpy_rows(std::move(r.distances), width));
          },
          py::arg("queries"), py::arg("k"))
      .def(
          "radius",
          [](const PyKdTree& t, const PointArray& queries, double radius) {
            const double* q = point_data(queries, "queries");
            const auto nq = static_cast<std::size_t>(queries.shape(0));
            auto r = without_gil([&] { return t.tree->radius(q, nq, radius); });
            return py::make_tuple(to_numpy(std::move(r.neighbors.offsets)), to_numpy(std::move(r.neighbors.indices)),
                                  to_numpy(std::move(r.distances)));
          },
          py::arg("queries"), py::arg("radius"))
      .def(
          "normals_pca",
          [](const PyKdTree& t, std::size_t k) {
            return to_numpy_rows(without_gil([&] { return pointcloud::normals_pca(*t.tree, k); }), 3);
          },
          py::arg("k"))
      .def(
          "normals_jet",
          [](const PyKdTree& t, std::size_t k, int degree) {
            return to_numpy_rows(without_gil([&] { return pointcloud::normals_jet(*t.tree, k, degree); }), 3);
          },
          py::arg("k"), py::arg("degree"))
      .def(
          "oriented_normals",
          [](const PyKdTree& t, std::size_t k, int degree) {
            return to_numpy_rows(without_gil([&] { return pointcloud::oriented_normals(*t.tree, k, degree); }), 3);
          },
          py::arg("k"), py::arg("degree"))
      .def(
          "orient_normals_mst",
          [](const PyKdTree& t, const PointArray& normals, std::size_t k) {
            std::vector<double> n = copy_normals(normals, t.tree->size());
            const std::size_t flipped =
                without_gil([&] { return pointcloud::orient_normals_mst(*t.tree, n.data(), k); });
            return py::make_tuple(to_numpy_rows(std::move(n), 3), flipped);
          },
          py::arg("normals"), py::arg("k"))
      .def(
          "statistical_inliers",
          [](const PyKdTree& t, std::size_t k, double std_ratio) {
            return to_numpy(without_gil([&] { return pointcloud::statistical_inliers(*t.tree, k, std_ratio); }));
          },
          py::arg("k"), py::arg("std_ratio"))
      .def(
          "radius_inliers",
          [](const PyKdTree& t, double radius, std::size_t min_neighbors) {
            return to_numpy(without_gil([&] { return pointcloud::radius_inliers(*t.tree, radius, min_neighbors); }));
          },
          py::arg("radius"), py::arg("min_neighbors"));

  m.def(
      "orient_normals_towards",
      [](const PointArray& points, const PointArray& normals, std::array<double, 3> viewpoint) {
        const double* xyz = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        std::vector<double> out = copy_normals(normals, n);
        const std::size_t flipped =
            without_gil([&] { return pointcloud::orient_normals_towards(xyz, n, out.data(), viewpoint.data()); });
        return py::make_tuple(to_numpy_rows(std::move(out), 3), flipped);
      },
      py::arg("points"), py::arg("normals"), py::arg("viewpoint"));
  m.def(
      "voxel_downsample",
      [](const PointArray& points, double voxel_size) {
        const double* xyz = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        auto g = without_gil([&] { return pointcloud::voxel_downsample(xyz, n, voxel_size); });
        return py::make_tuple(to_numpy_rows(std::move(g.centroids), 3), to_numpy(std::move(g.cell_of_point)),
                              to_numpy(std::move(g.counts)));
      },
      py::arg("points"), py::arg("voxel_size"));
  m.def(
      "sample_elimination",
      [](const PointArray& points, std::size_t target, double area) {
        const double* xyz = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        return to_numpy(without_gil([&] { return pointcloud::sample_elimination(xyz, n, target, area); }));
      },
      py::arg("points"), py::arg("target"), py::arg("area"));
  py::class_<ScreenedPoissonSurface>(m, "ScreenedPoissonResult",
                                     "A screened Poisson surface: points (v, 3) float64, triangles (t, 3) int32; "
                                     "seconds, (phase, wall-clock seconds) in order (density, system, solve, "
                                     "contouring); the isovalue; unknowns and conjugate-gradient iterations per "
                                     "level, coarsest first.")
      .def_readonly("points", &ScreenedPoissonSurface::points)
      .def_readonly("triangles", &ScreenedPoissonSurface::triangles)
      .def_readonly("seconds", &ScreenedPoissonSurface::seconds)
      .def_readonly("isovalue", &ScreenedPoissonSurface::isovalue)
      .def_readonly("unknowns", &ScreenedPoissonSurface::unknowns)
      .def_readonly("iterations", &ScreenedPoissonSurface::iterations);
  m.def(
      "screened_poisson_reconstruction",
      [](const PointArray& points, const PointArray& normals, int depth, double screening, double scale,
         double samples_per_node, bool density_weights, int band_cells, int band_iterations, double noise_cells,
         int smoothing) {
        const double* xyz = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        const double* nrm = normals_data(normals, n);
        auto options = screened_options(depth, screening, scale, samples_per_node, density_weights, band_cells,
                                        band_iterations, smoothing);
        options.noise_cells = noise_cells;
        auto result = without_gil([&] { return poisson::screened_poisson(xyz, nrm, n, options); });
        ScreenedPoissonSurface out;
        out.points = to_numpy_rows(std::move(result.surface.points), 3);
        out.triangles = to_numpy_rows(std::move(result.surface.triangles), 3);
        out.seconds = std::move(result.seconds);
        out.isovalue = result.isovalue;
        out.unknowns = std::move(result.unknowns);
        out.iterations = std::move(result.iterations);
        return out;
      },
      py::arg("points"), py::arg("normals"), py::arg("depth") = 8, py::arg("screening") = 4.0, py::arg("scale") = 1.1,
      py::arg("samples_per_node") = 0.15, py::arg("density_weights") = true, py::arg("band_cells") = 3,
      py::arg("band_iterations") = 10, py::arg("noise_cells") = 0.35, py::arg("smoothing") = 0);
  // The solved function on the whole finest grid (depth <= 5): (values (m, m, m), origin, cell, isovalue).
  m.def(
      "screened_poisson_implicit",
      [](const PointArray& points, const PointArray& normals, int depth, double screening, double scale,
         double samples_per_node, bool density_weights, int smoothing) {
        const double* xyz = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        const double* nrm = normals_data(normals, n);
        const auto options =
            screened_options(depth, screening, scale, samples_per_node, density_weights, 3, 10, smoothing);
        auto d = without_gil([&] { return poisson::screened_poisson_dense(xyz, nrm, n, options); });
        const py::ssize_t m = d.nodes;
        return py::make_tuple(to_numpy(std::move(d.values), {m, m, m}), d.origin, d.cell, d.isovalue);
      },
      py::arg("points"), py::arg("normals"), py::arg("depth"), py::arg("screening") = 4.0, py::arg("scale") = 1.1,
      py::arg("samples_per_node") = 0.15, py::arg("density_weights") = true, py::arg("smoothing") = 0);
  m.def(
      "read_xyz",
      [](const FilePath& path) {
        auto d = without_gil([&] { return pointcloud::read_xyz(path.value); });
        py::object normals = py::none();
        if (!d.normals.empty()) normals = to_numpy_rows(std::move(d.normals), 3);
        return py::make_tuple(to_numpy_rows(std::move(d.points), 3), normals);
      },
      py::arg("path"));
  m.def(
      "write_xyz",
      [](const FilePath& path, const PointArray& points, std::optional<PointArray> normals) {
        const double* xyz = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        const double* nrm = nullptr;
        if (normals) {
          nrm = point_data(*normals, "normals");
          if (static_cast<std::size_t>(normals->shape(0)) != n)
            throw InvalidInput("normals and points differ in length");
        }
        without_gil([&] { pointcloud::write_xyz(path.value, xyz, nrm, n); });
      },
      py::arg("path"), py::arg("points"), py::arg("normals") = py::none());
}

}  // namespace shapekit::bindings
