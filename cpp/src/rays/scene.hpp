// The internals shared by the ray-query sources: the process-wide Embree device, the shapes
// of a scene, RayScene::Impl, and the pieces more than one query uses (hit collection for
// all_hits and contains, the quadrics' Embree callbacks, the batch checks). Not installed.
//   scene.cpp          the device, ray batches, building and committing the scene
//   traversal.cpp      first hits, occlusion and all hits (stream, packets or single rays)
//   containment.cpp    inside/outside by ray parity votes and by winding numbers
//   quadrics.cpp       analytic quadrics: ray roots, Embree callbacks, closest points
//   closest_point.cpp  closest points and signed distances (BVH point queries)
#pragma once

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <vector>

#include "shapekit/rays.hpp"

namespace shapekit {
namespace rays::detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Scene coordinates are held within kCoordinateLimit (Embree itself sees them in the scene's
// own frame, see Impl::centre).
inline constexpr double kCoordinateLimit = 1e18;

// The process-wide Embree device, created on first use and kept for the life of the process.
RTCDevice device();
// Throws std::runtime_error naming `what` and Embree's message when the device holds an error.
void check_device(const char* what);
// Throws naming `what` (and the vertex, for meshes) when a coordinate exceeds kCoordinateLimit.
void check_coordinate_limit(const double* xyz, std::size_t n_values, const char* what, bool vertices = false);
// A query met a ray validate_rays rejects: raises its error naming the first such ray.
[[noreturn]] void throw_invalid_rays(const RayBatch& rays);

enum class Kind { Mesh, Sphere, Quadric };

struct Shape {
  Kind kind = Kind::Mesh;
  RTCGeometry geometry = nullptr;  // the geometry attached to the top scene
  // Meshes.
  RTCGeometry triangles = nullptr;  // == geometry unless instanced
  RTCScene child = nullptr;
  bool transformed = false;
  double xf[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  double normal_matrix[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::size_t n_vertices = 0;
  std::vector<std::uint32_t> corners;  // 3 per triangle
  std::vector<Index> tri_face;         // empty when every face is a triangle (identity)
  std::vector<Index> face_first_tri;
  std::vector<double> world;            // world-space vertices (double) for closest points
  std::vector<double> object;           // the caller's (object-space) vertices, transformed meshes only
  double object_centre[3] = {0, 0, 0};  // the child scene holds (object - object_centre) * object_unit
  double object_unit = 1;
  bool dirty = true;
  // Whether the triangles use every edge an even number of times (closed mod 2), found on
  // first use by contains (closed_mod2 in containment.cpp).
  std::once_flag closed_once;
  bool closed = false;
  // Quadrics: coefficients A..J in world space (own_q: in the quadric's own frame, where its
  // box is), box; the sphere keeps its centre and radius too.
  double q[10] = {0};
  double own_q[10] = {0};
  double lo[3] = {0}, hi[3] = {0};
  // A placed quadric clips to its box in its own frame: world -> local, 3 rows of 4.
  bool box_in_local_frame = false;
  double world_to_local[12] = {0};
  double bounds_lo[3] = {0}, bounds_hi[3] = {0};  // world-space box of the clipped surface
  double center[3] = {0};
  double radius = 0;
  // The same quadric in the scene's Embree frame (Impl::centre, Impl::unit), where the ray
  // callbacks work: coefficients (scaled to a largest magnitude of 1), the box there (untransformed
  // quadrics) or the map from that frame to the quadric's own (transformed ones), world box there.
  double eq[10] = {0};
  double elo[3] = {0}, ehi[3] = {0};
  double embree_to_local[12] = {0};
  double ebounds_lo[3] = {0}, ebounds_hi[3] = {0};

  Index face_of(unsigned tri) const { return tri_face.empty() ? static_cast<Index>(tri) : tri_face[tri]; }
  Index fan_of(unsigned tri) const {
    return tri_face.empty() ? 0 : static_cast<Index>(tri) - face_first_tri[tri_face[tri]];
  }
};

// Embree callbacks of an analytic quadric's user geometry (quadrics.cpp).
void quadric_bounds(const RTCBoundsFunctionArguments* args);
void quadric_intersect(const RTCIntersectFunctionNArguments* args);
void quadric_occluded(const RTCOccludedFunctionNArguments* args);
// The root of quadric s (in the Embree frame, coefficients Shape::eq) along the ray o + t d
// (double, the same frame) nearest `estimate`, Embree's float32 hit: the hit distance to
// double precision. `estimate` itself when no root is that close (another root).
double refine_quadric_hit(const Shape& s, const double* o, const double* d, double estimate);
// Squared distance from p to the clipped quadric s (closest point in out), or a value >=
// bound_d2 when nothing on it is closer than sqrt(bound_d2).
double closest_on_quadric(const Shape& s, const double* p, double bound_d2, double* out);

// Generalized winding number of mesh s around p, O(triangles) (containment.cpp).
double mesh_winding_number(const Shape& s, const double* p);

// One hit that the context filter collected (all_hits, contains).
struct RawHit {
  double t;
  Index shape;
  Index face;
  float facing;  // cosine of the angle between the direction and the normal, in the hit shape's object space
  float edge;    // least barycentric coordinate of the hit on its triangle (0 on an edge; meshes only)
};

// An intersect context whose filter collects every hit of a ray into `hits`.
struct CollectContext {
  RTCIntersectContext context;  // first member: Embree hands this pointer back
  std::vector<RawHit>* hits;
  const std::vector<std::unique_ptr<Shape>>* shapes;

  explicit CollectContext(std::vector<RawHit>& into, const std::vector<std::unique_ptr<Shape>>& scene_shapes);
};

// Hits closer than this relative distance along one ray are candidates for merging.
inline constexpr double kMergeEps = 1e-6;

// Traces one ray through the collect scene, appending its hits (Embree's t) to c.hits.
void cast_collect(RTCScene scene, CollectContext& c, const float* o, const float* d, float tn, float tf);
// Sorts the hits of one ray (from `begin`) by t and merges duplicates (traversal.cpp).
void sort_and_merge(std::vector<RawHit>& hits, std::size_t begin, double t_eps);

}  // namespace rays::detail

struct RayScene::Impl {
  using Shape = rays::detail::Shape;

  RTCScene scene = nullptr;
  BuildQuality quality;
  bool robust;
  std::atomic<bool> dirty{true};
  std::vector<std::unique_ptr<Shape>> shapes;
  bool has_user = false;
  bool has_instances = false;
  // Queries share `access`; adding or updating shapes and committing take it alone, so a scene
  // modified while other threads query it waits for them instead of changing Embree's buffers
  // under their traversal.
  std::shared_mutex access;
  // The same geometries in a scene with the context-filter flag, committed on first use.
  RTCScene collect = nullptr;
  std::atomic<bool> collect_dirty{true};

  // Shared access to a committed scene (and collect scene, if `collect`): commits first, alone,
  // when a modification came in since the last commit.
  std::shared_lock<std::shared_mutex> reading(bool with_collect) {
    for (;;) {
      std::shared_lock<std::shared_mutex> shared(access);
      if (!dirty && !(with_collect && collect_dirty)) return shared;
      shared.unlock();
      std::unique_lock<std::shared_mutex> alone(access);
      commit_alone();
      if (with_collect && collect_dirty) {
        rtcCommitScene(collect);
        rays::detail::check_device("building the BVH");
        collect_dirty = false;
      }
    }
  }

  // Writes what changed into Embree's buffers (all of it when the frame moved) and commits.
  void commit_alone();

  // The frame Embree works in: a scene point x is handed to it as (x - centre) * unit, centre
  // the middle of the scene's box and unit a power of two bringing the box's largest half-extent
  // into [0.5, 1), so float32 resolves about 6e-8 of the scene's size wherever the scene lies
  // and however small it is. Rays and query points are moved into it in double.
  double centre[3] = {0, 0, 0};
  double unit = 1;
  double per_unit = 1;    // 1 / unit
  int unit_exponent = 0;  // unit = 2^-unit_exponent
  bool frame_set = false;
  double to_frame(double x, int axis) const { return (x - centre[axis]) * unit; }
  float to_embree(double x, int axis) const { return static_cast<float>(to_frame(x, axis)); }
  // Picks the frame for the current box; true when it changed (every shape is then rewritten).
  bool place_frame();
  // Mesh s's vertex buffer (in its object frame when instanced, else in the scene's frame).
  void write_buffer(Shape& s);
  // The instance transform of a transformed mesh: object frame -> Embree frame.
  void place_instance(Shape& s) const;
  // A quadric's Embree-frame coefficients, box and bounds.
  void place_quadric(Shape& s) const;

  bool is_mesh(Index shape) const {
    return shape >= 0 && static_cast<std::size_t>(shape) < shapes.size() &&
           shapes[shape]->kind == rays::detail::Kind::Mesh;
  }
  // Point queries through instances that are not similarities would need an ellipsoid in
  // instance space, which Embree does not cull with: with any transformed mesh, closest points
  // use this flat scene of world-space copies instead (built on demand).
  RTCScene flat = nullptr;
  std::vector<RTCGeometry> flat_geometries;
  bool flat_dirty = true;

  void release_flat() {
    for (RTCGeometry g : flat_geometries) rtcReleaseGeometry(g);
    flat_geometries.clear();
    if (flat) rtcReleaseScene(flat);
    flat = nullptr;
  }

  void build_flat() {
    release_flat();
    flat = new_scene(false);
    for (std::size_t id = 0; id < shapes.size(); ++id) {
      Shape& s = *shapes[id];
      RTCGeometry g;
      if (s.kind == rays::detail::Kind::Mesh) {
        g = rtcNewGeometry(rays::detail::device(), RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v =
            static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), std::max<std::size_t>(s.n_vertices, 1)));
        for (std::size_t k = 0; k < 3 * s.n_vertices; ++k) v[k] = to_embree(s.world[k], static_cast<int>(k % 3));
        auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), s.corners.size() / 3));
        std::copy(s.corners.begin(), s.corners.end(), idx);
        rtcCommitGeometry(g);
      } else {
        g = rtcNewGeometry(rays::detail::device(), RTC_GEOMETRY_TYPE_USER);
        rtcSetGeometryUserPrimitiveCount(g, 1);
        rtcSetGeometryUserData(g, &s);
        rtcSetGeometryBoundsFunction(g, rays::detail::quadric_bounds, nullptr);
        rtcCommitGeometry(g);
      }
      rtcAttachGeometryByID(flat, g, static_cast<unsigned>(id));
      flat_geometries.push_back(g);
    }
    rtcCommitScene(flat);
    rays::detail::check_device("building the point-query scene");
    flat_dirty = false;
  }

  RTCBuildQuality build_quality() const {
    switch (quality) {
      case BuildQuality::Low: return RTC_BUILD_QUALITY_LOW;
      case BuildQuality::High: return RTC_BUILD_QUALITY_HIGH;
      default: return RTC_BUILD_QUALITY_MEDIUM;
    }
  }

  // The context-filter flag (needed by all_hits / contains, which collect hits in a filter) slows
  // plain traversal by up to a third, so first hits and occlusion use a scene without it.
  RTCScene new_scene(bool filter) const {
    RTCScene s = rtcNewScene(rays::detail::device());
    int flags = filter ? RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION : 0;
    if (robust) flags |= RTC_SCENE_FLAG_ROBUST;
    rtcSetSceneFlags(s, static_cast<RTCSceneFlags>(flags));
    rtcSetSceneBuildQuality(s, build_quality());
    return s;
  }

  // The world-space positions of mesh s with vertices `points`, within kCoordinateLimit.
  static std::vector<double> world_positions(const Shape& s, const double* points) {
    std::vector<double> world(points, points + 3 * s.n_vertices);
    if (s.transformed) {
      for (std::size_t v = 0; v < s.n_vertices; ++v) {
        const double* p = points + 3 * v;
        for (int r = 0; r < 3; ++r)
          world[3 * v + r] = s.xf[4 * r] * p[0] + s.xf[4 * r + 1] * p[1] + s.xf[4 * r + 2] * p[2] + s.xf[4 * r + 3];
      }
    }
    rays::detail::check_coordinate_limit(world.data(), world.size(), s.transformed ? "the placed mesh" : "the mesh",
                                         true);
    return world;
  }

  // New vertices for mesh s: kept in double, written to Embree at the next commit.
  static void set_vertices(Shape& s, const double* points, std::vector<double> world) {
    if (s.transformed) s.object.assign(points, points + 3 * s.n_vertices);
    s.world = std::move(world);
    s.dirty = true;
  }

  // The box of every shape's world-space geometry (far rays are clipped to it), set at commit.
  double box_lo[3] = {rays::detail::kInf, rays::detail::kInf, rays::detail::kInf},
         box_hi[3] = {-rays::detail::kInf, -rays::detail::kInf, -rays::detail::kInf};
  bool box_empty = true;

  void compute_box() {
    for (int k = 0; k < 3; ++k) box_lo[k] = rays::detail::kInf, box_hi[k] = -rays::detail::kInf;
    auto grow = [&](const double* p) {
      for (int k = 0; k < 3; ++k) box_lo[k] = std::min(box_lo[k], p[k]), box_hi[k] = std::max(box_hi[k], p[k]);
    };
    for (const auto& s : shapes) {
      if (s->kind == rays::detail::Kind::Mesh) {
        for (std::size_t v = 0; v < s->n_vertices; ++v) grow(&s->world[3 * v]);
      } else {
        grow(s->bounds_lo);
        grow(s->bounds_hi);
      }
    }
    box_empty = !(box_lo[0] <= box_hi[0]);
  }
  bool in_box(const double* p) const {
    return !box_empty && p[0] >= box_lo[0] && p[0] <= box_hi[0] && p[1] >= box_lo[1] && p[1] <= box_hi[1] &&
           p[2] >= box_lo[2] && p[2] <= box_hi[2];
  }

  const Shape& shape_of_hit(unsigned inst, unsigned geom) const {
    return *shapes[inst != RTC_INVALID_GEOMETRY_ID ? inst : geom];
  }
};

}  // namespace shapekit
