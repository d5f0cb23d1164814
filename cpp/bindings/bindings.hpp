#pragma once
// One registration function per area, each defined in its own binding file.
#include <pybind11/pybind11.h>

namespace shapekit::bindings {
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
