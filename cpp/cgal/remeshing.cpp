#include "shapekit/remeshing.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include "degenerate.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/mesh_arrays.hpp"
#include "surface_mesh.hpp"

namespace shapekit::remeshing {

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = cgal_detail::EpickSurfaceMesh;
using Halfedge = SurfaceMesh::Halfedge_index;

// The mesh's points as CGAL's remesher reads and moves them, with a cancellation point every
// 64 reads: the remesher has no callback, and it reads points in every one of its loops. Its
// projection onto the input reads one point per closest-point query (~0.1 ms each on 80k
// faces), so reads come slowly there: 4096 of them took 0.4 s between two polls.
struct InterruptiblePoints {
  using key_type = SurfaceMesh::Vertex_index;
  using value_type = Kernel::Point_3;
  using reference = const Kernel::Point_3&;
  using category = boost::read_write_property_map_tag;

  SurfaceMesh* mesh;
  std::size_t* reads;
  double expected_reads;  // progress: 1 - exp(-reads / expected_reads), 63% at the estimate

  friend reference get(const InterruptiblePoints& map, key_type v) {
    if (++*map.reads % 64 == 0) {
      report_progress(1.0 - std::exp(-double(*map.reads) / map.expected_reads));
      interruption_point();
    }
    return map.mesh->point(v);
  }
  friend void put(const InterruptiblePoints& map, key_type v, const value_type& p) { map.mesh->point(v) = p; }
};

// The kernel with a cancellation point every 256 scalar products. Between two iterations the
// remesher's tangential relaxation finds each vertex's normal from its faces' normals alone (CGAL's
// most visible normal, scalar products without a point read): ~0.1 s on 80k faces without a
// poll, 0.2-0.4 s on a loaded machine. Default-constructed copies (which CGAL makes where it
// takes no traits) count nothing.
struct InterruptibleKernel : Kernel {
  struct Compute_scalar_product_3 : Kernel::Compute_scalar_product_3 {
    std::size_t* products = nullptr;
    template <class... Args>
    decltype(auto) operator()(const Args&... args) const {
      if (products && ++*products % 256 == 0) interruption_point();
      return Kernel::Compute_scalar_product_3::operator()(args...);
    }
  };
  std::size_t* products = nullptr;
  Compute_scalar_product_3 compute_scalar_product_3_object() const {
    Compute_scalar_product_3 functor;
    functor.products = products;
    return functor;
  }
};

csg::MeshArrays to_arrays(SurfaceMesh& mesh) {
  mesh.collect_garbage();
  csg::MeshArrays out;
  out.points.reserve(3 * mesh.number_of_vertices());
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.points.insert(out.points.end(), {p.x(), p.y(), p.z()});
  }
  out.faces.offsets.reserve(mesh.number_of_faces() + 1);
  for (const auto f : mesh.faces()) append_face(out.faces, CGAL::vertices_around_face(mesh.halfedge(f), mesh));
  return out;
}

// The power of two that brings the points' bounding box to a diagonal near 1. Remeshing does
// not depend on the scale, but CGAL's squared lengths and areas underflow to 0 for a mesh of
// size 1e-190 and overflow for 1e200 (a segfault either way); scaled by a power of two, every
// coordinate keeps its bits.
int scale_exponent(const double* points, std::size_t n_vertices) {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t v = 0; v < n_vertices; ++v)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], points[3 * v + d]), hi[d] = std::max(hi[d], points[3 * v + d]);
  double half_extent = 0;  // halved first: hi - lo may overflow
  for (int d = 0; d < 3; ++d) half_extent = std::max(half_extent, hi[d] / 2 - lo[d] / 2);
  return half_extent > 0 ? std::ilogb(half_extent) + 1 : 0;
}

// Faces whose squared edge lengths or doubled area underflow in doubles (after scaling): not
// degenerate for the exact predicates, but zero for CGAL's inexact constructions.
void refuse_tiny_faces(const char* what, const SurfaceMesh& mesh) {
  for (const auto f : mesh.faces()) {
    std::array<Kernel::Point_3, 3> p;
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) p[k++] = mesh.point(v);
    const Kernel::Vector_3 a = p[1] - p[0], b = p[2] - p[0];
    const double area2 = CGAL::cross_product(a, b).squared_length();
    if (!(a.squared_length() > 0 && b.squared_length() > 0 && (p[2] - p[1]).squared_length() > 0 && area2 > 0))
      throw InvalidInput(std::string(what) + ": face " + std::to_string(static_cast<std::size_t>(f)) +
                         " is too small against the mesh's size for double precision (its area rounds to 0)");
  }
}

}  // namespace

