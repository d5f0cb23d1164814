// Bindings of shapekit/subdivision.hpp. The Python layer (shapekit.subdivision) parses the
// options and tags; here arrays are borrowed, the GIL is released and results move into numpy.
#include "shapekit/subdivision.hpp"

#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

SubdivisionScheme parse_scheme(const std::string& s) {
  if (s == "catmull-clark") return SubdivisionScheme::CatmullClark;
  if (s == "loop") return SubdivisionScheme::Loop;
  if (s == "bilinear") return SubdivisionScheme::Bilinear;
  throw InvalidInput("scheme must be 'catmull-clark', 'loop' or 'bilinear', got '" + s + "'");
}

BoundaryRule parse_boundary(const std::string& s) {
  if (s == "none") return BoundaryRule::None;
  if (s == "edge-only") return BoundaryRule::EdgeOnly;
  if (s == "edge-and-corner") return BoundaryRule::EdgeAndCorner;
  throw InvalidInput("boundary must be 'none', 'edge-only' or 'edge-and-corner', got '" + s + "'");
}

FaceVaryingRule parse_fvar(const std::string& s) {
  if (s == "none") return FaceVaryingRule::None;
  if (s == "corners-only") return FaceVaryingRule::CornersOnly;
  if (s == "corners-plus1") return FaceVaryingRule::CornersPlus1;
  if (s == "corners-plus2") return FaceVaryingRule::CornersPlus2;
  if (s == "boundaries") return FaceVaryingRule::Boundaries;
  if (s == "all") return FaceVaryingRule::All;
  throw InvalidInput(
      "face_varying must be 'none', 'corners-only', 'corners-plus1', 'corners-plus2', 'boundaries' "
      "or 'all', got '" +
      s + "'");
}

struct Args {
  SubdivisionInput input;
  SubdivisionOptions options;
};

// Borrows every array (the py::array objects stay alive in the caller's frame).
Args make_args(const PointArray& points, const IndexArray& offsets, const IndexArray& indices,
               const std::string& scheme, int levels, const std::string& boundary, const std::string& face_varying,
               const std::string& triangle_rule, const std::string& crease_method, const IndexArray& crease_vertices,
               const FloatArray& crease_sharpness, const IndexArray& corner_vertices,
               const FloatArray& corner_sharpness, const IndexArray& holes,
               const std::optional<PointArray>& vertex_data, const std::optional<IndexArray>& fvar_indices,
               const std::optional<PointArray>& fvar_values) {
  Args a;
  a.input.points = point_data(points);
  a.input.n_vertices = static_cast<std::size_t>(points.shape(0));
  a.input.faces = face_view(offsets, indices);
  if (vertex_data) {
    if (vertex_data->ndim() != 2 || vertex_data->shape(0) != points.shape(0))
      throw InvalidInput("vertex data must have shape (n_vertices, k)");
    a.input.vertex_data = vertex_data->data();
    a.input.vertex_width = static_cast<std::size_t>(vertex_data->shape(1));
  }
  if (fvar_indices && fvar_values) {
    if (fvar_indices->ndim() != 1 || static_cast<std::size_t>(fvar_indices->size()) != a.input.faces.n_corners())
      throw InvalidInput("face-varying indices need one entry per face corner");
    if (fvar_values->ndim() != 2) throw InvalidInput("face-varying values must have shape (n_values, k)");
    a.input.fvar_indices = fvar_indices->data();
    a.input.fvar_values = fvar_values->data();
    a.input.n_fvar_values = static_cast<std::size_t>(fvar_values->shape(0));
    a.input.fvar_width = static_cast<std::size_t>(fvar_values->shape(1));
  }
  SubdivisionOptions& o = a.options;
  o.scheme = parse_scheme(scheme);
  o.levels = levels;
  o.boundary = parse_boundary(boundary);
  o.face_varying = parse_fvar(face_varying);
  if (triangle_rule != "catmark" && triangle_rule != "smooth")
    throw InvalidInput("triangle_rule must be 'catmark' or 'smooth', got '" + triangle_rule + "'");
  o.triangle_rule = triangle_rule == "smooth" ? TriangleRule::Smooth : TriangleRule::Catmark;
  if (crease_method != "uniform" && crease_method != "chaikin")
    throw InvalidInput("crease_method must be 'uniform' or 'chaikin', got '" + crease_method + "'");
  o.crease_method = crease_method == "chaikin" ? CreaseMethod::Chaikin : CreaseMethod::Uniform;
  if (crease_vertices.size() != 2 * crease_sharpness.size())
    throw InvalidInput("creases need 2 vertices per sharpness value");
  o.crease_vertices = crease_vertices.data();
  o.crease_sharpness = crease_sharpness.data();
  o.n_creases = static_cast<std::size_t>(crease_sharpness.size());
  if (corner_vertices.size() != corner_sharpness.size()) throw InvalidInput("corners need one sharpness per vertex");
  o.corner_vertices = corner_vertices.data();
  o.corner_sharpness = corner_sharpness.data();
  o.n_corners = static_cast<std::size_t>(corner_sharpness.size());
  o.holes = holes.data();
  o.n_holes = static_cast<std::size_t>(holes.size());
  return a;
}

