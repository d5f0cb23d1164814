#include "shapekit/csg.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/version.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <tbb/parallel_invoke.h>
#include <utility>

#include "self_intersections.hpp"
#include "shapekit/error.hpp"
#include "shapekit/mesh_arrays.hpp"
#include "surface_mesh.hpp"

namespace shapekit::csg {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = cgal_detail::EpickSurfaceMesh;
using V = SurfaceMesh::Vertex_index;
using F = SurfaceMesh::Face_index;
using H = SurfaceMesh::Halfedge_index;
namespace PMP = CGAL::Polygon_mesh_processing;

// Intersecting face pairs (2 indices per pair, each pair ascending, pairs sorted) with the
// vertices at `positions` (the mesh's points, or those rounded to float32); with
// `active_faces` (a flag per face index) only pairs with an active face are tested.
std::vector<Index> flat_pairs(const std::vector<std::pair<Index, Index>>& pairs) {
  std::vector<Index> out;
  out.reserve(2 * pairs.size());
  for (const auto& [a, b] : pairs) out.insert(out.end(), {a, b});
  return out;
}

template <class PositionMap>
std::vector<Index> intersecting_pairs(const SurfaceMesh& mesh, PositionMap positions,
                                      const std::vector<char>& active_faces = {}, bool use_patches = true) {
  return flat_pairs(cgal_detail::mesh_self_intersections(mesh, positions, active_faces, false, nullptr, use_patches));
}

// x rounded to the nearest float32, as binary STL stores it. Through a volatile: GCC 12 at -O3
// folded the double -> float -> double round trip inside CGAL's point constructor away.
double rounded_to_float(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}
Point rounded_to_float(const Point& p) {
  return Point(rounded_to_float(p.x()), rounded_to_float(p.y()), rounded_to_float(p.z()));
}

bool fits_float(const double* points, std::size_t n_values) {
  return std::all_of(points, points + n_values,
                     [](double x) { return std::fabs(x) <= static_cast<double>(std::numeric_limits<float>::max()); });
}

double diagonal(const double* points, std::size_t n_vertices) {
  if (n_vertices == 0) return 0;
  double lo[3], hi[3];
  for (int i = 0; i < 3; ++i) lo[i] = hi[i] = points[i];
  for (std::size_t v = 1; v < n_vertices; ++v)
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], points[3 * v + i]), hi[i] = std::max(hi[i], points[3 * v + i]);
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

enum class Shape { Good, Sliver, Degenerate };

// Degenerate: collinear corners (exact; flat box faces decided without CGAL's filter failures). Sliver: an edge or the
// height over the longest edge below `tolerance`; the double cross product's error (~1e-16 of the squared edge) is far
// below tolerance times the edge.
Shape triangle_shape(const Point& a, const Point& b, const Point& c, double tolerance) {
  if (cgal_detail::collinear_points(a, b, c)) return Shape::Degenerate;
  const double ab = CGAL::squared_distance(a, b), bc = CGAL::squared_distance(b, c), ca = CGAL::squared_distance(c, a);
  if (std::min({ab, bc, ca}) < tolerance * tolerance) return Shape::Sliver;
  const double twice_area = std::sqrt(CGAL::cross_product(b - a, c - a).squared_length());
  return twice_area < tolerance * std::sqrt(std::max({ab, bc, ca})) ? Shape::Sliver : Shape::Good;
}

Kernel::Vector_3 normal(const Point& a, const Point& b, const Point& c) { return CGAL::cross_product(b - a, c - a); }

// One shell being cleaned: the rounded mesh, each vertex's float32 position and input index,
// the input vertices that must not be touched, and the faces an operation changed.
class Cleaner {
 public:
  Cleaner(const std::vector<double>& points, const std::vector<Index>& triangles, double tolerance, bool use_float,
          const std::vector<char>& frozen)
      : tolerance_(tolerance), use_float_(use_float), frozen_(frozen) {
    const std::size_t n = points.size() / 3;
    mesh_.reserve(n, triangles.size() / 2, triangles.size() / 3);
    for (std::size_t v = 0; v < n; ++v) mesh_.add_vertex(Point(points[3 * v], points[3 * v + 1], points[3 * v + 2]));
    for (std::size_t t = 0; t + 2 < triangles.size(); t += 3)
      if (mesh_.add_face(V(triangles[t]), V(triangles[t + 1]), V(triangles[t + 2])) == SurfaceMesh::null_face())
        built_ = false;
    as_float_ = mesh_.add_property_map<V, Point>("v:float").first;
    origin_ = mesh_.add_property_map<V, Index>("v:origin").first;
    changed_ = mesh_.add_property_map<F, char>("f:changed", 0).first;
    face_origin_ = mesh_.add_property_map<F, Index>("f:origin").first;
    for (F f : mesh_.faces()) face_origin_[f] = static_cast<Index>(f);  // faces were added in order
    for (V v : mesh_.vertices()) {
      as_float_[v] = rounded_to_float(mesh_.point(v));
      origin_[v] = static_cast<Index>(v);
    }
  }

