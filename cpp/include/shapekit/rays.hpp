#pragma once
// Ray queries on Embree 3: a scene of polygon meshes (fan-triangulated, hits reported on the
// mesh's own faces), instances with 4x4 transforms and analytic quadrics (Embree user
// geometry), built once and queried in parallel batches. Embree traces in float32 in the
// scene's own frame (centred on its bounding box, scaled to its size), rays being moved into it
// in double: results are good to a few 1e-7 of the scene's size wherever it lies. Embree stays
// an implementation detail of the core: this header does not include it.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {

enum class BuildQuality { Low, Medium, High };

// A borrowed batch of n rays: origins and directions as n x 3 floats or doubles (exactly one of
// the two pairs set), tnear/tfar per ray (arrays of n doubles) or one value for all.
struct RayBatch {
  const float* origins_f = nullptr;
  const float* directions_f = nullptr;
  const double* origins_d = nullptr;
  const double* directions_d = nullptr;
  const double* tnear = nullptr;
  const double* tfar = nullptr;
  double tnear_value = 0.0;
  double tfar_value = 1.0 / 0.0;
  std::size_t n = 0;

  void origin(std::size_t i, double* o) const {
    if (origins_d) {
      for (int k = 0; k < 3; ++k) o[k] = origins_d[3 * i + k];
    } else {
      for (int k = 0; k < 3; ++k) o[k] = origins_f[3 * i + k];
    }
  }
  void direction(std::size_t i, double* d) const {
    if (directions_d) {
      for (int k = 0; k < 3; ++k) d[k] = directions_d[3 * i + k];
    } else {
      for (int k = 0; k < 3; ++k) d[k] = directions_f[3 * i + k];
    }
  }
  double near(std::size_t i) const { return tnear ? tnear[i] : tnear_value; }
  double far(std::size_t i) const { return tfar ? tfar[i] : tfar_value; }
};

// Throws InvalidInput naming the first ray with a non-finite origin or direction, a zero-length
// direction, or a NaN / negative tnear or tfar < tnear.
void validate_rays(const RayBatch& rays);

// First-hit output, one entry (or 3 for normal and point) per ray; any pointer may be null
// except t. Misses: t = +inf, shape = face = triangle = -1, u, v, normal, point NaN.
struct HitArrays {
  double* t = nullptr;
  Index* shape = nullptr;     // mesh / primitive id in the scene
  Index* face = nullptr;      // the mesh's polygon (0 for analytic primitives)
  Index* triangle = nullptr;  // fan triangle k of the polygon: corners 0, k + 1, k + 2
  float* u = nullptr;         // barycentrics on that triangle: p = (1-u-v) c0 + u c(k+1) + v c(k+2)
  float* v = nullptr;
  float* normal = nullptr;  // unit geometric normal in world space (the winding's side)
  double* point = nullptr;  // origin + t * direction
};

// All hits along each ray, sorted by t: ray i's are [offsets[i], offsets[i + 1]).
struct AllHits {
  std::vector<std::int64_t> offsets;
  std::vector<double> t;
  std::vector<Index> shape;
  std::vector<Index> face;
};

struct ClosestPoints {
  double* point = nullptr;  // 3 per query
  Index* shape = nullptr;
  Index* face = nullptr;
  double* distance = nullptr;
};

class RayScene {
 public:
  explicit RayScene(BuildQuality quality = BuildQuality::Medium, bool robust = true);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // A polygon mesh: points n_vertices x 3 doubles, faces in CSR form; transform 16 doubles,
  // row-major, acting on column vectors (null: identity). Returns the shape id.
  Index add_mesh(const double* points, std::size_t n_vertices, FaceListView faces, const double* transform);
  // The sphere |p - center| = radius.
  Index add_sphere(const double* center, double radius);
  // A x^2 + B y^2 + C z^2 + D xy + E xz + F yz + G x + H y + I z + J = 0 inside the box lo..hi,
  // both in the quadric's own frame, placed in the world by the affine `transform` (16 doubles,
  // row-major, column vectors; null: identity).
  Index add_quadric(const double* coefficients, const double* lo, const double* hi, const double* transform = nullptr);
  // New vertex positions for mesh `shape` (same count); the BVH is refit (or rebuilt) at the
  // next commit.
  void update_mesh(Index shape, const double* points, std::size_t n_vertices);

  // Builds what changed since the last commit. Queries call it; not thread-safe against them.
  void commit();

  std::size_t n_shapes() const;
  bool is_mesh(Index shape) const;

  // packet: 1 (rtcIntersect1 per ray) or 16 (rtcIntersect16 packets); 0 picks the default.
  void intersect(const RayBatch& rays, const HitArrays& out, int packet = 0) const;
  void occluded(const RayBatch& rays, std::uint8_t* out, int packet = 0) const;
  AllHits all_hits(const RayBatch& rays) const;
  // Inside test. Vote: parity along up to n_directions fixed directions, majority deciding, for
  // closed shapes; on meshes using every edge an even number of times (robust scenes) the first
  // ray alone where its crossings are clear of edges, transversal and away from the point. VoteThenWinding: the same,
  // and where the cast rays disagreed (an edge grazed, a gap) the generalized winding number decides, when the
  // selection holds only meshes. WindingNumber: the winding number (>= 1/2) for every point, O(triangles) each,
  // meaningful for open and self-intersecting meshes too. shape < 0: inside any shape; else only that one.
  enum class ContainsMethod { Vote, VoteThenWinding, WindingNumber };
  void contains(const double* points, std::size_t n, int n_directions, Index shape, std::uint8_t* out,
                ContainsMethod method = ContainsMethod::VoteThenWinding) const;
  // Generalized winding number of the meshes (shape < 0: summed over all meshes; quadrics
  // skipped) around each point: 1 inside a closed outward mesh, 0 outside. O(triangles) each.
  void winding_number(const double* points, std::size_t n, Index shape, double* out) const;
  // Closest point on any mesh, sphere or clipped quadric (face 0 for quadrics). Empty scene:
  // NaN point, shape = face = -1, distance = +inf.
  void closest_point(const double* points, std::size_t n, const ClosestPoints& out) const;
  // Exact signed distance from each point to mesh `shape`, negative inside (the pseudonormal test
  // below), NaN where the mesh is farther than max_distance (the bound keeps the search local).
  // Neighbouring points in a row run fastest: each query is bounded by the previous one's triangle.
  // Interruptible and reporting progress (points done) every few hundred points.
  void signed_distance(const double* points, std::size_t n, Index shape, double max_distance, double* out) const;
  // Exact signed distance from each lattice point origin + spacing * (i, j, k), i < dims[0],
  // j < dims[1], k < dims[2], to mesh `shape` (out: x-major, dims[0] * dims[1] * dims[2]),
  // negative inside. The sign is the angle-weighted pseudonormal test at the closest feature,
  // exact for a closed, consistently outward mesh. Each query is bounded by the previous point's
  // distance + spacing (distance is 1-Lipschitz), so the BVH walk stays short: O(log T) per
  // point in practice, threaded over rows. Interruptible between rows (see interrupt.hpp).
  void signed_distance_lattice(const double* origin, double spacing, const std::int64_t* dims, Index shape,
                               float* out) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace shapekit
