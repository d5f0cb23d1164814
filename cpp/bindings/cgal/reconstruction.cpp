// Surface reconstruction from point clouds on CGAL (part of the GPL _cgal module).
#include "shapekit/reconstruction.hpp"

#include "cgal_bindings.hpp"
#include "numpy_util.hpp"

#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;
using namespace shapekit;
using namespace shapekit::bindings;

namespace {
py::tuple mesh_to_numpy(csg::MeshArrays&& out) {
  return py::make_tuple(to_numpy_rows(std::move(out.points), 3), csr_to_numpy(std::move(out.faces)));
}

// poisson_reconstruction's result, the arrays already numpy.
struct PoissonSurface {
  py::array points, face_offsets, face_indices;
  std::vector<std::pair<std::string, double>> seconds;
  std::size_t solver_iterations = 0, triangulation_vertices = 0;
  double average_spacing = 0;
  std::optional<double> voxel_size;
};
}  // namespace

void shapekit::bindings::bind_reconstruction(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "reconstruction", "Surface reconstruction from point clouds (shapekit.pointcloud.PointCloud.reconstruct).");
  py::class_<PoissonSurface>(m, "PoissonResult",
                             "A Poisson surface: points (v, 3) float64, faces in CSR form (face_offsets, "
                             "face_indices, int32); seconds, (phase, wall-clock seconds) in order (spacing, "
                             "refinement, assembly, solve, contouring); the conjugate-gradient iterations, the "
                             "Delaunay triangulation's vertex count, the average spacing used (world units) and "
                             "the marching-cubes voxel size (None for the surface mesher).")
      .def_readonly("points", &PoissonSurface::points)
      .def_readonly("face_offsets", &PoissonSurface::face_offsets)
      .def_readonly("face_indices", &PoissonSurface::face_indices)
      .def_readonly("seconds", &PoissonSurface::seconds)
      .def_readonly("solver_iterations", &PoissonSurface::solver_iterations)
      .def_readonly("triangulation_vertices", &PoissonSurface::triangulation_vertices)
      .def_readonly("average_spacing", &PoissonSurface::average_spacing)
      .def_readonly("voxel_size", &PoissonSurface::voxel_size);
  m.def(
      "poisson_reconstruction",
      [](const PointArray& points, const PointArray& normals, double spacing, const std::string& mesher,
         double voxel_size, double solver_tolerance) {
        const double* xyz = point_data(points, "points");
        const double* nrm = point_data(normals, "normals");
        const auto n = static_cast<std::size_t>(points.shape(0));
        if (normals.shape(0) != points.shape(0)) throw InvalidInput("normals and points differ in length");
        reconstruction::PoissonOptions options;
        options.spacing = spacing;
        if (mesher == "marching_cubes")
          options.mesher = reconstruction::PoissonMesher::marching_cubes;
        else if (mesher == "surface_mesher")
          options.mesher = reconstruction::PoissonMesher::surface_mesher;
        else
          throw InvalidInput("mesher must be 'marching_cubes' or 'surface_mesher', got '" + mesher + "'");
        options.voxel_size = voxel_size;
        options.solver_tolerance = solver_tolerance;
        auto result = without_gil([&] { return reconstruction::poisson(xyz, nrm, n, options); });
        PoissonSurface out;
        out.points = to_numpy_rows(std::move(result.mesh.points), 3);
        out.face_offsets = to_numpy(std::move(result.mesh.faces.offsets));
        out.face_indices = to_numpy(std::move(result.mesh.faces.indices));
        out.seconds = std::move(result.seconds);
        out.solver_iterations = result.solver_iterations;
        out.triangulation_vertices = result.triangulation_vertices;
        out.average_spacing = result.spacing;
        if (result.voxel_size > 0) out.voxel_size = result.voxel_size;
        return out;
      },
      py::arg("points"), py::arg("normals"), py::arg("spacing") = 0.0, py::arg("mesher") = "marching_cubes",
      py::arg("voxel_size") = 0.0, py::arg("solver_tolerance") = 1e-6);
  m.def(
      "advancing_front_reconstruction",
      [](const PointArray& points, double radius_ratio_bound, double beta) {
        const double* xyz = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        return mesh_to_numpy(
            without_gil([&] { return reconstruction::advancing_front(xyz, n, radius_ratio_bound, beta); }));
      },
      py::arg("points"), py::arg("radius_ratio_bound") = 5.0, py::arg("beta") = 0.52);
}
