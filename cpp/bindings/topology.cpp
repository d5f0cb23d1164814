// Binding of shapekit::compute_topology: a Report whose attributes are exactly the fields of
// shapekit.topology.Topology, so that Python can do Topology.from_report(_core.topology.report(...)).
#include "shapekit/topology.hpp"

#include <limits>
#include <optional>
#include <pybind11/stl.h>
#include <string>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

py::array_t<std::int64_t> as_int64(const Index* first, const Index* last, std::vector<py::ssize_t> shape) {
  return to_numpy(std::vector<std::int64_t>(first, last), std::move(shape));
}

// The report as Python receives it: shapekit.topology.Topology's fields, typed, with the arrays
// already numpy (Topology.from_report reads them by name).
struct TopologyResult {
  std::size_t n_vertices, n_edges, n_faces, n_unreferenced_vertices, n_boundary_edges, n_boundary_loops;
  py::list boundary_loops;
  std::size_t n_components;
  std::int64_t euler_characteristic;
  std::optional<std::int64_t> genus;
  bool is_closed, is_edge_manifold, is_vertex_manifold;
  py::array_t<std::int64_t> nonmanifold_edges, nonmanifold_vertices;
  bool is_orientable, is_consistently_oriented;
  std::optional<double> signed_volume;
  double area;
  py::array_t<double> bbox;
};

// The loops are views into one int64 buffer that they keep alive: one allocation, not one per
// loop (a triangle soup has a loop per triangle).
py::list loops_to_numpy(const Csr& csr) {
  const std::size_t n_loops = csr.n_rows();
  auto* flat = new std::vector<std::int64_t>(csr.indices.begin(), csr.indices.end());
  const py::capsule owner(flat, [](void* p) { delete static_cast<std::vector<std::int64_t>*>(p); });
  py::list loops(n_loops);
  for (std::size_t i = 0; i < n_loops; ++i) {
    const py::ssize_t first = csr.offsets[i], size = csr.offsets[i + 1] - first;
    loops[i] = py::array_t<std::int64_t>({size}, {static_cast<py::ssize_t>(sizeof(std::int64_t))}, flat->data() + first,
                                         owner);
  }
  return loops;
}

TopologyResult to_result(TopologyReport&& r) {
  const auto& ne = r.nonmanifold_edges;
  const auto& nv = r.nonmanifold_vertices;
  return {r.n_vertices,
          r.n_edges,
          r.n_faces,
          r.n_unreferenced_vertices,
          r.n_boundary_edges,
          r.n_boundary_loops,
          loops_to_numpy(r.boundary_loops),
          r.n_components,
          r.euler_characteristic,
          r.genus,
          r.is_closed,
          r.is_edge_manifold,
          r.is_vertex_manifold,
          as_int64(ne.data(), ne.data() + ne.size(), {static_cast<py::ssize_t>(ne.size() / 2), 2}),
          as_int64(nv.data(), nv.data() + nv.size(), {static_cast<py::ssize_t>(nv.size())}),
          r.is_orientable,
          r.is_consistently_oriented,
          r.signed_volume,
          r.area,
          to_numpy(std::vector<double>(r.bbox.begin(), r.bbox.end()), {2, 3})};
}

// Face arrays as int32 without silent wrap-around: any integer dtype is accepted if its values
// fit, anything else (floats, objects) is rejected, as the Python face normalisation does.
IndexArray index_array(const py::array& given, const char* name) {
  if (given.size() == 0 || given.dtype().is(py::dtype::of<Index>())) return IndexArray::ensure(given);
  const char kind = given.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw InvalidInput(std::string(name) + " must have an integer dtype, got " +
                       py::str(given.dtype()).cast<std::string>());
  // Python ints compare exactly whatever the dtype.
  const py::object lo = given.attr("min")(), hi = given.attr("max")();
  if (lo < py::int_(std::numeric_limits<Index>::min()) || hi > py::int_(std::numeric_limits<Index>::max()))
    throw InvalidInput(std::string(name) + " has values outside the int32 range: min " +
                       py::str(lo).cast<std::string>() + ", max " + py::str(hi).cast<std::string>());
  return IndexArray::ensure(given);
}

}  // namespace

void bind_topology(py::module_& parent) {
  py::module_ m = parent.def_submodule("topology", "The topology report of a mesh as stored (shapekit.topology).");
  py::class_<TopologyResult> report(m, "Report", "The fields of shapekit.topology.Topology (see there).");
#define SHAPEKIT_FIELD(name) report.def_readonly(#name, &TopologyResult::name)
  SHAPEKIT_FIELD(n_vertices);
  SHAPEKIT_FIELD(n_edges);
  SHAPEKIT_FIELD(n_faces);
  SHAPEKIT_FIELD(n_unreferenced_vertices);
  SHAPEKIT_FIELD(n_boundary_edges);
  SHAPEKIT_FIELD(n_boundary_loops);
  SHAPEKIT_FIELD(boundary_loops);
  SHAPEKIT_FIELD(n_components);
  SHAPEKIT_FIELD(euler_characteristic);
  SHAPEKIT_FIELD(genus);
  SHAPEKIT_FIELD(is_closed);
  SHAPEKIT_FIELD(is_edge_manifold);
  SHAPEKIT_FIELD(is_vertex_manifold);
  SHAPEKIT_FIELD(nonmanifold_edges);
  SHAPEKIT_FIELD(nonmanifold_vertices);
  SHAPEKIT_FIELD(is_orientable);
  SHAPEKIT_FIELD(is_consistently_oriented);
  SHAPEKIT_FIELD(signed_volume);
  SHAPEKIT_FIELD(area);
  SHAPEKIT_FIELD(bbox);
#undef SHAPEKIT_FIELD
  m.def(
      "report",
      [](const PointArray& points, const py::array& offsets_given, const py::array& indices_given) {
        const double* xyz = point_data(points, "points");
        const IndexArray offsets = index_array(offsets_given, "offsets");
        const IndexArray indices = index_array(indices_given, "indices");
        const FaceListView faces = face_view(offsets, indices);
        const auto n = static_cast<std::size_t>(points.shape(0));
        TopologyReport report;
        {
          py::gil_scoped_release release;
          report = compute_topology(xyz, n, faces);
        }
        return to_result(std::move(report));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"),
      "Topology report of the mesh as stored: a Report with the fields of shapekit.topology.Topology.\n"
      "points (n, 3) float64; faces in CSR form (offsets (m + 1,), indices), int32.");
}

}  // namespace shapekit::bindings
