// Exact solids and Boolean operations by CGAL PMP corefinement on the exact kernel, with the
// Nef engine (nef.cpp) as the general path (GPL-3.0-or-later).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/boost/graph/helpers.h>
#include <algorithm>
#include <array>
#include <boost/optional.hpp>
#include <cmath>
#include <iterator>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <tbb/parallel_invoke.h>
#include <tuple>
#include <vector>

#include "coplanar_snap.hpp"
#include "degenerate.hpp"
#include "exact.hpp"
#include "rounding.hpp"
#include "self_intersections.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/mesh_arrays.hpp"

namespace shapekit::csg {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Impl = ExactSolid::Impl;

using cgal_detail::face_list;

// The checks run on double coordinates beside the exact points of the one mesh an operand is
// converted to: the inputs are doubles, so exact predicates on them (Epick) decide exactly as
// on the lazy exact kernel, at a fraction of the cost (no reference-counted lazy numbers:
// measured 100 ms -> 23 ms per 5k-face operand), and the half-edge structure is built once
// for the checks and the corefinement alike.
using CheckKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CheckPoints = ExactMesh::Property_map<ExactMesh::Vertex_index, CheckKernel::Point_3>;

// The checks of ExactSolid::from_mesh, cheapest first. Face f of `mesh` is face f of the input:
// faces were added in order and none was removed.
// O(faces). Corefinement of an open operand segfaults, so this runs with check=False too.
void refuse_open(const std::string& operand, const ExactMesh& mesh) {
  if (CGAL::is_closed(mesh)) return;
  std::set<std::size_t> faces;
  std::size_t boundary = 0;
  for (auto h : mesh.halfedges())
    if (mesh.is_border(h)) {
      ++boundary;
      faces.insert(static_cast<std::size_t>(mesh.face(mesh.opposite(h))));
    }
  throw InvalidInput(operand + " is not closed: " + std::to_string(boundary) + " boundary edges (faces " +
                     face_list(faces, faces.size()) + "); shapekit.csg.repair stitches coincident edges");
}

using FacePairs = std::vector<std::pair<Index, Index>>;

// "operand a is self-intersecting: 12 face pairs (3, 17), (4, 17), (4, 18), (5, 20) and 8 more".
std::string self_intersecting(const std::string& operand, const FacePairs& pairs) {
  std::string shown;
  for (std::size_t i = 0; i < pairs.size() && i < 4; ++i)
    shown += (i ? ", " : "") + std::string("(") + std::to_string(static_cast<std::size_t>(pairs[i].first)) + ", " +
             std::to_string(static_cast<std::size_t>(pairs[i].second)) + ")";
  if (pairs.size() > 4) shown += " and " + std::to_string(pairs.size() - 4) + " more";
  return operand + " is self-intersecting: " + std::to_string(pairs.size()) + " face pairs " + shown;
}

// The checks of an operand. Returns the intersecting face pairs if there are any and `mode` is
// Autorefine (else throws); without `check`, only closedness, degenerate and flat faces and the
// self-intersection test (for Autorefine). `progress` counts one unit per face for the
// self-intersection test.
FacePairs check_solid(const std::string& operand, const ExactMesh& mesh, const CheckPoints& points, bool check,
                      SelfIntersecting mode, ProgressCounter* progress) {
  refuse_open(operand, mesh);
  cgal_detail::refuse_degenerate_faces(operand, mesh, points);
  if (!check) cgal_detail::refuse_flat_closed_components(operand, mesh, points);
  if (!cgal_detail::mesh_self_intersections(mesh, points, {}, /*first_only=*/true, progress).empty()) {
    FacePairs pairs = cgal_detail::mesh_self_intersections(mesh, points);
    if (mode == SelfIntersecting::Autorefine) {
      // Autorefinement, like corefinement, crashes on closed surfaces that enclose no volume.
      if (check) cgal_detail::refuse_flat_closed_components(operand, mesh, points);
      return pairs;
    }
    throw InvalidInput(self_intersecting(operand, pairs) +
                       " (see shapekit.csg.self_intersections; self_intersecting='autorefine' takes the union of "
                       "its shells, shapekit.csg.repair removes them)");
  }
  if (!check) return {};
  // One closed, self-intersection-free shell bounds a volume (its inside or, if inward, its
  // outside, refused below); only nested or disjoint shells need CGAL's nesting test.
  std::vector<std::size_t> component(mesh.number_of_faces());
  auto component_map = CGAL::make_property_map(component);
  if (PMP::connected_components(mesh, component_map) > 1 &&
      !PMP::does_bound_a_volume(mesh, CGAL::parameters::vertex_point_map(points).geom_traits(CheckKernel())))
    throw InvalidInput(operand +
                       " is inconsistently oriented: its shells do not bound a volume (nested shells must "
                       "alternate in orientation; shapekit.csg.repair orients them)");
  // CGAL accepts a shell wound inward (it bounds the complement); corefinement would then
  // compute with the unbounded complement, so refuse it (a double sum: only a solid of
  // near-zero volume could be misjudged).
  // (PMP::volume takes its volume functor from the mesh's own point type, so the sum is here.)
  const CheckKernel::Point_3 origin(0, 0, 0);
  double volume = 0;
  for (auto f : mesh.faces()) {
    const auto h = mesh.halfedge(f);
    volume += CGAL::volume(origin, points[mesh.source(h)], points[mesh.target(h)], points[mesh.target(mesh.next(h))]);
  }
  if (volume < 0)
    throw InvalidInput(operand +
                       " is inward-oriented (negative volume); reverse its faces "
                       "(shapekit.repair.orient_outward)");
  return {};
}

// Resolves the crossings `pairs` of `mesh` (closed, no degenerate faces) exactly, as
// SelfIntersecting::Autorefine describes, and checks the result on its exact points; throws
// InvalidInput naming `operand`, the crossing input faces and what is wrong. O((n + k) log n)
// for n faces and k intersection edges, as a corefinement.
void autorefine(const std::string& operand, ExactMesh& mesh, const FacePairs& pairs) {
  const std::string crossing = self_intersecting(operand, pairs);
  const std::string refused =
      crossing + ", and self_intersecting='autorefine' cannot resolve it into the boundary of a volume: ";
  if (!PMP::experimental::autorefine_and_remove_self_intersections(mesh))
    throw InvalidInput(refused +
                       "more than two sheets cross along one curve, or coplanar sheets overlap with opposite "
                       "orientations (see shapekit.csg.self_intersections)");
  mesh.collect_garbage();
  if (!CGAL::is_closed(mesh))
    throw InvalidInput(refused + "the refined surface is open (see shapekit.csg.self_intersections)");
  for (auto v : mesh.vertices())
    if (PMP::is_non_manifold_vertex(v, mesh)) {
      const auto& p = mesh.point(v);
      throw InvalidInput(refused + "its shells touch at the point (" + std::to_string(CGAL::to_double(p.x())) + ", " +
                         std::to_string(CGAL::to_double(p.y())) + ", " + std::to_string(CGAL::to_double(p.z())) +
                         "), where the refined surface is not a 2-manifold (engine='nef' takes such solids as "
                         "separate operands)");
    }
  cgal_detail::refuse_degenerate_faces(operand + " (autorefined)", mesh, mesh.points());
  if (PMP::does_self_intersect(mesh)) throw InvalidInput(refused + "the refined surface still intersects itself");
  if (!PMP::does_bound_a_volume(mesh))
    throw InvalidInput(refused +
                       "the refined shells do not bound a volume (a shell inside another must be wound inward)");
  if (PMP::volume(mesh) < 0) throw InvalidInput(refused + "the refined surface is inward-oriented (negative volume)");
}

// The input as one exact mesh, checked on its double coordinates (a vertex property removed
// again before the mesh is returned); face f is input face f. O(n) plus the checks.
// With `progress`, one unit per face for the conversion and one for the self-intersection test.
ExactMesh to_exact(const std::string& operand, const double* points, std::size_t n_vertices, FaceListView faces,
                   bool check, SelfIntersecting mode, ProgressCounter* progress) {
  validate_faces(faces, n_vertices);
  validate_points(points, n_vertices);
  ExactMesh mesh;
  mesh.reserve(n_vertices, faces.n_corners() / 2, faces.n_faces);
  for (std::size_t v = 0; v < n_vertices; ++v)
    mesh.add_vertex(ExactPoint(points[3 * v], points[3 * v + 1], points[3 * v + 2]));
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    if (faces.size(f) != 3)
      throw InvalidInput(operand + " is not a triangle mesh: face " + std::to_string(f) + " has " +
                         std::to_string(faces.size(f)) + " corners");
    const Index* c = faces.indices + faces.offsets[f];
    using V = ExactMesh::Vertex_index;
    if (mesh.add_face(V(c[0]), V(c[1]), V(c[2])) == ExactMesh::null_face())
      throw InvalidInput(operand + " is inconsistently oriented or not manifold at face " + std::to_string(f) +
                         " (its edges clash with earlier faces); build a shapekit.Mesh first");
  }
  CheckPoints as_double = mesh.add_property_map<ExactMesh::Vertex_index, CheckKernel::Point_3>("v:check").first;
  for (auto v : mesh.vertices()) {
    const double* p = points + 3 * static_cast<std::size_t>(v);
    as_double[v] = CheckKernel::Point_3(p[0], p[1], p[2]);
  }
  if (progress) progress->add(faces.n_faces);
  FacePairs crossing;
  if (check || mode == SelfIntersecting::Autorefine) {
    crossing = check_solid(operand, mesh, as_double, check, mode, progress);
  } else {
    // Unchecked operands still must not crash corefinement: the O(faces) degenerate cases.
    refuse_open(operand, mesh);
    cgal_detail::refuse_degenerate_faces(operand, mesh, as_double);
    cgal_detail::refuse_flat_closed_components(operand, mesh, as_double);
  }
  mesh.remove_property_map(as_double);
  if (!crossing.empty()) autorefine(operand, mesh, crossing);
  return mesh;
}

