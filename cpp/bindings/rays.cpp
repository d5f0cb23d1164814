// Bindings of shapekit::RayScene. Ray batches are borrowed from numpy (float32 as is, anything
// else as float64); every query releases the GIL; results are written straight into numpy.
#include "shapekit/rays.hpp"

#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using F32Array = py::array_t<float, py::array::c_style | py::array::forcecast>;
using F64Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Keeps the borrowed (or converted) arrays alive while the batch points into them.
struct BatchHolder {
  py::object origins, directions, tnear, tfar;
  RayBatch batch;
};

py::ssize_t rows_of(const py::array& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InvalidInput(std::string(name) + " must have shape (n, 3), got " +
                       (a.ndim() == 2 ? "(" + std::to_string(a.shape(0)) + ", " + std::to_string(a.shape(1)) + ")"
                                      : "ndim " + std::to_string(a.ndim())));
  return a.shape(0);
}

void set_limit(const py::object& value, py::ssize_t n, const char* name, double fallback, py::object& keep,
               const double*& ptr, double& scalar) {
  ptr = nullptr;
  scalar = fallback;
  if (value.is_none()) return;
  F64Array a = F64Array::ensure(value);
  if (!a) throw InvalidInput(std::string(name) + " must be a number or an array of numbers");
  if (a.ndim() == 0) {
    scalar = *a.data();
    return;
  }
  if (a.ndim() != 1 || a.shape(0) != n)
    throw InvalidInput(std::string(name) + " must be a scalar or have shape (" + std::to_string(n) + ",), got ndim " +
                       std::to_string(a.ndim()) + " size " + std::to_string(a.size()));
  keep = a;
  ptr = a.data();
}

BatchHolder make_batch(const py::object& origins, const py::object& directions, const py::object& tnear,
                       const py::object& tfar) {
  BatchHolder h;
  py::array o = py::array::ensure(origins), d = py::array::ensure(directions);
  if (!o || !d) throw InvalidInput("origins and directions must be array-like");
  const py::ssize_t n = rows_of(o, "origins");
  if (rows_of(d, "directions") != n)
    throw InvalidInput("origins has " + std::to_string(n) + " rows but directions has " + std::to_string(d.shape(0)));
  const bool f32 = o.dtype().is(py::dtype::of<float>()) && d.dtype().is(py::dtype::of<float>());
  if (f32) {
    F32Array of = F32Array::ensure(o), df = F32Array::ensure(d);
    h.batch.origins_f = of.data();
    h.batch.directions_f = df.data();
    h.origins = of;
    h.directions = df;
  } else {
    F64Array od = F64Array::ensure(o), dd = F64Array::ensure(d);
    if (!od || !dd) throw InvalidInput("origins and directions must be numeric");
    h.batch.origins_d = od.data();
    h.batch.directions_d = dd.data();
    h.origins = od;
    h.directions = dd;
  }
  h.batch.n = static_cast<std::size_t>(n);
  set_limit(tnear, n, "tnear", 0.0, h.tnear, h.batch.tnear, h.batch.tnear_value);
  set_limit(tfar, n, "tfar", INFINITY, h.tfar, h.batch.tfar, h.batch.tfar_value);
  return h;
}

BuildQuality parse_quality(const std::string& q) {
  if (q == "low") return BuildQuality::Low;
  if (q == "medium") return BuildQuality::Medium;
  if (q == "high") return BuildQuality::High;
  throw InvalidInput("quality must be 'low', 'medium' or 'high', got '" + q + "'");
}

// An optional 4x4 transform argument: its 16 doubles (kept alive by `holder`), null for None.
const double* optional_matrix4(const py::object& transform, F64Array& holder) {
  if (transform.is_none()) return nullptr;
  holder = F64Array::ensure(transform);
  if (!holder || holder.ndim() != 2 || holder.shape(0) != 4 || holder.shape(1) != 4)
    throw InvalidInput("a transform must be a 4x4 matrix");
  return holder.data();
}

const double* vec3(const PointArray& a, const char* name) {
  if (a.size() != 3) throw InvalidInput(std::string(name) + " must have 3 entries");
  return a.data();
}

// RayScene.intersect's result as Python receives it (_core.rays.Hits): t always, the other
// fields only when asked for (else None).
struct FirstHits {
  py::array_t<double> t;
  std::optional<py::array_t<Index>> mesh_id, face_id, triangle;
  std::optional<py::array_t<float>> u, v, normal;
};

}  // namespace

