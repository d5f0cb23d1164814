// Bindings of linear octrees (shapekit::octree). GIL released.
#include "shapekit/octree.hpp"

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using LevelArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;
using CodeArray = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>;
using CoordArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

octree::CellsView cells_view(const LevelArray& levels, const CodeArray& codes) {
  if (levels.ndim() != 1 || codes.ndim() != 1 || levels.size() != codes.size())
    throw InvalidInput("octree levels and codes must be 1-D arrays of equal length");
  return {levels.data(), codes.data(), static_cast<std::size_t>(codes.size())};
}

py::tuple cells_to_numpy(octree::Cells&& cells) {
  return py::make_tuple(to_numpy(std::move(cells.levels)), to_numpy(std::move(cells.codes)));
}

const double* cube_origin(const PointArray& origin) {
  if (origin.size() != 3) throw InvalidInput("the octree's origin must have 3 components");
  return origin.data();
}

void bind_boolean(py::module_& m, const char* name, octree::Cells (*op)(octree::CellsView, octree::CellsView, int),
                  const char* doc) {
  m.def(
      name,
      [op](const LevelArray& la, const CodeArray& ca, const LevelArray& lb, const CodeArray& cb, int depth) {
        const auto a = cells_view(la, ca), b = cells_view(lb, cb);
        return cells_to_numpy(without_gil([&] { return op(a, b, depth); }));
      },
      py::arg("levels_a"), py::arg("codes_a"), py::arg("levels_b"), py::arg("codes_b"), py::arg("depth"), doc);
}

}  // namespace

void bind_octree(py::module_& parent) {
  py::module_ m = parent.def_submodule("octree", "Linear octrees of Morton-coded cells (shapekit.octree).");
  m.def(
      "morton",
      [](const CoordArray& ijk) {
        if (ijk.ndim() != 2 || ijk.shape(1) != 3) throw InvalidInput("cell coordinates must have shape (n, 3)");
        const auto n = static_cast<std::size_t>(ijk.shape(0));
        return to_numpy(without_gil([&] { return octree::morton(ijk.data(), n); }));
      },
      py::arg("ijk"), "(n,) uint64 Morton codes of (n, 3) cell coordinates.");
  m.def(
      "demorton",
      [](const CodeArray& codes) {
        if (codes.ndim() != 1) throw InvalidInput("Morton codes must be 1-D");
        const auto n = static_cast<std::size_t>(codes.size());
        return to_numpy_rows(without_gil([&] { return octree::demorton(codes.data(), n); }), 3);
      },
      py::arg("codes"), "(n, 3) int64 cell coordinates of Morton codes.");
  m.def(
      "normalized",
      [](const LevelArray& levels, const CodeArray& codes, int depth) {
        const auto cells = cells_view(levels, codes);
        return cells_to_numpy(without_gil([&] { return octree::normalized(cells, depth); }));
      },
      py::arg("levels"), py::arg("codes"), py::arg("depth"),
      "(levels, codes) sorted, unique, covered cells dropped, eight full siblings merged.");
  bind_boolean(m, "union", &octree::unite, "The merged cells of either set.");
  bind_boolean(m, "intersection", &octree::intersect, "The merged cells of both sets.");
  bind_boolean(m, "difference", &octree::subtract, "The merged cells of a outside b.");
  m.def(
      "contains",
      [](const LevelArray& levels, const CodeArray& codes, int depth, const PointArray& origin, double size,
         const PointArray& points) {
        const auto cells = cells_view(levels, codes);
        const double* o = cube_origin(origin);
        const double* p = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        return to_numpy(without_gil([&] { return octree::contains(cells, depth, o, size, p, n); }));
      },
      py::arg("levels"), py::arg("codes"), py::arg("depth"), py::arg("origin"), py::arg("size"), py::arg("points"),
      "(n,) uint8: 1 where a point lies in a cell.");
  m.def(
      "from_points",
      [](const PointArray& points, const PointArray& origin, double size, int depth) {
        const double* o = cube_origin(origin);
        const double* p = point_data(points, "points");
        const auto n = static_cast<std::size_t>(points.shape(0));
        return cells_to_numpy(without_gil([&] { return octree::from_points(p, n, o, size, depth); }));
      },
      py::arg("points"), py::arg("origin"), py::arg("size"), py::arg("depth"),
      "(levels, codes) of the finest cells holding the points, merged.");
  m.def(
      "sample_points",
      [](const CodeArray& codes, int level, const PointArray& origin, double size, bool corners) {
        if (codes.ndim() != 1) throw InvalidInput("Morton codes must be 1-D");
        const double* o = cube_origin(origin);
        const auto n = static_cast<std::size_t>(codes.size());
        return to_numpy_rows(
            without_gil([&] { return octree::sample_points(codes.data(), n, level, o, size, corners); }), 3);
      },
      py::arg("codes"), py::arg("level"), py::arg("origin"), py::arg("size"), py::arg("corners"),
      "Cell centres (n, 3), or with corners their eight corners (8n, 3).");
  m.def(
      "refine",
      [](const CodeArray& codes, int level, int depth, double size, const PointArray& centre, const py::object& corners,
         double lipschitz) {
        if (codes.ndim() != 1 || centre.size() != codes.size())
          throw InvalidInput("octree refine needs one centre value per cell");
        const auto n = static_cast<std::size_t>(codes.size());
        PointArray corner_keep;
        const double* c = nullptr;
        if (!corners.is_none()) {
          corner_keep = corners.cast<PointArray>();
          if (static_cast<std::size_t>(corner_keep.size()) != 8 * n)
            throw InvalidInput("octree refine needs eight corner values per cell");
          c = corner_keep.data();
        }
        auto r = without_gil(
            [&] { return octree::refine(codes.data(), n, level, depth, size, centre.data(), c, lipschitz); });
        return py::make_tuple(to_numpy(std::move(r.full)), to_numpy(std::move(r.children)));
      },
      py::arg("codes"), py::arg("level"), py::arg("depth"), py::arg("size"), py::arg("centre"), py::arg("corners"),
      py::arg("lipschitz"), "(full codes at level, children codes at level + 1) of one build step.");
  m.def(
      "dense",
      [](const LevelArray& levels, const CodeArray& codes, int depth) {
        const auto cells = cells_view(levels, codes);
        if (depth < 0 || depth > 10) throw InvalidInput("a dense octree grid needs depth <= 10");
        const auto side = py::ssize_t{1} << depth;
        return to_numpy(without_gil([&] { return octree::dense(cells, depth); }), {side, side, side});
      },
      py::arg("levels"), py::arg("codes"), py::arg("depth"), "(2^depth,)*3 uint8 occupancy of the finest cells.");
}

}  // namespace shapekit::bindings
