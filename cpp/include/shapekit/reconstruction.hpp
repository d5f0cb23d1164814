#pragma once
// Surface reconstruction from point clouds on CGAL (target shapekit::cgal, GPL-3.0-or-later).
// CGAL types stay out of this header: callers see plain arrays.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "shapekit/csg.hpp"

namespace shapekit::reconstruction {

// How CGAL's Poisson implicit function is turned into triangles.
enum class PoissonMesher {
  // The function sampled at the corners of a grid of `voxel_size` cubes, only in blocks of 8^3
  // cubes the surface passes through (those holding input points, grown across every block face
  // the zero set crosses, so the result is closed), contoured by shapekit's marching cubes on all
  // cores. Each thread walks the triangulation from the cell of its previous sample.
  marching_cubes,
  // CGAL's surface mesher (make_surface_mesh, Delaunay refinement of the surface, one thread)
  // with the default criteria: angle 20 degrees, radius 30 and distance 0.375 times `spacing`.
  surface_mesher,
};

struct PoissonOptions {
  double spacing = 0;  // world units; <= 0: CGAL's average spacing over 6 neighbours
  PoissonMesher mesher = PoissonMesher::marching_cubes;
  double voxel_size = 0;  // marching cubes only, world units; <= 0: `spacing`
  // Relative residual |Ax - b| / |b| at which the conjugate gradient stops; <= 0: CGAL's
  // default (machine epsilon, i.e. until no further progress).
  double solver_tolerance = 1e-6;
};

struct PoissonResult {
  csg::MeshArrays mesh;
  // Wall-clock seconds per phase, in order: "spacing", "refinement" (inserting the points and
  // CGAL's Delaunay refinement), "assembly", "solve" (conjugate gradient) and "contouring".
  std::vector<std::pair<std::string, double>> seconds;
  std::size_t solver_iterations = 0;
  std::size_t triangulation_vertices = 0;
  double spacing = 0;     // the spacing used, world units
  double voxel_size = 0;  // marching cubes only
};

// CGAL's Poisson surface reconstruction (Kazhdan et al. 2006, CGAL's Delaunay-refinement
// variant): an implicit function solved over a Delaunay mesh refined around the points, shifted
// to be 0 at the median of its values at the points and negative inside, then contoured by
// `options.mesher`. Needs oriented normals (n x 3, pointing out). Triangles are wound outward.
// Throws InvalidInput on bad input and if the solver or mesher fails.
PoissonResult poisson(const double* xyz, const double* normals, std::size_t n, const PoissonOptions& options);

// CGAL's advancing-front surface reconstruction (Cohen-Steiner & Da): triangles of the 3-d
// Delaunay triangulation chosen greedily by plausibility; needs no normals. `radius_ratio_bound`
// and `beta` are CGAL's parameters (defaults 5 and 0.52). Output vertices are the input points
// (unused ones are kept, so indices match the cloud).
csg::MeshArrays advancing_front(const double* xyz, std::size_t n, double radius_ratio_bound, double beta);

}  // namespace shapekit::reconstruction