// Corefinement's progress callbacks, its phases weighted by their share of a typical run: the
// fraction done (shapekit/interrupt.hpp) and a cancellation point every 64 steps. CGAL copies
// the visitor, so its counts live in a shared state.
struct ProgressVisitor : PMP::Corefinement::Default_visitor<ExactMesh> {
  struct Phase {
    double begin = 0, end = 0;
    std::size_t steps = 0, done = 0;
  };
  std::shared_ptr<Phase> phase = std::make_shared<Phase>();

  void start(double begin, double end, std::size_t steps) const {
    *phase = Phase{begin, end, steps, 0};
    report_progress(begin);
    interruption_point();
  }
  void step() const {
    Phase& p = *phase;
    if (++p.done % 64 != 0) return;
    if (p.steps) report_progress(p.begin + (p.end - p.begin) * std::min(1.0, double(p.done) / double(p.steps)));
    interruption_point();
  }
  void start_filtering_intersections() const { start(0.0, 0.4, 0); }
  void progress_filtering_intersections(double d) const {
    report_progress(0.4 * d);
    interruption_point();
  }
  void start_handling_edge_face_intersections(std::size_t n) const { start(0.4, 0.55, n); }
  void edge_face_intersections_step() const { step(); }
  void start_handling_intersection_of_coplanar_faces(std::size_t n) const { start(0.55, 0.6, n); }
  void intersection_of_coplanar_faces_step() const { step(); }
  void start_triangulating_faces(std::size_t n) const { start(0.6, 0.85, n); }
  void triangulating_faces_step() const { step(); }
  void start_building_output() const { start(0.85, 1.0, 0); }
  void build_output_step() const { step(); }
};

