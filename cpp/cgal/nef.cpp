// The Nef engine: Booleans on CGAL Nef_polyhedron_3 over the exact kernel (GPL-3.0-or-later).
// The general path: any closed operands, results that touch themselves along edges or at
// vertices, regularisation. Slower than corefinement by one to two orders of magnitude
// (every face becomes a plane-swept selective Nef complex), so Engine::Auto uses it only
// where corefinement refuses.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Nef_polyhedron_3.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Projection_traits_xz_3.h>
#include <CGAL/Projection_traits_yz_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/boost/graph/helpers.h>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "exact.hpp"
#include "shapekit/error.hpp"

namespace shapekit::csg {

struct NefSolid {
  CGAL::Nef_polyhedron_3<ExactKernel> nef;
};

using Nef = CGAL::Nef_polyhedron_3<ExactKernel>;

namespace {

// Each boundary facet's triangles, from a constrained Delaunay triangulation of its cycles in
// its supporting plane, projected along the plane normal's dominant axis (exact points, so the
// projection keeps every orientation). The faces inside the facet are those separated from the
// unbounded face by an odd number of cycle edges (holes and cycles that touch at a vertex
// included). CGAL's own facet visitor (nef_to_pm::Shell_polygons_visitor) takes every facet
// cycle for a loop of edges and walks a null edge handle where a cycle is a single vertex
// touching the facet (a sphere loop), which crashed on a sphere inside a box touching its faces.
struct FaceDomain {
  int depth = -1;  // cycle edges crossed from the unbounded face; -1 before the face is reached
};

template <class Traits>
using FacetCdt = CGAL::Constrained_Delaunay_triangulation_2<
    Traits,
    CGAL::Triangulation_data_structure_2<CGAL::Triangulation_vertex_base_with_info_2<std::size_t, Traits>,
                                         CGAL::Constrained_triangulation_face_base_2<
                                             Traits, CGAL::Triangulation_face_base_with_info_2<FaceDomain, Traits>>>,
    CGAL::No_constraint_intersection_requiring_constructions_tag>;

using Cycle = std::vector<std::pair<ExactPoint, std::size_t>>;

template <class Cdt>
void insert_cycles(Cdt& cdt, const std::vector<Cycle>& cycles) {
  for (const Cycle& cycle : cycles) {
    std::vector<typename Cdt::Vertex_handle> corners;
    corners.reserve(cycle.size());
    for (const auto& [point, index] : cycle) {
      auto vertex = cdt.insert(point);
      vertex->info() = index;
      corners.push_back(vertex);
    }
    for (std::size_t i = 0; i < corners.size(); ++i) {
      auto a = corners[i], b = corners[(i + 1) % corners.size()];
      if (a != b) cdt.insert_constraint(a, b);
    }
  }
}

// Appends the triangles of the facet bounded by `cycles` (a point and its index per corner),
// with the `isolated` points inside it as corners too, each wound so that its normal points along `outward`.
template <class Traits>
void triangulate_facet(const std::vector<Cycle>& cycles, const Cycle& isolated, const ExactKernel::Vector_3& outward,
                       std::vector<std::vector<std::size_t>>& triangles) {
  using Cdt = FacetCdt<Traits>;
  Cdt cdt;
  try {
    insert_cycles(cdt, cycles);
    for (const auto& [point, index] : isolated) cdt.insert(point)->info() = index;
  } catch (const typename Cdt::Intersection_of_constraints_exception&) {
    throw std::runtime_error("Nef result has a facet whose boundary cycles cross");
  }
  if (cdt.dimension() != 2) throw std::runtime_error("Nef result has a facet of zero area");
  // Breadth-first by depth: a face is reached first over edges that are not constraints.
  std::vector<typename Cdt::Face_handle> level{cdt.infinite_face()}, next;
  cdt.infinite_face()->info().depth = 0;
  for (int depth = 0; !level.empty(); ++depth) {
    for (std::size_t k = 0; k < level.size(); ++k) {  // `level` grows while it is walked
      auto face = level[k];
      for (int i = 0; i < 3; ++i) {
        auto neighbor = face->neighbor(i);
        if (neighbor->info().depth != -1) continue;
        if (cdt.is_constrained(typename Cdt::Edge(face, i))) {
          next.push_back(neighbor);
        } else {
          neighbor->info().depth = depth;
          level.push_back(neighbor);
        }
      }
    }
    level.clear();
    for (auto face : next)
      if (face->info().depth == -1) {
        face->info().depth = depth + 1;
        level.push_back(face);
      }
    next.clear();
  }
  // The faces are counterclockwise in the projection; one exact test per facet says whether
  // that is along `outward` or against it.
  int flip = -1;
  for (auto face : cdt.finite_face_handles()) {
    if (face->info().depth % 2 == 0) continue;
    if (flip == -1) {
      const ExactPoint& p = face->vertex(0)->point();
      auto normal = CGAL::cross_product(face->vertex(1)->point() - p, face->vertex(2)->point() - p);
      flip = CGAL::is_negative(normal * outward) ? 1 : 0;
    }
    std::size_t a = face->vertex(0)->info(), b = face->vertex(1)->info(), c = face->vertex(2)->info();
    if (flip) std::swap(b, c);
    triangles.push_back({a, b, c});
  }
}

// The triangles between marked (solid) and unmarked volumes, wound outward, over the points
// they use. CGAL's convert_nef_polyhedron_to_polygon_soup walks the first shell of every
// volume, which emits a cavity's shell twice where solids touch around it (A ^ B of two
// overlapping cubes); walking the halffacets emits every boundary facet once.
void boundary_triangles(const Nef& nef, std::vector<ExactPoint>& points,
                        std::vector<std::vector<std::size_t>>& triangles) {
  std::unordered_map<Nef::Vertex_const_handle, std::size_t> index;
  std::vector<ExactPoint> all_points;
  Nef::Vertex_const_iterator v;
  CGAL_forall_vertices(v, nef) {
    index.emplace(v, all_points.size());
    all_points.push_back(v->point());
  }
  std::vector<Cycle> cycles;
  Cycle isolated;
  Nef::Halffacet_const_iterator f;
  CGAL_forall_halffacets(f, nef) {
    // Solid behind f and empty space behind its twin: each boundary facet once. The outward
    // normal is the twin's plane normal (a halffacet's plane normal points into its volume).
    if (!f->incident_volume()->mark() || f->twin()->incident_volume()->mark()) continue;
    cycles.clear();
    isolated.clear();
    Nef::Halffacet_cycle_const_iterator fc;
    CGAL_forall_facet_cycles_of(fc, f) {
      // A cycle is a loop of sphere-map edges, or a sphere loop for a vertex alone inside the
      // facet, where another part of the boundary touches it (a sphere inside a box touching
      // its face): that vertex becomes a corner of the facet's triangles, so the result says
      // that it touches itself there.
      if (fc.is_shalfloop()) {
        auto vertex = Nef::SHalfloop_const_handle(fc)->incident_sface()->center_vertex();
        isolated.emplace_back(vertex->point(), index.at(vertex));
        continue;
      }
      Nef::SHalfedge_const_handle first(fc);
      Nef::SHalfedge_around_facet_const_circulator start(first), end(start);
      Cycle& cycle = cycles.emplace_back();
      CGAL_For_all(start, end) {
        auto vertex = start->source()->center_vertex();
        cycle.emplace_back(vertex->point(), index.at(vertex));
      }
    }
    if (cycles.empty()) throw std::runtime_error("Nef result has a facet without a boundary");
    const auto outward = f->twin()->plane().orthogonal_vector();
    if (cycles.size() == 1 && cycles[0].size() == 3 && isolated.empty()) {
      const Cycle& c = cycles[0];
      auto normal = CGAL::cross_product(c[1].first - c[0].first, c[2].first - c[0].first);
      bool flip = CGAL::is_negative(normal * outward);
      triangles.push_back({c[0].second, flip ? c[2].second : c[1].second, flip ? c[1].second : c[2].second});
      continue;
    }
    // Project along the axis where the normal is largest (the projection of the facet then has the largest area).
    const auto ax = CGAL::abs(outward.x()), ay = CGAL::abs(outward.y()), az = CGAL::abs(outward.z());
    if (az >= ax && az >= ay)
      triangulate_facet<CGAL::Projection_traits_xy_3<ExactKernel>>(cycles, isolated, outward, triangles);
    else if (ay >= ax)
      triangulate_facet<CGAL::Projection_traits_xz_3<ExactKernel>>(cycles, isolated, outward, triangles);
    else
      triangulate_facet<CGAL::Projection_traits_yz_3<ExactKernel>>(cycles, isolated, outward, triangles);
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
