#pragma once
// The CGAL area (target shapekit::cgal, GPL-3.0-or-later through CGAL's Nef and Polygon Mesh
// Processing packages). CGAL types stay out of this header: callers see plain arrays and the
// opaque ExactSolid.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::csg {

// Pairs of triangles that intersect other than along a shared edge or vertex (CGAL PMP's
// self_intersections' pairs), decided with exact predicates; 2 indices per pair, each pair
// ascending, pairs sorted. Triangles only, numbered as a half-edge mesh (HalfEdgeMesh::faces()); throws
// InvalidInput naming the first non-triangle. Pairs inside patches proven free of intersections
// (cgal/injective_patches.hpp) are not tested unless `use_patches` is false (the same pairs).
std::vector<Index> self_intersecting_face_pairs(const double* points, std::size_t n_vertices, FaceListView faces,
                                                bool use_patches = true);

enum class BooleanOp { Union, Difference, Intersection, SymmetricDifference };

// Corefine: CGAL PMP corefinement (closed manifold operands and results). Nef: CGAL
// Nef_polyhedron_3 (any closed operands, non-manifold results, regularised). Auto: corefinement,
// falling back to Nef where corefinement refuses (non-manifold operand or result).
enum class Engine { Corefine, Nef, Auto };

// What reading an operand does when its triangles intersect each other. Refuse: throws
// InvalidInput naming the face pairs. Autorefine: resolves the crossings exactly into the
// boundary of the volume the mesh bounds, the union of the volumes of its shells (CGAL PMP's
// autorefinement: the triangles split along the intersection curves, the patches inside
// another shell dropped, the rest stitched along the curves); throws InvalidInput naming the
// crossing face pairs where that is not defined (more than two sheets along one curve,
// coplanar sheets of opposite orientation) or the result is not a closed, outward 2-manifold
// bounding a volume.
enum class SelfIntersecting { Refuse, Autorefine };

// What cleaning a rounded result did and left (ExactSolid::to_arrays), summed over its shells:
// see clean_rounded.
struct CleanReport {
  std::size_t collapses = 0, flips = 0;
  std::size_t remaining = 0;  // degenerate or sliver triangles left (none in the cases tested)
  bool intersecting = false;  // verify found self-intersections it could not undo
  // A two-operand Boolean's result that passes every operand check (checked operands, every
  // check run, closed 2-manifold shells that do not touch, clean): a later Boolean taking it as
  // an operand may skip its checks (BooleanChecks).
  bool valid_operand = false;
};

// A triangle mesh as flat (n, 3) points and CSR faces; `clean` is filled by to_arrays.
struct MeshArrays {
  std::vector<double> points;
  Csr faces;
  CleanReport clean;
};

class ExactOutside;

// A solid with exact (Epeck) coordinates, kept in C++ between operations so chained Booleans
// round to double only on export. Immutable; copies share their data.
class ExactSolid {
 public:
  struct Impl;  // CGAL types, in cpp/cgal/exact.hpp