// a op b by one corefinement of copies of the operands (corefinement refines its inputs), or
// nullptr where CGAL refuses: an operand of several touching shells, or a result that would
// not be 2-manifold. O((n + k) log n) for n faces and k intersection edges, exact predicates
// and constructions.
// With `consume`, the caller holds the only references to a and b and drops them after the
// call: their meshes are moved in instead of copied (saving two copies of the operands) and
// are left refined or empty, even where corefinement refuses.
std::shared_ptr<Impl> corefine(const Impl& a, const Impl& b, BooleanOp op, bool for_chaining, bool consume) {
  if (a.shells.size() != 1 || b.shells.size() != 1) return nullptr;
  ExactMesh ma = consume ? std::move(const_cast<ExactMesh&>(a.shells[0])) : a.shells[0];
  ExactMesh mb = consume ? std::move(const_cast<ExactMesh&>(b.shells[0])) : b.shells[0];
  // The result is written into the copy of a (CGAL reuses its faces outside b in place
  // instead of building a third mesh); a symmetric difference's second half into b's copy.
  std::array<boost::optional<ExactMesh*>, 4> wanted;  // union, intersection, a − b, b − a
  switch (op) {
    case BooleanOp::Union: wanted[0] = &ma; break;
    case BooleanOp::Intersection: wanted[1] = &ma; break;
    case BooleanOp::Difference: wanted[2] = &ma; break;
    case BooleanOp::SymmetricDifference: wanted[2] = &ma, wanted[3] = &mb; break;
  }
  const std::array<bool, 4> built =
      PMP::corefine_and_compute_boolean_operations(ma, mb, wanted, CGAL::parameters::visitor(ProgressVisitor()));
  for (std::size_t i = 0; i < 4; ++i)
    if (wanted[i] && !built[i]) return nullptr;
  std::vector<ExactMesh> shells{std::move(ma)};
  if (op == BooleanOp::SymmetricDifference) shells.push_back(std::move(mb));
  for (ExactMesh& shell : shells)
    if (shell.has_garbage()) shell.collect_garbage();
  // New intersection points are lazy: a DAG of the constructions that made them, with wide
  // intervals. Chained operations would re-evaluate ever deeper DAGs exactly wherever a
  // filter fails; computing each point exactly once here prunes the DAG and tightens its
  // interval, so later predicates mostly decide on intervals. O(k) for k new points.
  if (for_chaining)
    for (ExactMesh& shell : shells)
      for (auto v : shell.vertices()) CGAL::exact(shell.point(v));
  return solid_of(std::move(shells), Engine::Corefine);
}

