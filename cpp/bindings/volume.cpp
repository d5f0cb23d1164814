// Bindings of shapekit::Volume (sparse OpenVDB float, bool and uint8 grids) and marching
// cubes. Heavy calls release the GIL.
#include "shapekit/volume.hpp"

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using Int32Array = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>;
using ByteArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

VoxelType parse_type(const std::string& name) {
  if (name == "float") return VoxelType::Float;
  if (name == "bool") return VoxelType::Bool;
  if (name == "uint8") return VoxelType::UInt8;
  throw InvalidInput("dtype must be 'float', 'bool' or 'uint8', got '" + name + "'");
}

const char* type_name(VoxelType t) { return t == VoxelType::Float ? "float" : t == VoxelType::Bool ? "bool" : "uint8"; }

py::tuple iso_to_numpy(IsoSurface&& s) {
  return py::make_tuple(to_numpy_rows(std::move(s.points), 3), to_numpy_rows(std::move(s.triangles), 3));
}

std::array<std::int64_t, 3> block_dims(const py::array& values) {
  if (values.ndim() != 3)
    throw InvalidInput("a dense block must be a 3-D array, got ndim " + std::to_string(values.ndim()));
  return {values.shape(0), values.shape(1), values.shape(2)};
}

VolumeClass parse_class(const std::string& name) {
  if (name == "level_set") return VolumeClass::LevelSet;
  if (name == "fog") return VolumeClass::FogVolume;
  if (name == "unknown") return VolumeClass::Unknown;
  throw InvalidInput("grid class must be 'level_set', 'fog' or 'unknown', got '" + name + "'");
}

const char* class_name(VolumeClass c) {
  switch (c) {
    case VolumeClass::LevelSet: return "level_set";
    case VolumeClass::FogVolume: return "fog";
    default: return "unknown";
  }
}

py::tuple mesh_to_numpy(VolumeMesh&& m) {
  return py::make_tuple(to_numpy_rows(std::move(m.points), 3), to_numpy(std::move(m.faces.offsets)),
                        to_numpy(std::move(m.faces.indices)));
}

// A Volume builder taking a mesh and then any arguments, bound with the mesh borrowed from
// numpy and the build run without the GIL.
template <class... Args>
auto from_mesh(Volume (*build)(const double*, std::size_t, FaceListView, Args...)) {
  return [build](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, Args... args) {
    const MeshArrays b = borrow_mesh(points, offsets, indices);
    return without_gil([&] { return build(b.points, b.n_vertices, b.faces, args...); });
  };
}

}  // namespace

