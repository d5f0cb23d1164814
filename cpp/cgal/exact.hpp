#pragma once
// CGAL types behind shapekit::csg::ExactSolid, shared by the corefinement (boolean.cpp) and
// Nef (nef.cpp) files of this area. Nef_polyhedron_3 is only forward-declared here: its
// headers take long to compile, so only nef.cpp includes them.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <array>
#include <memory>
#include <vector>

#include "shapekit/csg.hpp"

namespace shapekit::csg {

using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactPoint = ExactKernel::Point_3;
using ExactMesh = CGAL::Surface_mesh<ExactPoint>;

struct NefSolid;  // wraps CGAL::Nef_polyhedron_3<ExactKernel>

struct ExactSolid::Impl {
  // Closed, outward, 2-manifold triangle meshes with disjoint interiors whose union is the
  // solid; one for most solids, two for a symmetric difference by corefinement (A − B and
  // B − A touch along the intersection curves, so they cannot share one manifold mesh).
  std::vector<ExactMesh> shells;
  // The Nef form, when known (built by the Nef engine, or converted for it). A solid whose
  // boundary is not a 2-manifold has no shells, only this and its triangle soup.
  // Filled on first use by nef_of (hence mutable: a cache, not part of the value).
  mutable std::shared_ptr<const NefSolid> nef;
  std::vector<ExactPoint> soup_points;
  std::vector<std::array<std::size_t, 3>> soup_triangles;
  Engine built_by = Engine::Auto;
};

// A solid held as these shells (empty ones dropped), built by `built_by` (boolean.cpp).
std::shared_ptr<ExactSolid::Impl> solid_of(std::vector<ExactMesh> shells, Engine built_by);

// The Nef engine (nef.cpp). The Nef form of a solid (built from its shells if not yet known).
std::shared_ptr<const NefSolid> nef_of(const ExactSolid::Impl& solid);
// a op b on Nef polyhedra, regularised (interior, then closure: no dangling faces or edges),
// as a solid: shells when its boundary is a 2-manifold, else the soup only.
std::shared_ptr<const ExactSolid::Impl> nef_boolean(const NefSolid& a, const NefSolid& b, BooleanOp op);
// The Nef form moved by an affine map (for solids that have no shells to move).
std::shared_ptr<const NefSolid> nef_transformed(const NefSolid& nef, const ExactKernel::Aff_transformation_3& affine);

}  // namespace shapekit::csg