// A refinement as Python receives it (_core.subdivision.Result): the arrays, each optional one
// None when the call did not ask for it.
struct Refinement {
  py::array_t<double> vertices;
  py::array_t<Index> face_offsets, face_indices;
  std::optional<py::array_t<double>> vertex_data;
  std::optional<py::array_t<Index>> fvar_indices;
  std::optional<py::array_t<double>> fvar_values, limit_points, limit_du, limit_dv;
};

Refinement to_result(SubdivisionResult&& r, std::size_t vertex_width, std::size_t fvar_width, bool limit) {
  Refinement out;
  out.face_offsets = to_numpy(std::move(r.faces.offsets));
  out.face_indices = to_numpy(std::move(r.faces.indices));
  out.vertices = to_numpy_rows(std::move(r.points), 3);
  if (vertex_width) out.vertex_data = to_numpy_rows(std::move(r.vertex_data), static_cast<py::ssize_t>(vertex_width));
  if (fvar_width) {
    out.fvar_indices = to_numpy(std::move(r.fvar_indices));
    out.fvar_values = to_numpy_rows(std::move(r.fvar_values), static_cast<py::ssize_t>(fvar_width));
  }
  if (limit) {
    out.limit_points = to_numpy_rows(std::move(r.limit_points), 3);
    out.limit_du = to_numpy_rows(std::move(r.limit_du), 3);
    out.limit_dv = to_numpy_rows(std::move(r.limit_dv), 3);
  }
  return out;
}

#define SHAPEKIT_SUBDIVISION_ARGS                                                                       \
  py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("scheme"), py::arg("levels"),      \
      py::arg("boundary"), py::arg("face_varying"), py::arg("triangle_rule"), py::arg("crease_method"), \
      py::arg("crease_vertices"), py::arg("crease_sharpness"), py::arg("corner_vertices"),              \
      py::arg("corner_sharpness"), py::arg("holes"),                                                    \
      py::arg("vertex_data") = py::none(), py::arg("fvar_indices") = py::none(), py::arg("fvar_values") = py::none()

}  // namespace