  // The empty solid.
  ExactSolid();
  explicit ExactSolid(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

  // A closed triangle mesh as a solid. With check, throws InvalidInput naming `name`, the failed
  // check and its faces: triangles, consistently oriented (fits a half-edge mesh), closed,
  // degenerate faces, self-intersections, bounds a volume, outward. Without check the caller
  // vouches for all of that (results of earlier operations). With SelfIntersecting::Autorefine
  // the mesh is tested for self-intersections even without check, and crossings are resolved
  // (see SelfIntersecting) instead of refused. Reports progress (shapekit/interrupt.hpp) into
  // the current stage, counting faces converted and faces swept by the self-intersection test.
  static ExactSolid from_mesh(const std::string& name, const double* points, std::size_t n_vertices, FaceListView faces,
                              bool check = true, SelfIntersecting self_intersecting = SelfIntersecting::Refuse);

  // this op other. Throws InvalidInput if the engine refuses (Corefine on a non-manifold
  // operand or result). Faces of the two that overlap nearly but not exactly in one plane
  // (within kSliverTolerance times the diagonal of their joint box) are first moved onto one
  // exact plane, by at most four times that tolerance, so that no wall thinner than it is left
  // between them (docs/csg.md). for_chaining computes the new points exactly once (pruning CGAL's lazy
  // construction DAGs), which makes later operations on the result faster (a 32-leaf tree's
  // re-evaluation: 1.9 -> 1.2 s) and costs a one-off operation ~10 %.
  ExactSolid boolean(const ExactSolid& other, BooleanOp op, Engine engine, bool for_chaining = true) const;

  // The solid moved by a 4x4 affine matrix (row-major, last row 0 0 0 1), applied exactly to
  // the exact points; a mirroring matrix reverses the faces so the solid stays outward.
  ExactSolid transformed(const double* matrix) const;

  // The boundary rounded to double: triangles wound outward. Each closed 2-manifold shell is
  // cleaned (clean_rounded, tolerance kSliverTolerance times the bounding-box diagonal; with
  // verify, tested for self-intersections too). A non-manifold boundary (a Nef result touching
  // itself along an edge or at a vertex) shares the points where it touches and is not cleaned.
  MeshArrays to_arrays(bool verify = true) const;

  double volume() const;  // computed exactly, rounded once
  std::size_t n_faces() const;
  bool is_empty() const;
  // Held as one or more closed 2-manifold triangle meshes (else as a Nef polyhedron only).
  bool is_manifold() const;
  // The engine that built this solid: Corefine, Nef, or Auto for a solid read from a mesh.
  Engine engine() const;

  const Impl& impl() const { return *impl_; }

  // The solid cut by the axis-aligned box [lo, hi] (3 coordinates each): its part inside the
  // box, closed by the box's faces, and its boundary outside the box, open along the cut (see
  // ExactOutside), from one corefinement with the box's 12 triangles (O(n log n)). Outside the
  // box a solid that changes only inside it is the outside part: a CSG tree edit re-joins it to
  // the new inside part instead of recomputing everything. Throws InvalidInput if a plane of
  // the box passes through one of the solid's vertices (choose another box) or the solid is not
  // held as one closed 2-manifold mesh.
  std::pair<ExactSolid, ExactOutside> cut(const double* lo, const double* hi) const;

 private:
  std::shared_ptr<const Impl> impl_;
};

// The boundary of a solid outside an axis-aligned box, open along the box's faces: what
// ExactSolid::cut leaves outside. Immutable; copies share their data.
class ExactOutside {
 public:
  struct Impl;  // in cpp/cgal/box_cut.cpp