// The bounding box of a solid's shells (conservative: CGAL's boxes of exact points are
// rounded outward, so touching solids always overlap here).
CGAL::Bbox_3 bounds(const Impl& solid) {
  CGAL::Bbox_3 box;
  for (const ExactMesh& shell : solid.shells)
    for (auto v : shell.vertices()) box += shell.point(v).bbox();
  for (const ExactPoint& p : solid.soup_points) box += p.bbox();
  return box;
}

// a op b without any engine when the operands' boxes are apart: the union (and symmetric
// difference) is both shells side by side, the difference is a, the intersection empty.
// O(n); frequent in CSG trees (parts placed apart), and it never rounds anything.
std::shared_ptr<const Impl> apart(const ExactSolid& a, const ExactSolid& b, BooleanOp op) {
  if (CGAL::do_overlap(bounds(a.impl()), bounds(b.impl()))) return nullptr;
  switch (op) {
    case BooleanOp::Intersection: return std::make_shared<Impl>();
    case BooleanOp::Difference: return std::make_shared<Impl>(a.impl());
    case BooleanOp::Union:
    case BooleanOp::SymmetricDifference: break;
  }
  if (!a.is_manifold() || !b.is_manifold()) return nullptr;  // Nef-only solids: let Nef join them
  auto out = std::make_shared<Impl>(a.impl());
  out->nef.reset();
  if (out->shells.size() == 1 && b.impl().shells.size() == 1)
    out->shells[0] += b.impl().shells[0];  // one mesh of disjoint components: corefinement takes it
  else
    out->shells.insert(out->shells.end(), b.impl().shells.begin(), b.impl().shells.end());
  return out;
}

const char* op_name(BooleanOp op) {
  switch (op) {
    case BooleanOp::Union: return "union";
    case BooleanOp::Difference: return "difference";
    case BooleanOp::Intersection: return "intersection";
    case BooleanOp::SymmetricDifference: return "symmetric difference";
  }
  return "?";
}

}  // namespace

std::shared_ptr<Impl> solid_of(std::vector<ExactMesh> shells, Engine built_by) {
  auto impl = std::make_shared<Impl>();
  for (auto& shell : shells)
    if (shell.number_of_faces() > 0) impl->shells.push_back(std::move(shell));
  impl->built_by = built_by;
  return impl;
}

ExactSolid::ExactSolid() : impl_(std::make_shared<Impl>()) {}

namespace {

// The units of an operand's checks for its progress counter: one a face for the conversion
// and, where the self-intersection test runs, one a face for it.
std::size_t check_units(std::size_t n_faces, bool check, SelfIntersecting mode) {
  return (check || mode == SelfIntersecting::Autorefine ? 2 : 1) * n_faces;
}

ExactSolid solid_from_mesh(const std::string& name, const double* points, std::size_t n_vertices, FaceListView faces,
                           bool check, SelfIntersecting self_intersecting, ProgressCounter* progress) {
  std::vector<ExactMesh> shells;
  shells.push_back(to_exact(name, points, n_vertices, faces, check, self_intersecting, progress));
  return ExactSolid(solid_of(std::move(shells), Engine::Auto));
}

}  // namespace

