// Surface reconstruction from point clouds on CGAL (part of the GPL _cgal module).
#include "shapekit/reconstruction.hpp"

#include "cgal_bindings.hpp"
#include "numpy_util.hpp"

#include <string>

namespace py = pybind11;
using namespace shapekit;
using namespace shapekit::bindings;

namespace {
py::tuple mesh_to_numpy(csg::MeshArrays&& out) {
  return py::make_tuple(to_numpy_rows(std::move(out.points), 3), csr_to_numpy(std::move(out.faces)));
}
}  // namespace

void shapekit::bindings::bind_reconstruction(py::module_& m) {
  // Returns (points, (offsets, indices), {phase: seconds, "solver_iterations": ..., ...}).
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
        py::dict report;
        for (const auto& [phase, seconds] : result.seconds) report[py::str(phase)] = seconds;
        report["solver_iterations"] = result.solver_iterations;
        report["triangulation_vertices"] = result.triangulation_vertices;
        report["average_spacing"] = result.spacing;
        if (result.voxel_size > 0) report["voxel_size"] = result.voxel_size;
        return py::make_tuple(to_numpy_rows(std::move(result.mesh.points), 3),
                              csr_to_numpy(std::move(result.mesh.faces)), report);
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