csg::MeshArrays isotropic_remesh(const double* points, std::size_t n_vertices, FaceListView faces,
                                 double target_edge_length, int iterations, bool protect_boundary) {
  if (!(std::isfinite(target_edge_length) && target_edge_length > 0))
    throw InvalidInput("target_edge_length must be positive, got " + std::to_string(target_edge_length));
  if (iterations < 1) throw InvalidInput("iterations must be at least 1, got " + std::to_string(iterations));
  validate_points(points, n_vertices);
  const int exponent = scale_exponent(points, n_vertices);
  std::vector<double> scaled(points, points + 3 * n_vertices);
  for (double& x : scaled) x = std::ldexp(x, -exponent);
  target_edge_length = std::ldexp(target_edge_length, -exponent);
  if (!(target_edge_length * target_edge_length > 0) || !std::isfinite(target_edge_length * target_edge_length))
    throw InvalidInput("target_edge_length is too small or too large against the mesh's size for double precision");
  SurfaceMesh mesh = cgal_detail::triangle_surface_mesh("isotropic remeshing", scaled.data(), n_vertices, faces);
  cgal_detail::refuse_flat_closed_components("isotropic remeshing: the mesh", mesh);
  // Tangential relaxation divides by the area of the faces around a vertex: zero-area faces
  // crash it (a segfault, on an open flat mesh with repeated vertices).
  cgal_detail::refuse_degenerate_faces("isotropic remeshing: the mesh", mesh);
  refuse_tiny_faces("isotropic remeshing: the mesh", mesh);
  if (protect_boundary) {
    // Protected edges longer than 4/3 of the target would stop the remesher; split them first.
    std::vector<SurfaceMesh::Edge_index> border;
    for (const auto e : mesh.edges())
      if (mesh.is_border(e)) border.push_back(e);
    PMP::split_long_edges(border, target_edge_length, mesh);
  }
  // The remesher reads points some tens of times per face and iteration (measured: 21 per input
  // face coarsening a sphere 7x, more than 60 per output face refining one 25x), of the input's
  // faces and the result's (area / equilateral triangles of the target): an estimate within a
  // few times, so the progress approaches 1 without reaching it before the end.
  constexpr double kReadsPerFace = 40;
  double area = 0;
  for (const auto f : mesh.faces()) area += PMP::face_area(f, mesh);
  const double faces_after = area / (0.25 * std::sqrt(3.0) * target_edge_length * target_edge_length);
  const double expected = kReadsPerFace * iterations * (double(mesh.number_of_faces()) + faces_after) + 4096;
  std::size_t reads = 0, products = 0;
  InterruptibleKernel kernel;
  kernel.products = &products;
  PMP::isotropic_remeshing(mesh.faces(), target_edge_length, mesh,
                           CGAL::parameters::number_of_iterations(static_cast<unsigned int>(iterations))
                               .protect_constraints(protect_boundary)
                               .vertex_point_map(InterruptiblePoints{&mesh, &reads, expected})
                               .geom_traits(kernel));
  csg::MeshArrays out = to_arrays(mesh);
  for (double& x : out.points) x = std::ldexp(x, exponent);
  return out;
}

HoleFilling fill_holes(const double* points, std::size_t n_vertices, FaceListView faces, std::size_t max_hole_edges,
                       bool refine, bool fair) {
  SurfaceMesh mesh = cgal_detail::triangle_surface_mesh("hole filling", points, n_vertices, faces);
  std::vector<Halfedge> loops;  // one border half-edge per boundary loop
  {
    std::vector<char> seen(mesh.number_of_halfedges(), 0);
    for (const auto h : mesh.halfedges()) {
      if (!mesh.is_border(h) || seen[h.idx()]) continue;
      loops.push_back(h);
      for (auto walk = h; !seen[walk.idx()]; walk = mesh.next(walk)) seen[walk.idx()] = 1;
    }
  }
  HoleFilling result;
  for (const Halfedge h : loops) {
    Index n_edges = 0;
    for (auto walk = h;;) {
      ++n_edges;
      walk = mesh.next(walk);
      if (walk == h) break;
    }
    result.hole_edges.push_back(n_edges);
    if (max_hole_edges && static_cast<std::size_t>(n_edges) > max_hole_edges) {
      result.filled.push_back(0);
      continue;
    }
    std::vector<SurfaceMesh::Face_index> patch_faces;
    std::vector<SurfaceMesh::Vertex_index> patch_vertices;
    if (fair) {
      PMP::triangulate_refine_and_fair_hole(mesh, h, std::back_inserter(patch_faces),
                                            std::back_inserter(patch_vertices));
    } else if (refine) {
      PMP::triangulate_and_refine_hole(mesh, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices));
    } else {
      PMP::triangulate_hole(mesh, h, std::back_inserter(patch_faces));
    }
    // A failed fairing still leaves the refined patch: the hole is closed when h is no longer a
    // border half-edge.
    result.filled.push_back(!mesh.is_border(h) ? 1 : 0);
  }
  result.mesh = to_arrays(mesh);
  return result;
}

}  // namespace shapekit::remeshing