ExactSolid ExactSolid::from_mesh(const std::string& name, const double* points, std::size_t n_vertices,
                                 FaceListView faces, bool check, SelfIntersecting self_intersecting) {
  // Reports into the current progress stage, as the two-operand Boolean's checks do.
  ProgressCounter progress(check_units(faces.n_faces, check, self_intersecting));
  return solid_from_mesh(name, points, n_vertices, faces, check, self_intersecting, &progress);
}

namespace {

// Copies of a and b with their nearly coplanar faces made exactly coplanar (coplanar_snaps,
// within kSliverTolerance times the diagonal of their joint box), or nothing where no point
// moves (then a and b are used as they are). Manifold solids of one mesh each only.
std::optional<std::pair<ExactSolid, ExactSolid>> snapped_coplanar(const ExactSolid& a, const ExactSolid& b) {
  if (a.impl().shells.size() != 1 || b.impl().shells.size() != 1) return std::nullopt;
  const std::vector<CoplanarSnap> snaps = coplanar_snaps(a.impl().shells[0], b.impl().shells[0], kSliverTolerance);
  if (snaps.empty()) return std::nullopt;
  std::shared_ptr<Impl> moved[2] = {std::make_shared<Impl>(a.impl()), std::make_shared<Impl>(b.impl())};
  for (auto& solid : moved) solid->nef.reset();
  for (const CoplanarSnap& s : snaps) moved[s.operand]->shells[0].point(s.vertex) = s.point;
  return std::make_pair(ExactSolid(moved[0]), ExactSolid(moved[1]));
}

// a op b (ExactSolid::boolean); with `consume` (see corefine) nothing if corefinement refused
// where the engine would fall back to Nef: the caller must rebuild the operands for that.
// With `snap`, nearly coplanar faces of the operands are first made coplanar (snapped_coplanar).
std::optional<ExactSolid> boolean_of(const ExactSolid& a, const ExactSolid& b, BooleanOp op, Engine engine,
                                     bool for_chaining, bool consume, bool snap = true) {
  // An empty operand decides the result without any engine.
  if (b.is_empty()) return op == BooleanOp::Intersection ? ExactSolid() : a;
  if (a.is_empty()) return op == BooleanOp::Union || op == BooleanOp::SymmetricDifference ? b : ExactSolid();
  if (auto result = apart(a, b, op)) return ExactSolid(result);
  if (auto snapped = snap ? snapped_coplanar(a, b) : std::nullopt) {
    return boolean_of(snapped->first, snapped->second, op, engine, for_chaining, /*consume=*/false, /*snap=*/false);
  }
  if (engine != Engine::Nef) {
    const bool one_mesh_each = a.impl().shells.size() == 1 && b.impl().shells.size() == 1;
    if (auto result = corefine(a.impl(), b.impl(), op, for_chaining, consume)) return ExactSolid(result);
    if (engine == Engine::Corefine)
      throw InvalidInput(
          std::string("corefinement refused the ") + op_name(op) +
          (a.is_manifold() && b.is_manifold() && one_mesh_each
               ? ": its result would not be a 2-manifold (solids touching along an edge or at a vertex)"
               : ": an operand is not one 2-manifold mesh (a non-manifold or symmetric-difference result)") +
          "; use engine='nef' or 'auto'");
    if (consume && one_mesh_each) return std::nullopt;
  }
  return ExactSolid(nef_boolean(*nef_of(a.impl()), *nef_of(b.impl()), op));
}

}  // namespace

ExactSolid ExactSolid::boolean(const ExactSolid& other, BooleanOp op, Engine engine, bool for_chaining) const {
  return *boolean_of(*this, other, op, engine, for_chaining, /*consume=*/false);
}

