#pragma once
// One registration function per CGAL area, each defined in its own file in this folder. Every
// file here is part of the _cgal module and GPL-3.0-or-later (see README.md, Licensing).
#include <pybind11/pybind11.h>

namespace shapekit::bindings {
void bind_csg(pybind11::module_& parent);
void bind_reconstruction(pybind11::module_& m);
void bind_remeshing(pybind11::module_& m);
}  // namespace shapekit::bindings
