#pragma once
// Input CGAL's corefinement and isotropic remeshing crash on (a segfault, not an exception):
// closed surfaces that enclose no volume, whose faces lie back to back in one plane (two
// triangles glued along all their edges, a flattened sphere, a tetrahedron with coincident
// corners, both sides of a grid), and zero-area faces. Refused here, with
// the face that shows it, before CGAL sees them. Exact predicates: O(faces).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <string>
#include <type_traits>
#include <vector>

#include "self_intersections.hpp"
#include "shapekit/error.hpp"

namespace shapekit::cgal_detail {

// "faces 3, 8, 12 and 40 more": errors name the faces without flooding the message.
template <class Range>
std::string face_list(const Range& faces, std::size_t total) {
  std::string out;
  std::size_t shown = 0;
  for (auto f : faces) {
    if (shown == 8) break;
    out += (shown++ ? ", " : "") + std::to_string(static_cast<std::size_t>(f));
  }
  if (total > shown) out += " and " + std::to_string(total - shown) + " more";
  return out;
}

using EpickKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using EpickMesh = CGAL::Surface_mesh<EpickKernel::Point_3>;

// Throws InvalidInput naming `operand` and a face of the first closed component whose vertices
// all lie on one plane. Face f of `mesh` is face f of the caller's input. `points` maps a vertex
// to its double (Epick) point: the mesh's own, or a copy beside exact points, so that one mesh
// serves both the checks and the exact operation.
template <class Mesh, class PointMap>
void refuse_flat_closed_components(const std::string& operand, const Mesh& mesh, const PointMap& points) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  using Face = typename Mesh::Face_index;
  std::vector<std::size_t> component(mesh.num_faces());
  const std::size_t n = PMP::connected_components(mesh, CGAL::make_property_map(component));
  struct Shell {
    bool closed = true, flat = true, has_plane = false;
    std::size_t first_face = 0;
    bool seen = false;
    std::array<EpickKernel::Point_3, 3> plane;
  };
  std::vector<Shell> shells(n);
  auto corners = [&](Face f) {
    std::array<EpickKernel::Point_3, 3> p;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      if (k < 3) p[k++] = get(points, v);
    return p;
  };
  for (Face f : mesh.faces()) {
    Shell& s = shells[component[f]];
    if (!s.seen) s.seen = true, s.first_face = static_cast<std::size_t>(f);
    for (auto h : CGAL::halfedges_around_face(mesh.halfedge(f), mesh))
      if (mesh.is_border(mesh.opposite(h))) s.closed = false;
    if (!s.has_plane) {
      const auto p = corners(f);
      if (!CGAL::collinear(p[0], p[1], p[2])) s.plane = p, s.has_plane = true;
    }
  }
  for (Face f : mesh.faces()) {
    Shell& s = shells[component[f]];
    if (!s.closed || !s.flat || !s.has_plane) continue;
    for (const auto& q : corners(f))
      if (!CGAL::coplanar(s.plane[0], s.plane[1], s.plane[2], q)) s.flat = false;
  }
  for (const Shell& s : shells)
    if (s.seen && s.closed && s.flat)
      throw InvalidInput(
          operand + " has a closed surface that encloses no volume (the component of face " +
          std::to_string(s.first_face) +
          ": all its vertices lie on one plane, its faces back to back); remove it or give it thickness");
}

inline void refuse_flat_closed_components(const std::string& operand, const EpickMesh& mesh) {
  refuse_flat_closed_components(operand, mesh, mesh.points());
}

// Throws InvalidInput naming `operand` and its zero-area faces (collinear or repeated corners,
// as PMP::is_degenerate_triangle_face decides); `points` as for refuse_flat_closed_components.
template <class Mesh, class PointMap>
void refuse_degenerate_faces(const std::string& operand, const Mesh& mesh, const PointMap& points) {
  std::vector<typename Mesh::Face_index> degenerate;
  for (auto f : mesh.faces()) {
    const auto h = mesh.halfedge(f);
    const auto &p = get(points, mesh.source(h)), &q = get(points, mesh.target(h)),
               &r = get(points, mesh.target(mesh.next(h)));
    bool collinear;
    if constexpr (std::is_same_v<std::decay_t<decltype(p)>, SiPoint>)
      collinear = collinear_points(p, q, r);  // the same answer, cheaper on axis-aligned faces
    else
      collinear = CGAL::collinear(p, q, r);
    if (collinear) degenerate.push_back(f);
  }
  if (!degenerate.empty())
    throw InvalidInput(operand + " has " + std::to_string(degenerate.size()) + " degenerate faces (zero area: faces " +
                       face_list(degenerate, degenerate.size()) +
                       "); shapekit.repair.remove_degenerate_faces drops them");
}

inline void refuse_degenerate_faces(const std::string& operand, const EpickMesh& mesh) {
  refuse_degenerate_faces(operand, mesh, mesh.points());
}

}  // namespace shapekit::cgal_detail
