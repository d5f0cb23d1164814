// The Nef engine: Booleans on CGAL Nef_polyhedron_3 over the exact kernel (GPL-3.0-or-later).
// The general path: any closed operands, results that touch themselves along edges or at
// vertices, regularisation. Slower than corefinement by one to two orders of magnitude
// (every face becomes a plane-swept selective Nef complex), so Engine::Auto uses it only
// where corefinement refuses.
#include <CGAL/Nef_polyhedron_3.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/boost/graph/convert_nef_polyhedron_to_polygon_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <cstdint>

#include "exact.hpp"
#include "shapekit/error.hpp"

namespace shapekit::csg {

struct NefSolid {
  CGAL::Nef_polyhedron_3<ExactKernel> nef;
};

using Nef = CGAL::Nef_polyhedron_3<ExactKernel>;

namespace {

// The triangles between marked (solid) and unmarked volumes, wound outward, over the points
// they use. CGAL's convert_nef_polyhedron_to_polygon_soup walks the first shell of every
// volume, which emits a cavity's shell twice where solids touch around it (A ^ B of two
// overlapping cubes); walking the halffacets emits every boundary facet once. Facets with
// holes are triangulated by CGAL's own facet visitor (a constrained Delaunay triangulation).
void boundary_triangles(const Nef& nef, std::vector<ExactPoint>& points,
                        std::vector<std::vector<std::size_t>>& triangles) {
  using Visitor = CGAL::nef_to_pm::Shell_polygons_visitor<Nef, std::vector<std::vector<std::size_t>>>;
  typename Visitor::Vertex_index_map index;
  std::vector<ExactPoint> all_points;
  Nef::Vertex_const_iterator v;
  CGAL_forall_vertices(v, nef) {
    index.emplace(v, all_points.size());
    all_points.push_back(v->point());
  }
  Visitor visitor(index, triangles, /*triangulate_all_faces=*/true);
  Nef::Halffacet_const_iterator f;
  CGAL_forall_halffacets(f, nef) {
    // The visitor writes the twin's cycle, reversed unless f's volume is solid; so visiting f
    // with solid behind f and empty space behind its twin gives the outward triangles once.
    if (f->incident_volume()->mark() && !f->twin()->incident_volume()->mark()) visitor.visit(f);
  }
  // Keep only the points the triangles use (isolated Nef vertices stay out).
  std::vector<std::size_t> renumbered(all_points.size(), SIZE_MAX);
  for (auto& triangle : triangles)
    for (auto& c : triangle) {
      if (renumbered[c] == SIZE_MAX) {
        renumbered[c] = points.size();
        points.push_back(all_points[c]);
      }
      c = renumbered[c];
    }
}

}  // namespace

std::shared_ptr<const NefSolid> nef_of(const ExactSolid::Impl& solid) {
  if (solid.nef) return solid.nef;
  auto out = std::make_shared<NefSolid>(NefSolid{Nef(Nef::EMPTY)});
  // Shells have disjoint interiors, so joining them is their union.
  for (const ExactMesh& shell : solid.shells) out->nef += Nef(shell);
  solid.nef = out;
  return out;
}

std::shared_ptr<const ExactSolid::Impl> nef_boolean(const NefSolid& a, const NefSolid& b, BooleanOp op) {
  Nef result;
  switch (op) {
    case BooleanOp::Union: result = a.nef + b.nef; break;
    case BooleanOp::Difference: result = a.nef - b.nef; break;
    case BooleanOp::Intersection: result = a.nef * b.nef; break;
    case BooleanOp::SymmetricDifference: result = a.nef ^ b.nef; break;
  }
  // Regularised Booleans: touching faces leave no zero-thickness walls or dangling edges.
  result = result.regularization();

  auto solid = std::make_shared<ExactSolid::Impl>();
  solid->built_by = Engine::Nef;
  solid->nef = std::make_shared<NefSolid>(NefSolid{result});
  if (result.is_empty()) return solid;
  std::vector<ExactPoint> points;
  std::vector<std::vector<std::size_t>> polygons;
  boundary_triangles(result, points, polygons);
  if (CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons)) {
    ExactMesh mesh;
    CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, mesh);
    if (CGAL::is_closed(mesh)) {
      solid->shells.push_back(std::move(mesh));
      return solid;
    }
  }
  // Not a 2-manifold: keep the triangles over shared points (the Mesh facade splits them).
  solid->soup_points = std::move(points);
  solid->soup_triangles.reserve(polygons.size());
  for (const auto& polygon : polygons) {
    if (polygon.size() != 3) throw InvalidInput("Nef result has a face that did not triangulate");
    solid->soup_triangles.push_back({polygon[0], polygon[1], polygon[2]});
  }
  return solid;
}

std::shared_ptr<const NefSolid> nef_transformed(const NefSolid& nef, const ExactKernel::Aff_transformation_3& affine) {
  auto out = std::make_shared<NefSolid>(nef);
  out->nef.transform(affine);
  return out;
}

}  // namespace shapekit::csg