  // False if the triangles are not one oriented 2-manifold (then nothing is changed).
  bool built() const { return built_; }

  // Fixes bad faces until none is left or none can be fixed; returns how many are left.
  std::size_t run(CleanReport& report) {
    for (int pass = 0; pass < 32; ++pass) {
      std::vector<F> bad;
      for (F f : mesh_.faces())
        if (is_bad(f)) bad.push_back(f);
      bool progress = false;
      for (F f : bad)
        if (!mesh_.is_removed(f) && is_bad(f) && fix(f, report)) progress = true;
      if (!progress) return bad.size();
    }
    std::size_t left = 0;
    for (F f : mesh_.faces()) left += is_bad(f);
    return left;
  }

  // Self-intersecting face pairs on either coordinate set (empty if none). The float32
  // coordinates are tested in full (every vertex moved). As float64, only a triangle that
  // rounding or cleaning moved can meet another (those that stayed are the exact surface's,
  // which is embedded): with `moved` (a flag per input vertex, empty: all moved) the pairs of
  // such a triangle are tested, in the same sweep as float32's, and in full if float32 found
  // anything.
  std::vector<Index> intersections(const std::vector<char>& moved) const {
    std::vector<char> active;
    if (!moved.empty()) {
      active.assign(mesh_.num_faces(), 0);
      for (F f : mesh_.faces()) active[static_cast<std::size_t>(f)] = changed_[f] || has_moved_vertex(f, moved);
    }
    if (!use_float_) return intersecting_pairs(mesh_, mesh_.points(), active);
    std::vector<Index> as_double, as_float;
    if (active.empty()) {
      tbb::parallel_invoke([&] { as_double = intersecting_pairs(mesh_, mesh_.points()); },
                           [&] { as_float = intersecting_pairs(mesh_, as_float_); });
    } else {
      auto [on_float, on_double] = cgal_detail::mesh_self_intersections_twice(mesh_, as_float_, mesh_.points(), active);
      as_float = flat_pairs(on_float);
      as_double = on_float.empty() ? flat_pairs(on_double) : intersecting_pairs(mesh_, mesh_.points());
    }
    as_double.insert(as_double.end(), as_float.begin(), as_float.end());
    return as_double;
  }

  // Whether rounding moved a vertex of f (`moved`: a flag per input vertex, empty: all moved).
  bool has_moved_vertex(F f, const std::vector<char>& moved) const {
    if (moved.empty()) return true;
    for (V v : CGAL::vertices_around_face(mesh_.halfedge(f), mesh_))
      if (moved[static_cast<std::size_t>(origin_[v])]) return true;
    return false;
  }

  // Freezes the input vertices of every changed face among `faces`; false if none was changed.
  bool freeze_changed(const std::vector<Index>& faces, std::vector<char>& frozen) const {
    bool any = false;
    for (Index f : faces) {
      const F face(static_cast<SurfaceMesh::size_type>(f));
      if (!changed_[face]) continue;
      for (V v : CGAL::vertices_around_face(mesh_.halfedge(face), mesh_))
        frozen[static_cast<std::size_t>(origin_[v])] = 1;
      any = true;
    }
    return any;
  }

  // Writes the mesh back; with `part`, the input index of each vertex and face written.
  void write(std::vector<double>& points, std::vector<Index>& triangles, CleanPart* part) {
    mesh_.collect_garbage();
    points.clear();
    triangles.clear();
    for (V v : mesh_.vertices())
      points.insert(points.end(), {mesh_.point(v).x(), mesh_.point(v).y(), mesh_.point(v).z()});
    for (F f : mesh_.faces())
      for (V v : CGAL::vertices_around_face(mesh_.halfedge(f), mesh_)) triangles.push_back(static_cast<Index>(v));
    if (!part) return;
    part->cleaned = true;
    part->vertex_origin.clear();
    part->face_origin.clear();
    for (V v : mesh_.vertices()) part->vertex_origin.push_back(origin_[v]);
    for (F f : mesh_.faces()) part->face_origin.push_back(face_origin_[f]);
  }

