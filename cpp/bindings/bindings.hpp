#pragma once
// One registration function per area, each defined in its own binding file, and the argument types
// they share.
#include <pybind11/pybind11.h>

#include <string>
#include <utility>

namespace shapekit::bindings {

// A file-system path argument. Python passes bytes (os.fsencode: any name the system allows, also
// non-UTF-8 ones) or str (encoded as UTF-8); the stubs then name both types, where a plain
// std::string parameter would claim str only.
struct FilePath {
  std::string value;
};

void bind_mesh(pybind11::module_& m);
void bind_io(pybind11::module_& m);
void bind_topology(pybind11::module_& m);
void bind_structures(pybind11::module_& m);
void bind_repair(pybind11::module_& m);
void bind_subdivision(pybind11::module_& m);
void bind_rays(pybind11::module_& m);
void bind_volume(pybind11::module_& m);
void bind_render(pybind11::module_& m);
void bind_curves(pybind11::module_& m);
void bind_surfaces(pybind11::module_& m);
void bind_fractals(pybind11::module_& m);
void bind_raster(pybind11::module_& m);
void bind_pointcloud(pybind11::module_& m);
void bind_processing(pybind11::module_& m);
void bind_graph(pybind11::module_& m);
void bind_polygons(pybind11::module_& m);
void bind_animation(pybind11::module_& m);
void bind_octree(pybind11::module_& m);
}  // namespace shapekit::bindings

namespace pybind11::detail {
template <>
struct type_caster<shapekit::bindings::FilePath> {
  PYBIND11_TYPE_CASTER(shapekit::bindings::FilePath, const_name("bytes | str"));

  bool load(handle source, bool convert) {
    make_caster<std::string> text;
    if (!text.load(source, convert)) return false;
    value.value = cast_op<std::string&&>(std::move(text));
    return true;
  }

  static handle cast(const shapekit::bindings::FilePath& path, return_value_policy, handle) {
    return PyBytes_FromStringAndSize(path.value.data(), static_cast<Py_ssize_t>(path.value.size()));
  }
};
}  // namespace pybind11::detail
