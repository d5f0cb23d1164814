// The _cgal extension module: shapekit's CGAL code, GPL-3.0-or-later (see README.md, Licensing).
#include "cgal_bindings.hpp"

namespace py = pybind11;
using namespace shapekit;

PYBIND11_MODULE(_cgal, m) {
  m.doc() = "shapekit's CGAL code (GPL-3.0-or-later). Use shapekit.csg and the other facades, not this.";
  bindings::bind_csg(m);
  bindings::bind_reconstruction(m);
  bindings::bind_remeshing(m);
}