  // `part` (a flag per face) grown until no bad face has a corner within one edge of a vertex
  // with faces in and out of it (see cleaning_part). A fix of a bad face moves only its corners'
  // faces and the neighbour across its longest edge, so none then needs a shared vertex.
  std::vector<char> grown(std::vector<char> part) const {
    std::vector<F> bad;
    for (F f : mesh_.faces())
      if (is_bad(f)) bad.push_back(f);
    for (bool grew = !bad.empty(); grew;) {
      grew = false;
      std::vector<char> shared(mesh_.num_vertices(), 0);
      for (V v : mesh_.vertices()) {
        bool in = false, out = false;
        for (F f : CGAL::faces_around_target(mesh_.halfedge(v), mesh_))
          if (f != SurfaceMesh::null_face()) (part[static_cast<std::size_t>(f)] ? in : out) = true;
        shared[static_cast<std::size_t>(v)] = in && out;
      }
      auto near_shared = [&](V v) {
        if (shared[static_cast<std::size_t>(v)]) return true;
        for (V w : CGAL::vertices_around_target(mesh_.halfedge(v), mesh_))
          if (shared[static_cast<std::size_t>(w)]) return true;
        return false;
      };
      for (F f : bad) {
        const auto corners = CGAL::vertices_around_face(mesh_.halfedge(f), mesh_);
        if (std::none_of(corners.begin(), corners.end(), near_shared)) continue;
        // The faces around the corners and around their neighbours join the part.
        for (V v : corners)
          for (H h : CGAL::halfedges_around_target(v, mesh_))
            for (F g : CGAL::faces_around_target(h, mesh_))
              if (g != SurfaceMesh::null_face() && !part[static_cast<std::size_t>(g)])
                part[static_cast<std::size_t>(g)] = 1, grew = true;
      }
    }
    return part;
  }

 private:
  // The position of v in coordinate set s: 0 the doubles, 1 those rounded to float32.
  const Point& at(V v, int s) const { return s == 0 ? mesh_.point(v) : as_float_[v]; }
  int n_sets() const { return use_float_ ? 2 : 1; }

  bool is_bad(F f) const {
    const H h = mesh_.halfedge(f);
    return !is_good(mesh_.source(h), mesh_.target(h), mesh_.target(mesh_.next(h)));
  }

  // Triangle (a, b, c) is good in every coordinate set and, rounded to float32, faces the way
  // it does as float64 (a thin triangle can turn over in float32 yet be no sliver there).
  bool is_good(V a, V b, V c) const {
    for (int s = 0; s < n_sets(); ++s)
      if (triangle_shape(at(a, s), at(b, s), at(c, s), tolerance_) != Shape::Good) return false;
    return !use_float_ || normal(at(a, 0), at(b, 0), at(c, 0)) * normal(at(a, 1), at(b, 1), at(c, 1)) > 0;
  }

  bool is_short(H h) const {
    for (int s = 0; s < n_sets(); ++s)
      if (CGAL::squared_distance(at(mesh_.source(h), s), at(mesh_.target(h), s)) < tolerance_ * tolerance_) return true;
    return false;
  }

  bool is_frozen(V v) const { return frozen_[static_cast<std::size_t>(origin_[v])] != 0; }

  // Triangle (a, b, c) replacing (a0, b, c): where the old one was good, good too and turned
  // over in no coordinate set. (So every collapse lowers the number of bad faces.)
  bool acceptable(V a0, V a, V b, V c) const {
    if (!is_good(a0, b, c)) return true;
    if (!is_good(a, b, c)) return false;
    for (int s = 0; s < n_sets(); ++s)
      if (normal(at(a0, s), at(b, s), at(c, s)) * normal(at(a, s), at(b, s), at(c, s)) <= 0) return false;
    return true;
  }

