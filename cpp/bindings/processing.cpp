// Bindings of shapekit/processing.hpp as the submodule _core.processing. The functions take the
// mesh's own HalfEdgeMesh (no rebuild), release the GIL and return numpy arrays.
#include "shapekit/processing.hpp"

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

processing::DecimaterKind decimater_kind(const std::string& method) {
  using processing::DecimaterKind;
  if (method == "quadric") return DecimaterKind::Quadric;
  if (method == "openmesh" || method == "heap") return DecimaterKind::Heap;
  if (method == "multiple-choice") return DecimaterKind::MultipleChoice;
  throw InvalidInput("method must be 'quadric', 'openmesh' or 'multiple-choice', got '" + method + "'");
}

}  // namespace

void bind_processing(py::module_& parent) {
  using namespace processing;
  py::module_ m = parent.def_submodule("processing", "Decimation and smoothing (shapekit/processing.hpp).");

  m.def(
      "minimum_face_count",
      [](const HalfEdgeMesh& mesh, bool lock_boundary) {
        return without_gil([&] { return minimum_face_count(mesh, lock_boundary); });
      },
      py::arg("mesh"), py::arg("lock_boundary"));

  m.def(
      "decimate_levels",
      [](const HalfEdgeMesh& mesh, const std::vector<std::size_t>& targets, double max_error, bool lock_boundary,
         double feature_angle, double max_normal_deviation, double min_aspect_ratio, const std::string& method,
         std::size_t random_samples, bool parallel) {
        DecimateOptions o;
        o.max_error = max_error;
        o.lock_boundary = lock_boundary;
        o.feature_angle = feature_angle;
        o.max_normal_deviation = max_normal_deviation;
        o.min_aspect_ratio = min_aspect_ratio;
        o.kind = decimater_kind(method);
        o.random_samples = random_samples;
        o.parallel = parallel;
        std::size_t minimum = 0;
        std::vector<DecimatedLevel> levels = without_gil([&] { return decimate_levels(mesh, targets, o, &minimum); });
        py::list out;
        for (DecimatedLevel& level : levels)
          out.append(py::make_tuple(to_numpy_rows(std::move(level.points), 3),
                                    to_numpy_rows(std::move(level.triangles), 3),
                                    to_numpy(std::move(level.source_vertex)), level.reached_target));
        return py::make_tuple(minimum, out);  // the minimum face count, then the levels
      },
      py::arg("mesh"), py::arg("targets"), py::arg("max_error"), py::arg("lock_boundary"), py::arg("feature_angle"),
      py::arg("max_normal_deviation"), py::arg("min_aspect_ratio"), py::arg("method"), py::arg("random_samples"),
      py::arg("parallel") = true);

  // The first `count` collapses of the quadric decimator: (kept, removed) pairs, costs and positions.
  m.def(
      "quadric_collapse_trace",
      [](const HalfEdgeMesh& mesh, std::size_t count, double max_error, bool lock_boundary, double feature_angle,
         double max_normal_deviation) {
        DecimateOptions o;
        o.max_error = max_error;
        o.lock_boundary = lock_boundary;
        o.feature_angle = feature_angle;
        o.max_normal_deviation = max_normal_deviation;
        std::vector<CollapseRecord> trace = without_gil([&] { return quadric_collapse_trace(mesh, count, o); });
        std::vector<Index> pairs;
        std::vector<double> costs, positions;
        for (const CollapseRecord& r : trace) {
          pairs.insert(pairs.end(), {r.kept, r.removed});
          costs.push_back(r.cost);
          positions.insert(positions.end(), r.position, r.position + 3);
        }
        return py::make_tuple(to_numpy_rows(std::move(pairs), 2), to_numpy(std::move(costs)),
                              to_numpy_rows(std::move(positions), 3));
      },
      py::arg("mesh"), py::arg("count"), py::arg("max_error"), py::arg("lock_boundary"), py::arg("feature_angle"),
      py::arg("max_normal_deviation"));

  m.def(
      "smooth",
      [](const HalfEdgeMesh& mesh, int iterations, double lambda, double mu, const std::string& weights,
         bool fix_boundary) {
        SmoothOptions o;
        o.iterations = iterations;
        o.lambda = lambda;
        o.mu = mu;
        if (weights == "uniform")
          o.weights = LaplacianWeights::Uniform;
        else if (weights == "cotangent")
          o.weights = LaplacianWeights::Cotangent;
        else
          throw InvalidInput("weights must be 'uniform' or 'cotangent', got '" + weights + "'");
        o.fix_boundary = fix_boundary;
        return to_numpy_rows(without_gil([&] { return smooth(mesh, o); }), 3);
      },
      py::arg("mesh"), py::arg("iterations"), py::arg("lambda_"), py::arg("mu"), py::arg("weights"),
      py::arg("fix_boundary"));
}

}  // namespace shapekit::bindings
