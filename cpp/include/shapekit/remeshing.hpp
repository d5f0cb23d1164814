#pragma once
// Isotropic remeshing and hole filling on CGAL Polygon Mesh Processing (part of the
// shapekit::cgal target, GPL-3.0-or-later). CGAL types stay out of this header.
#include <cstddef>
#include <vector>

#include "shapekit/csg.hpp"
#include "shapekit/types.hpp"

namespace shapekit::remeshing {

// Botsch-Kobbelt isotropic remeshing (PMP::isotropic_remeshing: split, collapse, flip,
// tangential relaxation, projection) of a triangle mesh towards edges of target_edge_length.
// protect_boundary: boundary edges are first split to below 4/3 of the target and then kept.
// Throws InvalidInput for non-triangles or a non-positive target.
csg::MeshArrays isotropic_remesh(const double* points, std::size_t n_vertices, FaceListView faces,
                                 double target_edge_length, int iterations, bool protect_boundary);

struct HoleFilling {
  csg::MeshArrays mesh;           // the input's vertices and faces first, then the patches'
  std::vector<Index> hole_edges;  // per boundary loop of the input: its number of edges
  std::vector<char> filled;       // per loop: 1 when a patch closes it
};

// Closes every boundary loop with at most max_hole_edges edges (0: all) by
// PMP::triangulate_hole (minimum-area triangulation avoiding degenerate faces), then refines the
// patch to the density around it (refine) and fairs it to be smooth with its surroundings (fair,
// a sparse Eigen solve; falls back to the refined patch when the solver fails).
HoleFilling fill_holes(const double* points, std::size_t n_vertices, FaceListView faces, std::size_t max_hole_edges,
                       bool refine, bool fair);

}  // namespace shapekit::remeshing