  // Collapses h's source u into its target v (v keeps its position) if that is valid.
  bool collapse(H h, CleanReport& report) {
    const V u = mesh_.source(h), v = mesh_.target(h);
    if (is_frozen(u) || is_frozen(v) || mesh_.number_of_faces() <= 4) return false;
    if (!CGAL::Euler::does_satisfy_link_condition(mesh_.edge(h), mesh_)) return false;
    const F gone[2] = {mesh_.face(h), mesh_.face(mesh_.opposite(h))};
    for (H g : CGAL::halfedges_around_target(u, mesh_)) {
      const F f = mesh_.face(g);
      if (f == gone[0] || f == gone[1]) continue;
      const V b = mesh_.target(mesh_.next(g)), c = mesh_.source(g);  // f is (u, b, c)
      if (!acceptable(u, v, b, c)) return false;
    }
    const Point p = mesh_.point(v), q = as_float_[v];
    const Index origin = origin_[v];
    const V kept = CGAL::Euler::collapse_edge(mesh_.edge(h), mesh_);
    mesh_.point(kept) = p, as_float_[kept] = q, origin_[kept] = origin;
    for (H g : CGAL::halfedges_around_target(kept, mesh_)) changed_[mesh_.face(g)] = 1;
    ++report.collapses;
    return true;
  }

  // Flips h (the longest edge of a cap: its apex c within the tolerance of it) to the edge
  // between c and the far vertex d of the neighbour, if the two new triangles are good and
  // face the neighbour's way. The apex projects inside the longest edge, so the surface moves
  // by less than the cap's height.
  bool flip(H h, CleanReport& report) {
    const H o = mesh_.opposite(h);
    const V s = mesh_.source(h), t = mesh_.target(h), c = mesh_.target(mesh_.next(h)), d = mesh_.target(mesh_.next(o));
    if (c == d || CGAL::halfedge(c, d, mesh_).second) return false;
    if (is_frozen(s) || is_frozen(t) || is_frozen(c) || is_frozen(d)) return false;
    if (!is_good(c, s, d) || !is_good(d, t, c)) return false;
    for (int k = 0; k < n_sets(); ++k) {
      const Point &ps = at(s, k), &pt = at(t, k), &pc = at(c, k), &pd = at(d, k);
      const auto n1 = normal(pc, ps, pd), n2 = normal(pd, pt, pc);
      if (n1 * n2 <= 0) return false;
      if (triangle_shape(pt, ps, pd, tolerance_) == Shape::Good) {
        const auto n0 = normal(pt, ps, pd);
        if (n0 * n1 <= 0 || n0 * n2 <= 0) return false;
      }
    }
    CGAL::Euler::flip_edge(h, mesh_);
    changed_[mesh_.face(h)] = changed_[mesh_.face(o)] = 1;
    ++report.flips;
    return true;
  }

  // A bad face: collapse its shortest short edge (either way), else flip its longest edge.
  bool fix(F f, CleanReport& report) {
    std::array<H, 3> edges;
    H h = mesh_.halfedge(f);
    for (H& e : edges) e = h, h = mesh_.next(h);
    auto length = [&](H e) {
      return CGAL::squared_distance(mesh_.point(mesh_.source(e)), mesh_.point(mesh_.target(e)));
    };
    std::sort(edges.begin(), edges.end(), [&](H x, H y) { return length(x) < length(y); });
    for (H e : edges)
      if (is_short(e) && (collapse(e, report) || collapse(mesh_.opposite(e), report))) return true;
    return flip(edges[2], report);
  }

  SurfaceMesh mesh_;
  double tolerance_;
  bool use_float_;
  const std::vector<char>& frozen_;
  bool built_ = true;
  SurfaceMesh::Property_map<V, Point> as_float_;
  SurfaceMesh::Property_map<V, Index> origin_;
  SurfaceMesh::Property_map<F, char> changed_;
  SurfaceMesh::Property_map<F, Index> face_origin_;
};

SurfaceFindings findings(const SurfaceMesh& mesh, const SurfaceMesh::Property_map<V, Point>& positions,
                         double tolerance) {
  SurfaceFindings out;
  for (F f : mesh.faces()) {
    const H h = mesh.halfedge(f);
    const Shape shape = triangle_shape(positions[mesh.source(h)], positions[mesh.target(h)],
                                       positions[mesh.target(mesh.next(h))], tolerance);
    if (shape == Shape::Degenerate) out.degenerate.push_back(static_cast<Index>(f));
    if (shape == Shape::Sliver) out.slivers.push_back(static_cast<Index>(f));
  }
  out.intersecting = intersecting_pairs(mesh, positions);
  return out;
}

}  // namespace