void bind_volume(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "volume", "Sparse OpenVDB grids, level sets, voxelization and marching cubes (shapekit.volume).");
  py::class_<Volume>(m, "Volume")
      .def(py::init([](double voxel_size, std::array<double, 3> origin, double background, const std::string& cls,
                       const std::string& dtype) {
             return new Volume(voxel_size, origin, background, parse_class(cls), parse_type(dtype));
           }),
           py::arg("voxel_size"), py::arg("origin"), py::arg("background"), py::arg("grid_class"),
           py::arg("dtype") = "float")
      .def_static("mesh_to_occupancy", from_mesh(&Volume::mesh_to_occupancy), py::arg("points"), py::arg("offsets"),
                  py::arg("indices"), py::arg("voxel_size"))
      .def_static("mesh_to_coverage", from_mesh(&Volume::mesh_to_coverage), py::arg("points"), py::arg("offsets"),
                  py::arg("indices"), py::arg("voxel_size"), py::arg("supersample"))
      .def_property_readonly("dtype", [](const Volume& v) { return type_name(v.voxel_type()); })
      .def(
          "converted",
          [](const Volume& v, const std::string& dtype) {
            const VoxelType t = parse_type(dtype);
            return without_gil([&] { return v.converted(t); });
          },
          py::arg("dtype"))
      .def(
          "morph",
          [](Volume& v, const Volume& target, double time) {
            return without_gil([&] { return v.morph(target, time); });
          },
          py::arg("target"), py::arg("time"))
      .def(
          "marching_cubes",
          [](const Volume& v, double isovalue) {
            return iso_to_numpy(without_gil([&] { return v.marching_cubes(isovalue); }));
          },
          py::arg("isovalue"))
      .def_static("mesh_to_level_set", from_mesh(&Volume::mesh_to_level_set), py::arg("points"), py::arg("offsets"),
                  py::arg("indices"), py::arg("voxel_size"), py::arg("half_width"), py::arg("renormalize") = true,
                  py::arg("remove_intersecting") = true)
      .def_static("mesh_to_exact_level_set", from_mesh(&Volume::mesh_to_exact_level_set), py::arg("points"),
                  py::arg("offsets"), py::arg("indices"), py::arg("voxel_size"), py::arg("half_width"))
      .def_static("mesh_to_unsigned_distance", from_mesh(&Volume::mesh_to_unsigned_distance), py::arg("points"),
                  py::arg("offsets"), py::arg("indices"), py::arg("voxel_size"), py::arg("band_width"))
      .def_static(
          "csg",
          [](const Volume& a, const Volume& b, const std::string& op) {
            Volume::CsgOp o;
            if (op == "union")
              o = Volume::CsgOp::Union;
            else if (op == "intersection")
              o = Volume::CsgOp::Intersection;
            else if (op == "difference")
              o = Volume::CsgOp::Difference;
            else
              throw InvalidInput("op must be 'union', 'intersection' or 'difference', got '" + op + "'");
            return without_gil([&] { return Volume::csg(a, b, o); });
          },
          py::arg("a"), py::arg("b"), py::arg("op"))
      .def(
          "offset",
          [](Volume& v, double distance) {
            without_gil([&] {
              v.offset(distance);
              return 0;
            });
          },
          py::arg("distance"))
      .def(
          "smooth",
          [](Volume& v, const std::string& filter, int width, int iterations) {
            without_gil([&] {
              v.smooth(filter, width, iterations);
              return 0;
            });
          },
          py::arg("filter"), py::arg("width"), py::arg("iterations"))
      .def("renormalize",
           [](Volume& v) {
             without_gil([&] {
               v.renormalize();
               return 0;
             });
           })
      .def(
          "write",
          [](const Volume& v, const FilePath& path, const std::string& name) {
            without_gil([&] {
              v.write(path.value, name);
              return 0;
            });
          },
          py::arg("path"), py::arg("name"))
      .def_static(
          "read",
          [](const FilePath& path, const std::string& name) {
            return without_gil([&] { return Volume::read(path.value, name); });
          },
          py::arg("path"), py::arg("name"))
      .def_static(
          "grid_names", [](const FilePath& path) { return Volume::grid_names(path.value); }, py::arg("path"))
      .def_static(
          "points_to_level_set",
          [](const PointArray& points, py::object radii, double radius, double voxel_size, double half_width) {
            const double* xyz = point_data(points, "points");
            const auto n = static_cast<std::size_t>(points.shape(0));
            PointArray r;
            const double* rp = nullptr;
            if (!radii.is_none()) {
              r = radii.cast<PointArray>();
              if (r.ndim() != 1 || static_cast<std::size_t>(r.shape(0)) != n)
                throw InvalidInput("radii must have shape (n,) with one radius per point");
              rp = r.data();
            }
            return without_gil([&] { return Volume::points_to_level_set(xyz, rp, n, radius, voxel_size, half_width); });
          },
          py::arg("points"), py::arg("radii"), py::arg("radius"), py::arg("voxel_size"), py::arg("half_width"))
      .def(
          "intersect_rays",
          [](const Volume& v, const PointArray& origins, const PointArray& directions) {
            const double* o = point_data(origins, "origins");
            const double* d = point_data(directions, "directions");
            const auto n = static_cast<std::size_t>(origins.shape(0));
            if (static_cast<std::size_t>(directions.shape(0)) != n)
              throw InvalidInput("origins and directions must have the same number of rows");
            std::vector<double> t(n), pts(3 * n), nrm(3 * n);
            without_gil([&] {
              v.intersect_rays(o, d, n, t.data(), pts.data(), nrm.data());
              return 0;
            });
            return py::make_tuple(to_numpy(std::move(t)), to_numpy_rows(std::move(pts), 3),
                                  to_numpy_rows(std::move(nrm), 3));
          },
          py::arg("origins"), py::arg("directions"))
      .def_static(
          "sphere",
          [](double radius, std::array<double, 3> center, double voxel_size, double half_width) {
            return without_gil([&] { return Volume::sphere(radius, center, voxel_size, half_width); });
          },
          py::arg("radius"), py::arg("center"), py::arg("voxel_size"), py::arg("half_width"))
      .def("copy", &Volume::copy)
      .def(
          "insert_dense_bytes",
          [](Volume& v, const ByteArray& values, std::array<std::int64_t, 3> index_min) {
            const auto dims = block_dims(values);
            if (values.size() == 0) return;
            const std::uint8_t* data = values.data();
            without_gil([&] {
              v.insert_dense(data, index_min, dims);
              return 0;
            });
          },
          py::arg("values"), py::arg("index_min"))
      .def(
          "to_dense_bytes",
          [](const Volume& v, std::array<std::int64_t, 3> index_min, std::array<std::int64_t, 3> dims) {
            auto data = without_gil([&] { return v.to_dense_bytes(index_min, dims); });
            return to_numpy(std::move(data), {py::ssize_t(std::max<std::int64_t>(dims[0], 0)),
                                              py::ssize_t(std::max<std::int64_t>(dims[1], 0)),
                                              py::ssize_t(std::max<std::int64_t>(dims[2], 0))});
          },
          py::arg("index_min"), py::arg("dims"))
      .def(
          "insert_dense",
          [](Volume& v, const FloatArray& values, std::array<std::int64_t, 3> index_min, float tolerance) {
            const auto dims = block_dims(values);
            if (values.size() == 0) return;
            const float* data = values.data();
            without_gil([&] {
              v.insert_dense(data, index_min, dims, tolerance);
              return 0;
            });
          },
          py::arg("values"), py::arg("index_min"), py::arg("tolerance"))
      .def("finalize_level_set",
           [](Volume& v) {
             without_gil([&] {
               v.finalize_level_set();
               return 0;
             });
           })
      .def_property_readonly("voxel_size", &Volume::voxel_size)
      .def_property_readonly("origin", &Volume::origin)
      .def_property_readonly("background", &Volume::background)
      .def_property_readonly("grid_class", [](const Volume& v) { return class_name(v.volume_class()); })
      .def_property_readonly("active_voxel_count", &Volume::active_voxel_count)
      .def_property_readonly("leaf_count", &Volume::leaf_count)
      .def("index_bbox",
           [](const Volume& v) -> py::object {
             std::array<std::int64_t, 6> b;
             if (!v.index_bbox(b)) return py::none();
             return py::cast(b);
           })
      .def_property_readonly("memory_bytes", &Volume::memory_bytes)
      .def_property_readonly("dense_bytes", &Volume::dense_bytes)
      .def(
          "to_dense",
          [](const Volume& v, std::array<std::int64_t, 3> index_min, std::array<std::int64_t, 3> dims) {
            auto data = without_gil([&] { return v.to_dense(index_min, dims); });
            return to_numpy(std::move(data), {py::ssize_t(std::max<std::int64_t>(dims[0], 0)),
                                              py::ssize_t(std::max<std::int64_t>(dims[1], 0)),
                                              py::ssize_t(std::max<std::int64_t>(dims[2], 0))});
          },
          py::arg("index_min"), py::arg("dims"))
      .def(
          "sample",
          [](const Volume& v, const PointArray& points) {
            const double* xyz = point_data(points, "points");
            const auto n = static_cast<std::size_t>(points.shape(0));
            std::vector<double> out(n);
            without_gil([&] {
              v.sample(xyz, n, out.data());
              return 0;
            });
            return to_numpy(std::move(out));
          },
          py::arg("points"))
      .def(
          "values_at",
          [](const Volume& v, const Int32Array& ijk) {
            if (ijk.ndim() != 2 || ijk.shape(1) != 3) throw InvalidInput("ijk must have shape (n, 3)");
            const auto n = static_cast<std::size_t>(ijk.shape(0));
            std::vector<float> out(n);
            const std::int32_t* data = ijk.data();
            without_gil([&] {
              v.values_at(data, n, out.data());
              return 0;
            });
            return to_numpy(std::move(out));
          },
          py::arg("ijk"))
      .def("active_voxels",
           [](const Volume& v) {
             std::vector<std::int32_t> ijk;
             std::vector<float> values;
             without_gil([&] {
               v.active_voxels(ijk, values);
               return 0;
             });
             return py::make_tuple(to_numpy_rows(std::move(ijk), 3), to_numpy(std::move(values)));
           })
      .def(
          "to_mesh",
          [](const Volume& v, double isovalue, double adaptivity) {
            return mesh_to_numpy(without_gil([&] { return v.to_mesh(isovalue, adaptivity); }));
          },
          py::arg("isovalue"), py::arg("adaptivity"));
  m.def(
      "surface_voxels",
      [](const PointArray& points, const IndexArray& offsets, const IndexArray& indices, double voxel_size,
         std::array<double, 3> origin) {
        const MeshArrays b = borrow_mesh(points, offsets, indices);
        return to_numpy_rows(
            without_gil([&] { return surface_voxels(b.points, b.n_vertices, b.faces, voxel_size, origin); }), 3);
      },
      py::arg("points"), py::arg("offsets"), py::arg("indices"), py::arg("voxel_size"), py::arg("origin"));
  m.def(
      "marching_cubes",
      [](const FloatArray& values, double isovalue, double voxel_size, std::array<double, 3> origin) {
        const auto dims = block_dims(values);
        const float* data = values.data();
        return iso_to_numpy(without_gil([&] { return marching_cubes(data, dims, isovalue, voxel_size, origin); }));
      },
      py::arg("values"), py::arg("isovalue"), py::arg("voxel_size"), py::arg("origin"));
}

}  // namespace shapekit::bindings
