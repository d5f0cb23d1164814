#pragma once
// Mesh processing on the half-edge mesh: quadric-error decimation (Garland-Heckbert), either our
// own edge collapses on flat arrays with optimal vertex placement (DecimaterKind::Quadric) or
// OpenMesh's Decimater (half-edge collapses that keep every surviving vertex where it was), a
// chain of levels taken from one decimation pass, and Laplacian / Taubin smoothing with
// uniform or cotangent weights, threaded with TBB. Remeshing and hole filling are CGAL code and
// live in the GPL target (shapekit/remeshing.hpp).
#include <cstddef>
#include <vector>

#include "shapekit/mesh.hpp"
#include "shapekit/types.hpp"

namespace shapekit::processing {

enum class DecimaterKind {
  Quadric,         // our edge collapses on flat arrays, vertices placed at the quadric's optimum
  Heap,            // DecimaterT: always the cheapest collapse next (a priority queue)
  MultipleChoice,  // McDecimaterT: the cheapest of a few random candidates (faster, slightly worse)
};

struct DecimateOptions {
  // A bound in units of length; < 0: no bound. OpenMesh kinds: a Hausdorff bound (ModHausdorffT):
  // no collapse may move the surface farther than this from the points it removed. Quadric: no
  // collapse whose quadric RMS distance (sqrt(error / area), see decimate_levels) exceeds it.
  double max_error = -1.0;
  bool lock_boundary = true;           // boundary vertices never move or disappear
  double feature_angle = -1.0;         // degrees; sharper edges are features (collapse only along them). < 0: none
  double max_normal_deviation = 90.0;  // degrees a face normal may turn in one collapse (ModNormalFlippingT); <= 0: off
  double min_aspect_ratio = 0.0;  // ModAspectRatioT: refuse collapses making triangles thinner than 1:ratio; 0: off
  DecimaterKind kind = DecimaterKind::Quadric;
  // Quadric kind, meshes of 32768 faces and more, a first target at most 1/8 of the faces:
  // decimate compact regions concurrently first (up to 32, by Morton order; region borders frozen)
  // down to 2x the first target (4x on meshes cut in two only, below 131072 faces), merging
  // neighbouring regions in pairs level by level while that leaves them work, then
  // greedily as usual. The order is greedy within each region, not globally; the result depends
  // on the mesh alone (not the thread count). false: one exact greedy order throughout (what
  // quadric_collapse_trace always follows).
  bool parallel = true;
  std::size_t random_samples = 8;  // candidates per step for MultipleChoice
};

// One level of detail. OpenMesh kinds: its vertices are input vertices, unmoved. Quadric: each
// output vertex is the surviving representative of the input vertices merged into it (the one
// whose index survived every collapse), at a new position.
struct DecimatedLevel {
  std::vector<double> points;        // n x 3
  std::vector<Index> triangles;      // m x 3
  std::vector<Index> source_vertex;  // input vertex of each output vertex (its representative)
  bool reached_target = true;        // false when no legal collapse was left above the target
};

// The smallest face count the decimater may reach on this triangle mesh without changing any
// component's genus, closedness or boundary loops (and, with locked boundaries, its boundary
// vertices). Per component: closed genus g needs Heawood's minimum vertex count
// V = ceil((7 + sqrt(1 + 48 g)) / 2) (4 for a sphere), hence 2 (V - 2 + 2 g) faces; open with
// b loops and V_b kept boundary vertices needs V_b - 4 + 4 g + 2 b faces (3 per loop when free).
std::size_t minimum_face_count(const HalfEdgeMesh& mesh, bool lock_boundary);

// Decimates one copy of the triangle mesh through the face targets in decreasing order and
// snapshots each level (a target of 0 with max_error >= 0 means "as far as the bound allows").
// Quadric kind: every vertex carries the sum of its faces' plane quadrics weighted by area (plus
// planes through free boundary and feature edges perpendicular to their face, weighted by a large
// multiple of the squared edge length, which keep those lines in place); the cheapest edge
// collapse (error of the merged quadric at its optimum) goes first, refused when it breaks the
// link condition (genus, closedness, boundary loops and manifoldness kept), turns a face normal
// by more than max_normal_deviation or folds a face to zero area. Quadrics, placements and costs
// are computed relative to the bounding box's lowest corner, so a translated mesh decimates alike. Locked boundary
// vertices and feature corners never move; a vertex on a feature line or free boundary only merges along it. Throws
// InvalidInput for non-triangles, increasing targets, targets above the input's face count or below minimum_face_count
// (naming it), and face counts of the wrong parity where every collapse removes two faces (closed meshes, locked
// boundaries). O(F log F) for Heap and Quadric (Quadric with `parallel`: the region phase spread over the cores).
// `minimum_faces`, when given, receives minimum_face_count (computed here anyway).
std::vector<DecimatedLevel> decimate_levels(const HalfEdgeMesh& mesh, const std::vector<std::size_t>& face_targets,
                                            const DecimateOptions& options, std::size_t* minimum_faces = nullptr);

// One collapse of the quadric decimator: `removed` merged into `kept`, which moved to `position`
// at quadric error `cost` (units of area x length^2).
struct CollapseRecord {
  Index kept = -1, removed = -1;
  double cost = 0.0;
  double position[3] = {0, 0, 0};
};

// The first `count` collapses the quadric decimator makes on the mesh (fewer when it runs out of
// legal ones) in its exact greedy order (never the region phase), to check its errors and choices
// against a brute-force reference.
std::vector<CollapseRecord> quadric_collapse_trace(const HalfEdgeMesh& mesh, std::size_t count,
                                                   const DecimateOptions& options);

enum class LaplacianWeights { Uniform, Cotangent };

struct SmoothOptions {
  int iterations = 10;
  double lambda = 0.5;  // step towards the weighted neighbour average
  // Taubin's second, inflating step (mu < -lambda < 0) after every lambda step; 0: plain Laplacian.
  double mu = 0.0;
  LaplacianWeights weights = LaplacianWeights::Uniform;
  bool fix_boundary = true;
};

// Jacobi iterations p_i += step * sum_j w_ij (p_j - p_i) / sum_j w_ij over the one-ring, with
// w_ij = 1 (uniform) or (cot a_ij + cot b_ij) / 2 clamped at 0, recomputed from the current
// positions each step (uniform where every weight is 0). Cotangent weights need triangles.
// Returns the new n x 3 points. O(iterations * E), parallel over vertices.
std::vector<double> smooth(const HalfEdgeMesh& mesh, const SmoothOptions& options);

}  // namespace shapekit::processing