std::vector<Index> self_intersecting_face_pairs(const double* points, std::size_t n_vertices, FaceListView faces,
                                                bool use_patches) {
  const SurfaceMesh mesh = cgal_detail::triangle_surface_mesh("self-intersection test", points, n_vertices, faces);
  return intersecting_pairs(mesh, mesh.points(), {}, use_patches);
}

SurfaceReport inspect_surface(const double* points, std::size_t n_vertices, FaceListView faces,
                              double relative_tolerance) {
  SurfaceMesh mesh = cgal_detail::triangle_surface_mesh("the surface report", points, n_vertices, faces);
  SurfaceReport report;
  report.tolerance = relative_tolerance * diagonal(points, n_vertices);
  if (fits_float(points, 3 * n_vertices)) {
    auto as_float = mesh.add_property_map<V, Point>("v:float").first;
    for (V v : mesh.vertices()) as_float[v] = rounded_to_float(mesh.point(v));
    tbb::parallel_invoke([&] { report.as_double = findings(mesh, mesh.points(), report.tolerance); },
                         [&] { report.as_float = findings(mesh, as_float, report.tolerance); });
  } else {
    report.as_double = findings(mesh, mesh.points(), report.tolerance);
  }
  return report;
}

CleanReport clean_rounded(std::vector<double>& points, std::vector<Index>& triangles, double tolerance, bool verify,
                          const std::vector<char>& moved, CleanPart* part) {
  CleanReport report;
  const bool use_float = fits_float(points.data(), points.size());
  std::vector<char> frozen = part && !part->frozen.empty() ? part->frozen : std::vector<char>(points.size() / 3, 0);
  // A fold an operation made is found only by the self-intersection test; the operations are
  // then redone from the start without touching that fold's vertices (at most twice).
  for (int attempt = 0;; ++attempt) {
    Cleaner cleaner(points, triangles, tolerance, use_float, frozen);
    if (!cleaner.built()) return report;
    report = CleanReport();
    report.remaining = cleaner.run(report);
    if (verify) {
      const std::vector<Index> pairs = cleaner.intersections(moved);
      if (!pairs.empty() && attempt < 2 && cleaner.freeze_changed(pairs, frozen)) continue;
      report.intersecting = !pairs.empty();
    }
    cleaner.write(points, triangles, part);
    return report;
  }
}

std::vector<char> cleaning_part(const std::vector<double>& points, const std::vector<Index>& triangles,
                                double tolerance, std::vector<char> seed) {
  const std::vector<char> none(points.size() / 3, 0);
  const Cleaner cleaner(points, triangles, tolerance, fits_float(points.data(), points.size()), none);
  if (!cleaner.built()) throw InvalidInput("cleaning_part: the triangles are not one oriented 2-manifold mesh");
  return cleaner.grown(std::move(seed));
}

MeshArrays repair_for_boolean(const double* points, std::size_t n_vertices, FaceListView faces, RepairSteps steps) {
  SurfaceMesh mesh = cgal_detail::triangle_surface_mesh("repair", points, n_vertices, faces);
  if (steps.stitch) PMP::stitch_borders(mesh);  // O(b log b) for b boundary edges
  if (steps.remove_self_intersections && PMP::does_self_intersect(mesh) &&
      !PMP::experimental::remove_self_intersections(mesh))
    throw InvalidInput("repair: CGAL could not remove every self-intersection (step remove_self_intersections)");
  if (steps.orient) {
    if (!CGAL::is_closed(mesh))
      throw InvalidInput(
          "repair: the mesh is still open after stitching, so it cannot be oriented to bound a volume "
          "(step orient); fill its holes first");
    PMP::orient_to_bound_a_volume(mesh);
  }
  mesh.collect_garbage();
  MeshArrays out;
  for (auto v : mesh.vertices())
    for (int i = 0; i < 3; ++i) out.points.push_back(mesh.point(v)[i]);
  for (auto f : mesh.faces()) append_face(out.faces, CGAL::vertices_around_face(mesh.halfedge(f), mesh));
  return out;
}

std::string cgal_version() { return CGAL_VERSION_STR; }

}  // namespace shapekit::csg