ExactSolid ExactSolid::transformed(const double* m) const {
  // A translation (the common placement in CSG trees) as CGAL's translation, whose exact form
  // is three sums a point instead of nine products and nine sums: the same exact points.
  const bool translation = m[0] == 1 && m[1] == 0 && m[2] == 0 && m[4] == 0 && m[5] == 1 && m[6] == 0 && m[8] == 0 &&
                           m[9] == 0 && m[10] == 1;
  const ExactKernel::Aff_transformation_3 affine =
      translation
          ? ExactKernel::Aff_transformation_3(CGAL::TRANSLATION, ExactKernel::Vector_3(m[3], m[7], m[11]))
          : ExactKernel::Aff_transformation_3(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11]);
  const bool mirrors = affine.is_odd();
  auto out = std::make_shared<Impl>(*impl_);
  out->nef.reset();  // rebuilt from the moved shells when needed
  // Each moved point is computed exactly here, once, as corefinement's new points are
  // (for_chaining): left lazy, the next Boolean paid for it inside its predicates and its own
  // for_chaining pass, at several times the cost (the union of a moved 20k-face box and
  // sphere: 550 ms CPU, against 80 ms now plus, per operand, 72 ms here for a translation and
  // ~300 ms for a general matrix: the rationals' sums and products). O(n).
  for (auto& shell : out->shells) {
    for (auto v : shell.vertices()) {
      shell.point(v) = affine.transform(shell.point(v));
      CGAL::exact(shell.point(v));
    }
    if (mirrors) PMP::reverse_face_orientations(shell);
  }
  for (auto& p : out->soup_points) {
    p = affine.transform(p);
    CGAL::exact(p);
  }
  if (mirrors)
    for (auto& t : out->soup_triangles) std::swap(t[1], t[2]);
  if (out->shells.empty() && !out->soup_triangles.empty()) {
    // A non-manifold solid has only its Nef form: move that.
    out->nef = nef_transformed(*nef_of(*impl_), affine);
  }
  return ExactSolid(out);
}

MeshArrays ExactSolid::to_arrays(bool verify) const {
  MeshArrays result;
  auto push = [](std::vector<double>& points, const ExactPoint& p) {
    double r[3];
    const bool moved = round_point(p, r);
    points.insert(points.end(), {r[0], r[1], r[2]});
    return moved;
  };
  // Each shell rounded on its own (vertex v of the shell is point v), then cleaned with one
  // tolerance from the bounding box of everything.
  std::vector<std::vector<double>> points(impl_->shells.size());
  std::vector<std::vector<char>> was_moved(impl_->shells.size());
  std::vector<std::vector<Index>> triangles(impl_->shells.size());
  CGAL::Bbox_3 box;
  for (std::size_t s = 0; s < impl_->shells.size(); ++s) {
    const ExactMesh& shell = impl_->shells[s];
    std::vector<Index> index(shell.num_vertices(), -1);  // num_vertices counts removed ones too
    Index next = 0;
    for (auto v : shell.vertices()) {
      was_moved[s].push_back(push(points[s], shell.point(v)));
      index[static_cast<std::size_t>(v)] = next++;
    }
    for (auto f : shell.faces())
      for (auto v : CGAL::vertices_around_face(shell.halfedge(f), shell))
        triangles[s].push_back(index[static_cast<std::size_t>(v)]);
    // The cleaning's choices follow the order of vertices and faces, so it starts from the
    // canonical order: the same exact solid gives the same arrays on every run. Points that
    // round to the same double keep the order of their exact coordinates.
    std::vector<const ExactPoint*> exact;
    exact.reserve(shell.number_of_vertices());
    for (auto v : shell.vertices()) exact.push_back(&shell.point(v));
    const std::vector<Index> old = canonical_order(points[s], triangles[s], [&](Index a, Index b) {
      return CGAL::compare_xyz(*exact[static_cast<std::size_t>(a)], *exact[static_cast<std::size_t>(b)]) ==
             CGAL::SMALLER;
    });
    std::vector<char> moved(old.size());
    for (std::size_t r = 0; r < old.size(); ++r) moved[r] = was_moved[s][static_cast<std::size_t>(old[r])];
    was_moved[s] = std::move(moved);
    for (std::size_t i = 0; i + 2 < points[s].size(); i += 3) box += point_box(&points[s][i]);
  }
  std::vector<double> soup;
  for (const ExactPoint& p : impl_->soup_points) push(soup, p);
  const double diagonal = diagonal_of(box);
  for (std::size_t s = 0; s < impl_->shells.size(); ++s) {
    if (diagonal > 0) {
      const CleanReport clean =
          clean_rounded(points[s], triangles[s], kSliverTolerance * diagonal, verify, was_moved[s]);
      result.clean.collapses += clean.collapses, result.clean.flips += clean.flips;
      result.clean.remaining += clean.remaining;
      result.clean.intersecting = result.clean.intersecting || clean.intersecting;
    }
    const Index base = static_cast<Index>(result.points.size() / 3);
    const auto shifted = [base](Index corner) { return base + corner; };
    result.points.insert(result.points.end(), points[s].begin(), points[s].end());
    const std::vector<Index>& shell = triangles[s];
    for (std::size_t t = 0; t < shell.size(); t += 3)
      append_face(result.faces, std::array<Index, 3>{shell[t], shell[t + 1], shell[t + 2]}, shifted);
  }
  const Index base = static_cast<Index>(result.points.size() / 3);
  result.points.insert(result.points.end(), soup.begin(), soup.end());
  for (const auto& t : impl_->soup_triangles)
    append_face(result.faces, t, [base](std::size_t corner) { return base + static_cast<Index>(corner); });
  canonical_order(result);
  return result;
}