void bind_rays(py::module_& parent) {
  py::module_ m = parent.def_submodule("rays", "Ray queries on Embree (shapekit.rays).");
  py::class_<FirstHits>(m, "Hits",
                        "First hits of N rays: t (N,) float64, inf on a miss; mesh_id, face_id, triangle (N,) int32, "
                        "u, v (N,) float32 and normal (N, 3) float32 where asked for, else None.")
      .def_readonly("t", &FirstHits::t)
      .def_readonly("mesh_id", &FirstHits::mesh_id)
      .def_readonly("face_id", &FirstHits::face_id)
      .def_readonly("triangle", &FirstHits::triangle)
      .def_readonly("u", &FirstHits::u)
      .def_readonly("v", &FirstHits::v)
      .def_readonly("normal", &FirstHits::normal);
  py::class_<RayScene>(m, "RayScene")
      .def(py::init(
               [](const std::string& quality, bool robust) { return new RayScene(parse_quality(quality), robust); }),
           py::arg("quality") = "medium", py::arg("robust") = true)
      .def(
          "add_mesh",
          [](RayScene& s, const PointArray& points, const IndexArray& offsets, const IndexArray& indices,
             const py::object& transform) {
            const double* xyz = point_data(points);
            const FaceListView faces = face_view(offsets, indices);
            F64Array holder;
            const double* xf = optional_matrix4(transform, holder);
            const auto n = static_cast<std::size_t>(points.shape(0));
            py::gil_scoped_release release;
            return s.add_mesh(xyz, n, faces, xf);
          },
          py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("transform") = py::none())
      // Every modification releases the GIL: it waits for queries running in other threads.
      .def(
          "add_sphere",
          [](RayScene& s, const PointArray& center, double radius) {
            const double* xyz = vec3(center, "center");
            py::gil_scoped_release release;
            return s.add_sphere(xyz, radius);
          },
          py::arg("center"), py::arg("radius"))
      .def(
          "add_quadric",
          [](RayScene& s, const PointArray& q, const PointArray& lo, const PointArray& hi,
             const py::object& transform) {
            if (q.size() != 10)
              throw InvalidInput("a quadric needs 10 coefficients A..J, got " + std::to_string(q.size()));
            F64Array holder;
            const double* xf = optional_matrix4(transform, holder);
            const double *lower = vec3(lo, "lower bound"), *upper = vec3(hi, "upper bound");
            py::gil_scoped_release release;
            return s.add_quadric(q.data(), lower, upper, xf);
          },
          py::arg("coefficients"), py::arg("lower"), py::arg("upper"), py::arg("transform") = py::none())
      .def(
          "update_mesh",
          [](RayScene& s, Index shape, const PointArray& points) {
            const double* xyz = point_data(points);
            const auto n = static_cast<std::size_t>(points.shape(0));
            py::gil_scoped_release release;
            s.update_mesh(shape, xyz, n);
          },
          py::arg("shape"), py::arg("points"))
      .def("commit",
           [](RayScene& s) {
             py::gil_scoped_release release;
             s.commit();
           })
      .def_property_readonly("n_shapes", &RayScene::n_shapes)
      .def(
          "intersect",
          [](RayScene& s, const py::object& origins, const py::object& directions, const py::object& tnear,
             const py::object& tfar, int packet, const std::vector<std::string>& fields) {
            BatchHolder h = make_batch(origins, directions, tnear, tfar);
            const auto n = static_cast<py::ssize_t>(h.batch.n);
            // Only the outputs asked for are allocated and written (t always): each costs a
            // pass over fresh memory.
            FirstHits d;
            HitArrays out;
            d.t = py::array_t<double>(n);
            out.t = d.t.mutable_data();
            for (const std::string& f : fields) {
              if (f == "t") continue;
              if (f == "mesh_id" || f == "face_id" || f == "triangle") {
                auto& a = f == "mesh_id" ? d.mesh_id : f == "face_id" ? d.face_id : d.triangle;
                a = py::array_t<Index>(n);
                (f == "mesh_id" ? out.shape : f == "face_id" ? out.face : out.triangle) = a->mutable_data();
              } else if (f == "u" || f == "v") {
                auto& a = f == "u" ? d.u : d.v;
                a = py::array_t<float>(n);
                (f == "u" ? out.u : out.v) = a->mutable_data();
              } else if (f == "normal") {
                d.normal = py::array_t<float>({n, py::ssize_t{3}});
                out.normal = d.normal->mutable_data();
              } else {
                throw InvalidInput("unknown hit field '" + f + "' (t, mesh_id, face_id, triangle, u, v, normal)");
              }
            }
            // The hit point (origin + t * direction) is left to the facade, computed on access.
            {
              py::gil_scoped_release release;
              s.commit();
              s.intersect(h.batch, out, packet);
            }
            return d;
          },
          py::arg("origins"), py::arg("directions"), py::arg("tnear") = py::none(), py::arg("tfar") = py::none(),
          py::arg("packet") = 0,
          py::arg("fields") = std::vector<std::string>{"mesh_id", "face_id", "triangle", "u", "v", "normal"})
      .def(
          "occluded",
          [](RayScene& s, const py::object& origins, const py::object& directions, const py::object& tnear,
             const py::object& tfar, int packet) {
            BatchHolder h = make_batch(origins, directions, tnear, tfar);
            py::array_t<bool> out(static_cast<py::ssize_t>(h.batch.n));
            auto* p = reinterpret_cast<std::uint8_t*>(out.mutable_data());
            {
              py::gil_scoped_release release;
              s.commit();
              s.occluded(h.batch, p, packet);
            }
            return out;
          },
          py::arg("origins"), py::arg("directions"), py::arg("tnear") = py::none(), py::arg("tfar") = py::none(),
          py::arg("packet") = 0)
      .def(
          "all_hits",
          [](RayScene& s, const py::object& origins, const py::object& directions, const py::object& tnear,
             const py::object& tfar) {
            BatchHolder h = make_batch(origins, directions, tnear, tfar);
            AllHits hits;
            {
              py::gil_scoped_release release;
              s.commit();
              hits = s.all_hits(h.batch);
            }
            return py::make_tuple(to_numpy(std::move(hits.offsets)), to_numpy(std::move(hits.t)),
                                  to_numpy(std::move(hits.shape)), to_numpy(std::move(hits.face)));
          },
          py::arg("origins"), py::arg("directions"), py::arg("tnear") = py::none(), py::arg("tfar") = py::none())
      .def(
          "contains",
          [](RayScene& s, const PointArray& points, int n_directions, Index shape, const std::string& method) {
            RayScene::ContainsMethod how;
            if (method == "vote")
              how = RayScene::ContainsMethod::Vote;
            else if (method == "vote+winding")
              how = RayScene::ContainsMethod::VoteThenWinding;
            else if (method == "winding")
              how = RayScene::ContainsMethod::WindingNumber;
            else
              throw InvalidInput("method must be 'vote', 'vote+winding' or 'winding', got '" + method + "'");
            const double* xyz = point_data(points, "points");
            const auto n = static_cast<py::ssize_t>(points.shape(0));
            py::array_t<bool> out(n);
            auto* p = reinterpret_cast<std::uint8_t*>(out.mutable_data());
            {
              py::gil_scoped_release release;
              s.commit();
              s.contains(xyz, static_cast<std::size_t>(n), n_directions, shape, p, how);
            }
            return out;
          },
          py::arg("points"), py::arg("n_directions") = 3, py::arg("shape") = -1, py::arg("method") = "vote+winding")
      .def(
          "winding_number",
          [](RayScene& s, const PointArray& points, Index shape) {
            const double* xyz = point_data(points, "points");
            const auto n = static_cast<py::ssize_t>(points.shape(0));
            py::array_t<double> out(n);
            double* w = out.mutable_data();
            {
              py::gil_scoped_release release;
              s.commit();
              s.winding_number(xyz, static_cast<std::size_t>(n), shape, w);
            }
            return out;
          },
          py::arg("points"), py::arg("shape") = -1)
      .def(
          "closest_point",
          [](RayScene& s, const PointArray& points) {
            const double* xyz = point_data(points, "points");
            const auto n = static_cast<py::ssize_t>(points.shape(0));
            py::array_t<double> point({n, py::ssize_t{3}}), distance(n);
            py::array_t<Index> shape(n), face(n);
            ClosestPoints out;
            out.point = point.mutable_data();
            out.shape = shape.mutable_data();
            out.face = face.mutable_data();
            out.distance = distance.mutable_data();
            {
              py::gil_scoped_release release;
              s.commit();
              s.closest_point(xyz, static_cast<std::size_t>(n), out);
            }
            return py::make_tuple(point, shape, face, distance);
          },
          py::arg("points"))
      .def(
          "signed_distance_lattice",
          [](RayScene& s, std::array<double, 3> origin, double spacing, std::array<std::int64_t, 3> dims, Index shape) {
            for (std::int64_t d : dims)
              if (d < 0) throw InvalidInput("lattice dimensions must be >= 0, got " + std::to_string(d));
            py::array_t<float> out({py::ssize_t(dims[0]), py::ssize_t(dims[1]), py::ssize_t(dims[2])});
            float* values = out.mutable_data();
            without_gil([&] {
              s.commit();
              s.signed_distance_lattice(origin.data(), spacing, dims.data(), shape, values);
            });
            return out;
          },
          py::arg("origin"), py::arg("spacing"), py::arg("dims"), py::arg("shape") = 0);
}

}  // namespace shapekit::bindings