  explicit ExactOutside(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

  // The solid whose boundary is this part and `inside`'s boundary off the box's faces, joined
  // along the cut: `inside` is a solid within the box that agrees with the cut solid on the
  // box's faces (its faces there are dropped), as the cut's inside part and any solid made from
  // it by Booleans with solids strictly inside the box are. Throws InvalidInput where the two do
  // not close up along the cut (the result would not be one closed 2-manifold mesh).
  // O(n + m log s) for n faces here, m in `inside` and s points on the cut.
  ExactSolid rejoined(const ExactSolid& inside) const;
  // joined.to_arrays(true) for `joined`, a result of rejoined() on this part, cleaned and tested
  // as that cleans and tests, but in time for the faces near the box: this part's faces away
  // from the box (beyond the faces near it that a bad rounded triangle needs) are rounded,
  // cleaned with their border to the rest left untouched, and tested once, on the first call,
  // and kept; each call rounds, cleans and tests the rest and the kept faces around it. Its
  // triangles may differ from to_arrays' where the cleaning chose otherwise; it is to_arrays'
  // result where the whole cleaning may do better (a bad triangle or a self-intersection left,
  // here or in the kept faces) or another tolerance holds (a result whose bounding box is not
  // the first call's, which sets the sliver tolerance).
  // Throws InvalidInput if `joined` is not a join of this part. O(m log m) a call for the m
  // faces near the box, plus O(n) to copy the kept faces; the first call O(n log n).
  MeshArrays arrays_of(const ExactSolid& joined) const;
  std::size_t n_faces() const;

 private:
  std::shared_ptr<const Impl> impl_;
};

// a op b for two closed triangle meshes, rounded to double; as ExactSolid::from_mesh ("a", "b")
// and ExactSolid::boolean. Progress (shapekit/interrupt.hpp): the operands' checks fill the
// first 30 % of the stage (their conversion and self-intersection tests, counted in faces),
// the corefinement up to 80 %, rounding and cleaning the rest.
MeshArrays boolean(const double* pa, std::size_t na, FaceListView fa, const double* pb, std::size_t nb, FaceListView fb,
                   BooleanOp op, Engine engine = Engine::Corefine, bool check = true,
                   SelfIntersecting self_intersecting = SelfIntersecting::Refuse);

// Which checks a two-operand Boolean runs. An operand known to be valid (it passed them in an
// earlier call, or is a result whose CleanReport says valid_operand) may skip the costly ones
// (self-intersections, bounding a volume, outward); the checks that keep CGAL from crashing
// (closed, no degenerate or flat faces) always run. `result`: the rounded result's
// self-intersection test. boolean(..., check) above runs all three or none.
struct BooleanChecks {
  bool operand_a = true, operand_b = true, result = true;
};
MeshArrays boolean(const double* pa, std::size_t na, FaceListView fa, const double* pb, std::size_t nb, FaceListView fb,
                   BooleanOp op, Engine engine, BooleanChecks checks,
                   SelfIntersecting self_intersecting = SelfIntersecting::Refuse);

// The opt-in repair before a Boolean, through CGAL PMP on the inexact kernel: stitch (merge
// boundary edges that coincide), orient (every shell outward, nested shells alternating, as
// orient_to_bound_a_volume), remove self-intersections (PMP's experimental local remeshing and
// hole filling). Returns the repaired mesh; throws InvalidInput if a step fails (naming it).
struct RepairSteps {
  bool stitch = true;
  bool orient = true;
  bool remove_self_intersections = true;
};
MeshArrays repair_for_boolean(const double* points, std::size_t n_vertices, FaceListView faces, RepairSteps steps);

// Clean output. A sliver is a triangle with an edge or a height (twice its area over its
// longest edge) below the tolerance, kSliverTolerance times the bounding-box diagonal; a
// degenerate triangle has three collinear corners (an exact predicate). Both are judged on the
// float64 coordinates and again on the coordinates rounded to float32 (as binary STL stores
// them), where a triangle may also collapse to fewer than three distinct points.
constexpr double kSliverTolerance = 1e-10;

// What inspect_surface found on one set of coordinates; face indices ascending, intersecting
// face pairs as in self_intersecting_face_pairs (2 indices per pair).
struct SurfaceFindings {
  std::vector<Index> degenerate;
  std::vector<Index> slivers;  // not degenerate
  std::vector<Index> intersecting;
};
struct SurfaceReport {
  double tolerance = 0;  // absolute (length units)
  SurfaceFindings as_double, as_float;
};
// Degenerate and sliver triangles and self-intersections (exact predicates), on the points as
// given and rounded to float32 (the float32 part is empty if a coordinate exceeds float32's
// range). relative_tolerance times the bounding-box diagonal is the sliver tolerance.
// Triangles only, numbered as a half-edge mesh; throws InvalidInput naming the first polygon.
SurfaceReport inspect_surface(const double* points, std::size_t n_vertices, FaceListView faces,
                              double relative_tolerance = kSliverTolerance);

// Removes the degenerate and sliver triangles that rounding an exact result to double (and to
// float32) leaves, in one closed 2-manifold triangle mesh of 3 indices per triangle: collapses
// edges shorter than `tolerance` (absolute) and flips the longest edge of a triangle whose
// height is below it, each only where the link condition holds and no remaining triangle
// becomes a sliver or turns over; vertices keep their positions (a collapsed edge's endpoint
// is merged into the other). With verify, the result is then tested for self-intersections
// (exact predicates: in full as float32; as float64 among the triangles with a `moved` vertex
// (one flag per vertex: rounding changed it; empty: every vertex) or changed by the cleaning,
// in full if float32 found any) and cleaned again, from the start, with the vertices of any
// intersecting changed triangle left alone. O(n) plus the tests' O(n log n).
// With a `part`, the mesh may be open and part of a larger one: its `frozen` vertices (and so
// every triangle whose corners are all frozen) are left as they are, and the input index of
// each output vertex and triangle is reported.
struct CleanPart {
  std::vector<char> frozen;          // in: one flag per input vertex
  std::vector<Index> vertex_origin;  // out: the input index of each output vertex
  std::vector<Index> face_origin;    // out: the input index of each output triangle
  bool cleaned = false;              // out: false where the triangles are not an oriented 2-manifold (left as given)
};
CleanReport clean_rounded(std::vector<double>& points, std::vector<Index>& triangles, double tolerance, bool verify,
                          const std::vector<char>& moved = {}, CleanPart* part = nullptr);

// The triangles of `seed` (one flag per triangle of a rounded 2-manifold mesh: points n x 3,
// 3 indices per triangle), grown until no triangle that is a sliver or degenerate (as
// clean_rounded judges with `tolerance`) has a corner within one edge of a vertex shared by the
// grown part and the rest, so that no fix of a bad triangle (a collapse of one of its edges, a
// flip of its longest) needs a shared vertex when the two are cleaned apart with the shared
// vertices frozen. Throws InvalidInput if the triangles are not an oriented 2-manifold. O(n) a
// round of growth.
std::vector<char> cleaning_part(const std::vector<double>& points, const std::vector<Index>& triangles,
                                double tolerance, std::vector<char> seed);

// CGAL's version, e.g. "5.5.1".
std::string cgal_version();

}  // namespace shapekit::csg