void bind_subdivision(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "subdivision", "Uniform subdivision and limit evaluation on OpenSubdiv (shapekit.subdivision).");
  py::class_<Refinement>(m, "Result",
                         "A refined mesh: vertices (n, 3) float64, faces in CSR form (face_offsets, face_indices, "
                         "int32); vertex_data (n, k), fvar_indices / fvar_values and the limit_points / limit_du / "
                         "limit_dv (n, 3) are None unless asked for.")
      .def_readonly("vertices", &Refinement::vertices)
      .def_readonly("face_offsets", &Refinement::face_offsets)
      .def_readonly("face_indices", &Refinement::face_indices)
      .def_readonly("vertex_data", &Refinement::vertex_data)
      .def_readonly("fvar_indices", &Refinement::fvar_indices)
      .def_readonly("fvar_values", &Refinement::fvar_values)
      .def_readonly("limit_points", &Refinement::limit_points)
      .def_readonly("limit_du", &Refinement::limit_du)
      .def_readonly("limit_dv", &Refinement::limit_dv);
  m.def(
      "subdivide",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, const std::string& scheme,
         int levels, const std::string& boundary, const std::string& face_varying, const std::string& triangle_rule,
         const std::string& crease_method, const IndexArray& crease_vertices, const FloatArray& crease_sharpness,
         const IndexArray& corner_vertices, const FloatArray& corner_sharpness, const IndexArray& holes,
         const std::optional<PointArray>& vertex_data, const std::optional<IndexArray>& fvar_indices,
         const std::optional<PointArray>& fvar_values, bool limit) {
        Args a = make_args(points, offsets, indices, scheme, levels, boundary, face_varying, triangle_rule,
                           crease_method, crease_vertices, crease_sharpness, corner_vertices, corner_sharpness, holes,
                           vertex_data, fvar_indices, fvar_values);
        SubdivisionResult r =
            without_gil([&] { return limit ? subdivide_limit(a.input, a.options) : subdivide(a.input, a.options); });
        return to_result(std::move(r), a.input.vertex_width, a.input.fvar_indices ? a.input.fvar_width : 0, limit);
      },
      SHAPEKIT_SUBDIVISION_ARGS, py::arg("limit") = false,
      "Uniform subdivision on OpenSubdiv Far (use shapekit.subdivide).");

  m.def(
      "evaluate_limit",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, const std::string& scheme,
         const std::string& boundary, const std::string& face_varying, const std::string& triangle_rule,
         const std::string& crease_method, const IndexArray& crease_vertices, const FloatArray& crease_sharpness,
         const IndexArray& corner_vertices, const FloatArray& corner_sharpness, const IndexArray& holes,
         const IndexArray& faces, const py::object& subfaces, const PointArray& uv, int isolation_level) {
        Args a = make_args(points, offsets, indices, scheme, 0, boundary, face_varying, triangle_rule, crease_method,
                           crease_vertices, crease_sharpness, corner_vertices, corner_sharpness, holes, std::nullopt,
                           std::nullopt, std::nullopt);
        if (faces.ndim() != 1 || uv.ndim() != 2 || uv.shape(1) != 2 || uv.shape(0) != faces.shape(0))
          throw InvalidInput("faces must have shape (q,) and uv shape (q, 2)");
        IndexArray sub;
        if (!subfaces.is_none()) {
          sub = IndexArray::ensure(subfaces);
          if (!sub || sub.ndim() != 1 || sub.shape(0) != faces.shape(0))
            throw InvalidInput("subfaces must have shape (q,), one per query");
        }
        LimitEvaluation r;
        {
          py::gil_scoped_release release;
          r = evaluate_limit(a.input, a.options, faces.data(), subfaces.is_none() ? nullptr : sub.data(), uv.data(),
                             static_cast<std::size_t>(faces.size()), isolation_level);
        }
        return py::make_tuple(to_numpy_rows(std::move(r.points), 3), to_numpy_rows(std::move(r.du), 3),
                              to_numpy_rows(std::move(r.dv), 3));
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("scheme"), py::arg("boundary"),
      py::arg("face_varying"), py::arg("triangle_rule"), py::arg("crease_method"), py::arg("crease_vertices"),
      py::arg("crease_sharpness"), py::arg("corner_vertices"), py::arg("corner_sharpness"), py::arg("holes"),
      py::arg("faces"), py::arg("subfaces"), py::arg("uv"), py::arg("isolation_level") = 6,
      "Limit surface positions and derivatives at (face, u, v) (use shapekit.subdivision.evaluate_limit).");

  m.def(
      "subdivide_extra",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, const std::string& scheme,
         int levels) {
        const double* xyz = point_data(points);
        const FaceListView faces = face_view(offsets, indices);
        ExtraScheme s;
        if (scheme == "midpoint")
          s = ExtraScheme::Midpoint;
        else if (scheme == "sqrt3")
          s = ExtraScheme::Sqrt3;
        else if (scheme == "butterfly")
          s = ExtraScheme::Butterfly;
        else if (scheme == "doo-sabin")
          s = ExtraScheme::DooSabin;
        else
          throw InvalidInput("scheme must be 'midpoint', 'sqrt3', 'butterfly' or 'doo-sabin', got '" + scheme + "'");
        SubdivisionResult r = without_gil(
            [&] { return subdivide_extra(xyz, static_cast<std::size_t>(points.shape(0)), faces, s, levels); });
        return to_result(std::move(r), 0, 0, false);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("scheme"), py::arg("levels"));

  m.def(
      "estimate_subdivided_faces",
      [](const IndexArray& offsets, const IndexArray& indices, const std::string& scheme, int levels) {
        return estimate_subdivided_faces(face_view(offsets, indices), parse_scheme(scheme), levels);
      },
      py::arg("offsets"), py::arg("indices"), py::arg("scheme"), py::arg("levels"));
}

}  // namespace shapekit::bindings