double ExactSolid::volume() const {
  ExactKernel::FT total = 0;
  for (const ExactMesh& shell : impl_->shells) total += PMP::volume(shell);
  const ExactPoint origin = CGAL::ORIGIN;
  for (const auto& t : impl_->soup_triangles)
    total += CGAL::volume(origin, impl_->soup_points[t[0]], impl_->soup_points[t[1]], impl_->soup_points[t[2]]);
  return CGAL::to_double(total.exact());
}

std::size_t ExactSolid::n_faces() const {
  std::size_t n = impl_->soup_triangles.size();
  for (const ExactMesh& shell : impl_->shells) n += shell.number_of_faces();
  return n;
}

bool ExactSolid::is_empty() const { return n_faces() == 0; }
bool ExactSolid::is_manifold() const { return impl_->soup_triangles.empty(); }
Engine ExactSolid::engine() const { return impl_->built_by; }

MeshArrays boolean(const double* pa, std::size_t na, FaceListView fa, const double* pb, std::size_t nb, FaceListView fb,
                   BooleanOp op, Engine engine, bool check, SelfIntersecting self_intersecting) {
  return boolean(pa, na, fa, pb, nb, fb, op, engine, BooleanChecks{check, check, check}, self_intersecting);
}

MeshArrays boolean(const double* pa, std::size_t na, FaceListView fa, const double* pb, std::size_t nb, FaceListView fb,
                   BooleanOp op, Engine engine, BooleanChecks checks, SelfIntersecting self_intersecting) {
  // The operands' checks and conversions are independent: one task each (a third of a
  // two-operand Boolean's time at 5k faces each is spent checking).
  ExactSolid a, b;
  {
    const ProgressStage stage(0.0, 0.3);
    ProgressCounter progress(check_units(fa.n_faces, checks.operand_a, self_intersecting) +
                             check_units(fb.n_faces, checks.operand_b, self_intersecting));
    tbb::parallel_invoke(
        [&] { a = solid_from_mesh("operand a", pa, na, fa, checks.operand_a, self_intersecting, &progress); },
        [&] { b = solid_from_mesh("operand b", pb, nb, fb, checks.operand_b, self_intersecting, &progress); });
  }
  // Touching shells (a symmetric difference's two halves, a non-manifold Nef result) fail an
  // operand's self-intersection test, so only a manifold union, difference or intersection of
  // valid operands, verified and clean, is a valid operand itself.
  const auto with_validity = [&](const ExactSolid& solid) {
    MeshArrays out = solid.to_arrays(/*verify=*/checks.result);
    out.clean.valid_operand = checks.result && op != BooleanOp::SymmetricDifference && solid.is_manifold() &&
                              !out.points.empty() && out.clean.remaining == 0 && !out.clean.intersecting;
    return out;
  };
  {
    // a and b are this call's alone: corefinement takes their meshes instead of copies.
    std::optional<ExactSolid> result;
    {
      const ProgressStage operation(0.3, 0.8);
      result = boolean_of(a, b, op, engine, /*for_chaining=*/false, /*consume=*/true);
    }
    const ProgressStage rounding(0.8, 1.0);
    if (result) return with_validity(*result);
  }
  // Corefinement refused after refining the operands in place: Nef on fresh (checked) copies
  // (autorefined again where asked: the refinement is part of reading the operand).
  const ProgressStage nef(0.3, 1.0);
  a = ExactSolid::from_mesh("operand a", pa, na, fa, /*check=*/false, self_intersecting);
  b = ExactSolid::from_mesh("operand b", pb, nb, fb, /*check=*/false, self_intersecting);
  return with_validity(a.boolean(b, op, Engine::Nef, /*for_chaining=*/false));
}

}  // namespace shapekit::csg
