// Binding of shapekit::compute_topology: a dict whose keys are exactly the fields of
// shapekit.topology.Topology, so that Python can do Topology(**_core.topology(...)).
#include "shapekit/topology.hpp"

#include <limits>
#include <string>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

py::array_t<std::int64_t> as_int64(const Index* first, const Index* last, std::vector<py::ssize_t> shape) {
  return to_numpy(std::vector<std::int64_t>(first, last), std::move(shape));
}

py::dict report_to_dict(TopologyReport&& r) {
  py::dict d;
  d["n_vertices"] = r.n_vertices;
  d["n_edges"] = r.n_edges;
  d["n_faces"] = r.n_faces;
  d["n_unreferenced_vertices"] = r.n_unreferenced_vertices;
  d["n_boundary_edges"] = r.n_boundary_edges;
  d["n_boundary_loops"] = r.n_boundary_loops;
  // The loops are views into one int64 buffer that they keep alive: one allocation, not one per
  // loop (a triangle soup has a loop per triangle).
  const Csr& csr = r.boundary_loops;
  const std::size_t n_loops = csr.n_rows();
  auto* flat = new std::vector<std::int64_t>(csr.indices.begin(), csr.indices.end());
  const py::capsule owner(flat, [](void* p) { delete static_cast<std::vector<std::int64_t>*>(p); });
  py::list loops(n_loops);
  for (std::size_t i = 0; i < n_loops; ++i) {
    const py::ssize_t first = csr.offsets[i], size = csr.offsets[i + 1] - first;
    loops[i] = py::array_t<std::int64_t>({size}, {static_cast<py::ssize_t>(sizeof(std::int64_t))}, flat->data() + first,
                                         owner);
  }
  d["boundary_loops"] = loops;
  d["n_components"] = r.n_components;
  d["euler_characteristic"] = r.euler_characteristic;
  d["genus"] = r.genus ? py::object(py::int_(*r.genus)) : py::object(py::none());
  d["is_closed"] = r.is_closed;
  d["is_edge_manifold"] = r.is_edge_manifold;
  d["is_vertex_manifold"] = r.is_vertex_manifold;
  const auto& ne = r.nonmanifold_edges;
  d["nonmanifold_edges"] = as_int64(ne.data(), ne.data() + ne.size(), {static_cast<py::ssize_t>(ne.size() / 2), 2});
  const auto& nv = r.nonmanifold_vertices;
  d["nonmanifold_vertices"] = as_int64(nv.data(), nv.data() + nv.size(), {static_cast<py::ssize_t>(nv.size())});
  d["is_orientable"] = r.is_orientable;
  d["is_consistently_oriented"] = r.is_consistently_oriented;
  d["signed_volume"] = r.signed_volume ? py::object(py::float_(*r.signed_volume)) : py::object(py::none());
  d["area"] = r.area;
  d["bbox"] = to_numpy(std::vector<double>(r.bbox.begin(), r.bbox.end()), {2, 3});
  return d;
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
        return report_to_dict(std::move(report));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"),
      "Topology report of the mesh as stored: a dict with the fields of shapekit.topology.Topology.\n"
      "points (n, 3) float64; faces in CSR form (offsets (m + 1,), indices), int32.");
}

}  // namespace shapekit::bindings
