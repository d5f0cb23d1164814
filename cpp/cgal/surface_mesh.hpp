#pragma once
// Flat arrays to CGAL's Surface_mesh on the exact-predicates kernel, face f there being face f
// here. Surface_mesh holds manifold faces only: a face it cannot add (two closed fans at one
// vertex, an edge in three faces) is a NonManifoldError naming it, which the Python facade
// answers by retrying with the faces the half-edge build splits. O(V + F).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <string>

#include "shapekit/error.hpp"
#include "shapekit/types.hpp"

namespace shapekit::cgal_detail {

using EpickSurfaceMesh = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;

// `what` names the operation in errors ("isotropic remeshing needs triangles, but face 3 has 4 corners").
inline EpickSurfaceMesh triangle_surface_mesh(const std::string& what, const double* points, std::size_t n_vertices,
                                              FaceListView faces) {
  validate_faces(faces, n_vertices);
  validate_points(points, n_vertices);
  using V = EpickSurfaceMesh::Vertex_index;
  EpickSurfaceMesh mesh;
  mesh.reserve(n_vertices, faces.n_corners() / 2, faces.n_faces);
  for (std::size_t v = 0; v < n_vertices; ++v)
    mesh.add_vertex(EpickSurfaceMesh::Point(points[3 * v], points[3 * v + 1], points[3 * v + 2]));
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    if (faces.size(f) != 3)
      throw InvalidInput(what + " needs triangles, but face " + std::to_string(f) + " has " +
                         std::to_string(faces.size(f)) + " corners (shapekit.repair.triangulate)");
    const Index* c = faces.indices + faces.offsets[f];
    if (mesh.add_face(V(c[0]), V(c[1]), V(c[2])) == EpickSurfaceMesh::null_face())
      throw NonManifoldError(
          "face " + std::to_string(f) + " does not fit a half-edge mesh; build a shapekit.Mesh first",
          {static_cast<std::int32_t>(f)});
  }
  return mesh;
}

}  // namespace shapekit::cgal_detail
