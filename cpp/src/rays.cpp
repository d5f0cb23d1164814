// Ray queries on Embree 3 (see rays.hpp). One process-wide RTCDevice; a top-level scene holds
// one geometry per shape at geometry id = shape id: a triangle geometry for an untransformed
// mesh, an instance of a one-geometry child scene for a transformed one, a user geometry for
// each analytic quadric. First hits and occlusion traverse that scene; all_hits and contains a
// second one holding the same geometries with the context-filter flag (which slows plain
// traversal); closest points a flat world-space copy when there are instances. Batches are
// split into blocks of 256 rays across TBB's workers.
#include "shapekit/rays.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "shapekit/error.hpp"

namespace shapekit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string& device_error() {
  static std::string message;
  return message;
}
std::mutex& device_error_mutex() {
  static std::mutex m;
  return m;
}

void on_device_error(void*, RTCError code, const char* str) {
  std::lock_guard<std::mutex> lock(device_error_mutex());
  device_error() = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (str ? str : "");
}

// Created once, on first use, and kept for the life of the process.
RTCDevice device() {
  static RTCDevice dev = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) throw std::runtime_error("Embree: rtcNewDevice failed");
    rtcSetDeviceErrorFunction(d, on_device_error, nullptr);
    return d;
  }();
  return dev;
}

void check_device(const char* what) {
  if (rtcGetDeviceError(device()) != RTC_ERROR_NONE) {
    std::lock_guard<std::mutex> lock(device_error_mutex());
    throw std::runtime_error(std::string(what) + ": " + device_error());
  }
}

enum class Kind { Mesh, Sphere, Quadric };

void mat3_inverse_transpose(const double* m4, double* out) {
  // m4 row-major 4x4; the upper 3x3 A; out = (A^-1)^T row-major = cofactor(A) / det(A).
  const double a = m4[0], b = m4[1], c = m4[2], d = m4[4], e = m4[5], f = m4[6], g = m4[8], h = m4[9], i = m4[10];
  const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const double D = -(b * i - c * h), E = a * i - c * g, F = -(a * h - b * g);
  const double G = b * f - c * e, H = -(a * f - c * d), I = a * e - b * d;
  const double det = a * A + b * B + c * C;
  if (det == 0.0 || !std::isfinite(det)) throw InvalidInput("the transform is singular");
  const double s = 1.0 / det;
  const double cof[9] = {A, B, C, D, E, F, G, H, I};
  for (int k = 0; k < 9; ++k) out[k] = cof[k] * s;
}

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
  std::vector<double> world;           // world-space vertices (double) for closest points
  bool dirty = true;
  // Quadrics: coefficients A..J, box; the sphere keeps its centre and radius too.
  double q[10] = {0};
  double lo[3] = {0}, hi[3] = {0};
  // A placed quadric clips to its box in its own frame: world -> local, 3 rows of 4.
  bool box_in_local_frame = false;
  double world_to_local[12] = {0};
  double bounds_lo[3] = {0}, bounds_hi[3] = {0};  // world-space box of the clipped surface
  double center[3] = {0};
  double radius = 0;

  Index face_of(unsigned tri) const { return tri_face.empty() ? static_cast<Index>(tri) : tri_face[tri]; }
  Index fan_of(unsigned tri) const { return tri_face.empty() ? 0 : static_cast<Index>(tri) - face_first_tri[tri_face[tri]]; }
};

// ------------------------------------------------------------------ analytic quadrics

bool in_box(const Shape& s, const double* world) {
  if (s.kind == Kind::Sphere) return true;
  double local[3];
  const double* p = world;
  if (s.box_in_local_frame) {
    const double* m = s.world_to_local;
    for (int r = 0; r < 3; ++r) local[r] = m[4 * r] * world[0] + m[4 * r + 1] * world[1] + m[4 * r + 2] * world[2] + m[4 * r + 3];
    p = local;
  }
  for (int k = 0; k < 3; ++k) {
    const double tol = 1e-9 * (1.0 + std::abs(s.hi[k] - s.lo[k]));
    if (p[k] < s.lo[k] - tol || p[k] > s.hi[k] + tol) return false;
  }
  return true;
}

void quadric_gradient(const Shape& s, const double* p, double* g) {
  const double* q = s.q;
  g[0] = 2 * q[0] * p[0] + q[3] * p[1] + q[4] * p[2] + q[6];
  g[1] = 2 * q[1] * p[1] + q[3] * p[0] + q[5] * p[2] + q[7];
  g[2] = 2 * q[2] * p[2] + q[4] * p[0] + q[5] * p[1] + q[8];
}

// Roots of the quadric along o + t d, ascending; returns how many (0..2).
int quadric_roots(const Shape& s, const double* o, const double* d, double* roots) {
  const double* q = s.q;
  const double a = q[0] * d[0] * d[0] + q[1] * d[1] * d[1] + q[2] * d[2] * d[2] + q[3] * d[0] * d[1] +
                   q[4] * d[0] * d[2] + q[5] * d[1] * d[2];
  const double b = 2 * (q[0] * o[0] * d[0] + q[1] * o[1] * d[1] + q[2] * o[2] * d[2]) +
                   q[3] * (o[0] * d[1] + o[1] * d[0]) + q[4] * (o[0] * d[2] + o[2] * d[0]) +
                   q[5] * (o[1] * d[2] + o[2] * d[1]) + q[6] * d[0] + q[7] * d[1] + q[8] * d[2];
  const double c = q[0] * o[0] * o[0] + q[1] * o[1] * o[1] + q[2] * o[2] * o[2] + q[3] * o[0] * o[1] +
                   q[4] * o[0] * o[2] + q[5] * o[1] * o[2] + q[6] * o[0] + q[7] * o[1] + q[8] * o[2] + q[9];
  const double scale = std::abs(b) + std::abs(c) + 1e-300;
  if (std::abs(a) <= 1e-14 * scale) {  // linear along this ray
    if (b == 0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return 0;
  const double sq = std::sqrt(disc);
  const double qq = -0.5 * (b + (b >= 0 ? sq : -sq));
  double t0 = qq / a, t1 = qq != 0 ? c / qq : t0;
  if (t0 > t1) std::swap(t0, t1);
  roots[0] = t0;
  roots[1] = t1;
  return 2;
}

void quadric_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* s = static_cast<const Shape*>(args->geometryUserPtr);
  RTCBounds* b = args->bounds_o;
  // Padded outward so that float rounding never culls a hit on the box's faces.
  auto down = [](double x) { return static_cast<float>(x) - 1e-5f * (1 + std::abs(static_cast<float>(x))); };
  auto up = [](double x) { return static_cast<float>(x) + 1e-5f * (1 + std::abs(static_cast<float>(x))); };
  b->lower_x = down(s->bounds_lo[0]);
  b->lower_y = down(s->bounds_lo[1]);
  b->lower_z = down(s->bounds_lo[2]);
  b->upper_x = up(s->bounds_hi[0]);
  b->upper_y = up(s->bounds_hi[1]);
  b->upper_z = up(s->bounds_hi[2]);
}

// The accepted roots of ray i of a packet of N, in [tnear, tfar], inside the box.
int quadric_candidates(const Shape& s, RTCRayN* ray, unsigned N, unsigned i, double* out) {
  const double o[3] = {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
  const double d[3] = {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
  const double tnear = RTCRayN_tnear(ray, N, i), tfar = RTCRayN_tfar(ray, N, i);
  double roots[2];
  const int n = quadric_roots(s, o, d, roots);
  int m = 0;
  for (int k = 0; k < n; ++k) {
    const double t = roots[k];
    if (!(t >= tnear && t <= tfar)) continue;  // t < tnear (behind the origin) is no hit
    const double p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    if (in_box(s, p)) out[m++] = t;
  }
  return m;
}

void quadric_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto* s = static_cast<const Shape*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    double ts[2];
    const int m = quadric_candidates(*s, ray, N, i, ts);
    const double o[3] = {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
    const double d[3] = {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
    for (int k = 0; k < m; ++k) {
      const double p[3] = {o[0] + ts[k] * d[0], o[1] + ts[k] * d[1], o[2] + ts[k] * d[2]};
      double g[3];
      quadric_gradient(*s, p, g);
      RTCHit h;
      h.Ng_x = static_cast<float>(g[0]);
      h.Ng_y = static_cast<float>(g[1]);
      h.Ng_z = static_cast<float>(g[2]);
      h.u = 0;
      h.v = 0;
      h.primID = args->primID;
      h.geomID = args->geomID;
      h.instID[0] = args->context->instID[0];
      if (N == 1) {
        // Let the context filter (all-hits collection) see the hit; it may reject it.
        int valid = -1;
        RTCFilterFunctionNArguments fargs;
        fargs.valid = &valid;
        fargs.geometryUserPtr = args->geometryUserPtr;
        fargs.context = args->context;
        fargs.ray = ray;
        fargs.hit = reinterpret_cast<RTCHitN*>(&h);
        fargs.N = 1;
        const float old_tfar = RTCRayN_tfar(ray, N, i);
        RTCRayN_tfar(ray, N, i) = static_cast<float>(ts[k]);
        rtcFilterIntersection(args, &fargs);
        if (valid == -1) {
          std::memcpy(hit, &h, sizeof(RTCHit));
          break;
        }
        RTCRayN_tfar(ray, N, i) = old_tfar;
      } else {
        RTCRayN_tfar(ray, N, i) = static_cast<float>(ts[k]);
        RTCHitN_Ng_x(hit, N, i) = h.Ng_x;
        RTCHitN_Ng_y(hit, N, i) = h.Ng_y;
        RTCHitN_Ng_z(hit, N, i) = h.Ng_z;
        RTCHitN_u(hit, N, i) = 0;
        RTCHitN_v(hit, N, i) = 0;
        RTCHitN_primID(hit, N, i) = h.primID;
        RTCHitN_geomID(hit, N, i) = h.geomID;
        RTCHitN_instID(hit, N, i, 0) = h.instID[0];
        break;
      }
    }
  }
}

void quadric_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* s = static_cast<const Shape*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    double ts[2];
    if (quadric_candidates(*s, args->ray, args->N, i, ts) > 0)
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
  }
}

// ------------------------------------------------------------------ closest point on a triangle

// Ericson, Real-Time Collision Detection 5.1.5. Writes the closest point (and, if asked, its
// barycentric weights: exact zeros off the closest feature), returns distance^2.
double closest_on_triangle(const double* p, const double* a, const double* b, const double* c, double* out,
                           double* weights = nullptr) {
  auto sub = [](const double* x, const double* y, double* r) { r[0] = x[0] - y[0]; r[1] = x[1] - y[1]; r[2] = x[2] - y[2]; };
  auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  sub(b, a, ab);
  sub(c, a, ac);
  sub(p, a, ap);
  auto set = [&](double wa, double wb, double wc) {
    for (int k = 0; k < 3; ++k) out[k] = wa * a[k] + wb * b[k] + wc * c[k];
    if (weights) weights[0] = wa, weights[1] = wb, weights[2] = wc;
  };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) {
    set(1, 0, 0);
  } else {
    sub(p, b, bp);
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    const double vc = d1 * d4 - d3 * d2;
    if (d3 >= 0 && d4 <= d3) {
      set(0, 1, 0);
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      const double v = d1 / (d1 - d3);
      set(1 - v, v, 0);
    } else {
      sub(p, c, cp);
      const double d5 = dot(ab, cp), d6 = dot(ac, cp);
      const double vb = d5 * d2 - d1 * d6;
      const double va = d3 * d6 - d5 * d4;
      if (d6 >= 0 && d5 <= d6) {
        set(0, 0, 1);
      } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double w = d2 / (d2 - d6);
        set(1 - w, 0, w);
      } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        set(0, 1 - w, w);
      } else {
        const double denom = va + vb + vc;
        if (denom == 0 || !std::isfinite(denom)) {  // degenerate triangle: nearest of the corners
          set(1, 0, 0);
        } else {
          const double v = vb / denom, w = vc / denom;
          set(1 - v - w, v, w);
        }
      }
    }
  }
  double r[3];
  sub(p, out, r);
  return dot(r, r);
}

// A ray with the hits collected by the context filter.
struct RawHit {
  double t;
  Index shape;
  Index face;
  float facing;  // sign of dot(direction, normal) in object space of the hit's shape
};

struct CollectContext {
  RTCIntersectContext context;  // first member: Embree hands this pointer back
  std::vector<RawHit>* hits;
  const std::vector<std::unique_ptr<Shape>>* shapes;
};

void collect_filter(const RTCFilterFunctionNArguments* args) {
  const auto* c = reinterpret_cast<const CollectContext*>(args->context);
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned inst = RTCHitN_instID(args->hit, N, i, 0);
    const unsigned geom = RTCHitN_geomID(args->hit, N, i);
    const unsigned shape = inst != RTC_INVALID_GEOMETRY_ID ? inst : geom;
    const Shape& s = *(*c->shapes)[shape];
    const unsigned prim = RTCHitN_primID(args->hit, N, i);
    const float facing = RTCRayN_dir_x(args->ray, N, i) * RTCHitN_Ng_x(args->hit, N, i) +
                         RTCRayN_dir_y(args->ray, N, i) * RTCHitN_Ng_y(args->hit, N, i) +
                         RTCRayN_dir_z(args->ray, N, i) * RTCHitN_Ng_z(args->hit, N, i);
    c->hits->push_back({static_cast<double>(RTCRayN_tfar(args->ray, N, i)), static_cast<Index>(shape),
                        s.kind == Kind::Mesh ? s.face_of(prim) : 0, facing});
    args->valid[i] = 0;  // reject: traversal goes on and finds every hit
  }
}

}  // namespace

// ------------------------------------------------------------------ batches

void RayBatch::origin(std::size_t i, double* o) const {
  for (int k = 0; k < 3; ++k) o[k] = origins_d ? origins_d[3 * i + k] : origins_f[3 * i + k];
}
void RayBatch::direction(std::size_t i, double* d) const {
  for (int k = 0; k < 3; ++k) d[k] = directions_d ? directions_d[3 * i + k] : directions_f[3 * i + k];
}

void validate_rays(const RayBatch& rays) {
  std::atomic<std::size_t> first_bad{rays.n};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      double o[3], d[3];
      rays.origin(i, o);
      rays.direction(i, d);
      const bool finite = std::isfinite(o[0]) && std::isfinite(o[1]) && std::isfinite(o[2]) && std::isfinite(d[0]) &&
                          std::isfinite(d[1]) && std::isfinite(d[2]);
      const double tn = rays.near(i), tf = rays.far(i);
      if (!finite || (d[0] == 0 && d[1] == 0 && d[2] == 0) || !(tn >= 0) || std::isinf(tn) || !(tf >= tn)) {
        std::size_t cur = first_bad.load();
        while (i < cur && !first_bad.compare_exchange_weak(cur, i)) {
        }
        return;
      }
    }
  });
  const std::size_t i = first_bad.load();
  if (i == rays.n) return;
  double o[3], d[3];
  rays.origin(i, o);
  rays.direction(i, d);
  auto fmt = [](const double* x) {
    return "(" + std::to_string(x[0]) + ", " + std::to_string(x[1]) + ", " + std::to_string(x[2]) + ")";
  };
  std::string why;
  if (!(std::isfinite(o[0]) && std::isfinite(o[1]) && std::isfinite(o[2])))
    why = "has a non-finite origin " + fmt(o);
  else if (!(std::isfinite(d[0]) && std::isfinite(d[1]) && std::isfinite(d[2])))
    why = "has a non-finite direction " + fmt(d);
  else if (d[0] == 0 && d[1] == 0 && d[2] == 0)
    why = "has a zero-length direction";
  else
    why = "has tnear " + std::to_string(rays.near(i)) + " and tfar " + std::to_string(rays.far(i)) +
          " (need 0 <= tnear <= tfar, tnear finite)";
  throw InvalidInput("ray " + std::to_string(i) + " " + why);
}

namespace {
// A query met a ray validate_rays rejects: raise its error naming the first such ray.
[[noreturn]] void throw_invalid_rays(const RayBatch& rays) {
  validate_rays(rays);
  throw InvalidInput("invalid ray in the batch");
}
}  // namespace

// ------------------------------------------------------------------ the scene

struct RayScene::Impl {
  RTCScene scene = nullptr;
  BuildQuality quality;
  bool robust;
  std::atomic<bool> dirty{true};
  std::vector<std::unique_ptr<Shape>> shapes;
  bool has_user = false;
  bool has_instances = false;
  std::mutex commit_mutex;
  // The same geometries in a scene with the context-filter flag, committed on first use.
  RTCScene collect = nullptr;
  std::atomic<bool> collect_dirty{true};

  void ensure_collect() {
    std::lock_guard<std::mutex> lock(commit_mutex);
    if (!collect_dirty) return;
    rtcCommitScene(collect);
    check_device("building the BVH");
    collect_dirty = false;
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
      if (s.kind == Kind::Mesh) {
        g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                              3 * sizeof(float), std::max<std::size_t>(s.n_vertices, 1)));
        for (std::size_t k = 0; k < 3 * s.n_vertices; ++k) v[k] = static_cast<float>(s.world[k]);
        auto* idx = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), s.corners.size() / 3));
        std::copy(s.corners.begin(), s.corners.end(), idx);
        rtcCommitGeometry(g);
      } else {
        g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_USER);
        rtcSetGeometryUserPrimitiveCount(g, 1);
        rtcSetGeometryUserData(g, &s);
        rtcSetGeometryBoundsFunction(g, quadric_bounds, nullptr);
        rtcCommitGeometry(g);
      }
      rtcAttachGeometryByID(flat, g, static_cast<unsigned>(id));
      flat_geometries.push_back(g);
    }
    rtcCommitScene(flat);
    check_device("building the point-query scene");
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
    RTCScene s = rtcNewScene(device());
    int flags = filter ? RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION : 0;
    if (robust) flags |= RTC_SCENE_FLAG_ROBUST;
    rtcSetSceneFlags(s, static_cast<RTCSceneFlags>(flags));
    rtcSetSceneBuildQuality(s, build_quality());
    return s;
  }

  void write_vertices(Shape& s, const double* points) {
    auto* buffer = static_cast<float*>(rtcGetGeometryBufferData(s.triangles, RTC_BUFFER_TYPE_VERTEX, 0));
    for (std::size_t k = 0; k < 3 * s.n_vertices; ++k) buffer[k] = static_cast<float>(points[k]);
    s.world.assign(points, points + 3 * s.n_vertices);
    if (s.transformed) {
      for (std::size_t v = 0; v < s.n_vertices; ++v) {
        const double* p = points + 3 * v;
        for (int r = 0; r < 3; ++r)
          s.world[3 * v + r] = s.xf[4 * r] * p[0] + s.xf[4 * r + 1] * p[1] + s.xf[4 * r + 2] * p[2] + s.xf[4 * r + 3];
      }
    }
  }

  const Shape& shape_of_hit(unsigned inst, unsigned geom) const {
    return *shapes[inst != RTC_INVALID_GEOMETRY_ID ? inst : geom];
  }
};

RayScene::RayScene(BuildQuality quality, bool robust) : impl_(new Impl) {
  impl_->quality = quality;
  impl_->robust = robust;
  impl_->scene = impl_->new_scene(false);
  impl_->collect = impl_->new_scene(true);
  check_device("creating the Embree scene");
}

RayScene::~RayScene() {
  for (auto& s : impl_->shapes) {
    if (s->geometry) rtcReleaseGeometry(s->geometry);
    if (s->triangles && s->triangles != s->geometry) rtcReleaseGeometry(s->triangles);
    if (s->child) rtcReleaseScene(s->child);
  }
  impl_->release_flat();
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->collect) rtcReleaseScene(impl_->collect);
}

std::size_t RayScene::n_shapes() const { return impl_->shapes.size(); }
bool RayScene::is_mesh(Index shape) const {
  return shape >= 0 && static_cast<std::size_t>(shape) < impl_->shapes.size() &&
         impl_->shapes[shape]->kind == Kind::Mesh;
}

Index RayScene::add_mesh(const double* points, std::size_t n_vertices, FaceListView faces, const double* transform) {
  validate_faces(faces, n_vertices);
  validate_points(points, n_vertices);
  auto s = std::make_unique<Shape>();
  s->kind = Kind::Mesh;
  s->n_vertices = n_vertices;
  if (transform) {
    for (int k = 0; k < 16; ++k)
      if (!std::isfinite(transform[k])) throw InvalidInput("the transform has a non-finite entry");
    std::copy(transform, transform + 16, s->xf);
    mat3_inverse_transpose(s->xf, s->normal_matrix);
    static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    s->transformed = !std::equal(s->xf, s->xf + 16, identity);
  }
  bool all_triangles = true;
  std::size_t n_tris = 0;
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    n_tris += faces.size(f) - 2;
    all_triangles &= faces.size(f) == 3;
  }
  s->corners.reserve(3 * n_tris);
  if (!all_triangles) {
    s->tri_face.reserve(n_tris);
    s->face_first_tri.resize(faces.n_faces);
  }
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const Index begin = faces.offsets[f], end = faces.offsets[f + 1];
    if (!all_triangles) s->face_first_tri[f] = static_cast<Index>(s->tri_face.size());
    for (Index c = begin + 1; c + 1 < end; ++c) {
      s->corners.push_back(static_cast<std::uint32_t>(faces.indices[begin]));
      s->corners.push_back(static_cast<std::uint32_t>(faces.indices[c]));
      s->corners.push_back(static_cast<std::uint32_t>(faces.indices[c + 1]));
      if (!all_triangles) s->tri_face.push_back(static_cast<Index>(f));
    }
  }
  RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree's own buffers carry the padding its SIMD loads read past the last vertex.
  rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), std::max<std::size_t>(n_vertices, 1));
  auto* idx = static_cast<std::uint32_t*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), n_tris));
  std::copy(s->corners.begin(), s->corners.end(), idx);
  rtcSetGeometryBuildQuality(g, impl_->build_quality());
  s->triangles = g;
  impl_->write_vertices(*s, points);
  rtcCommitGeometry(g);
  const unsigned id = static_cast<unsigned>(impl_->shapes.size());
  if (s->transformed) {
    s->child = impl_->new_scene(true);
    rtcAttachGeometryByID(s->child, g, 0);
    rtcCommitScene(s->child);
    RTCGeometry inst = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, s->child);
    float m[12];  // RTC_FORMAT_FLOAT3X4_ROW_MAJOR
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) m[4 * r + c] = static_cast<float>(s->xf[4 * r + c]);
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, m);
    rtcCommitGeometry(inst);
    s->geometry = inst;
    impl_->has_instances = true;
  } else {
    s->geometry = g;
  }
  rtcAttachGeometryByID(impl_->scene, s->geometry, id);
  rtcAttachGeometryByID(impl_->collect, s->geometry, id);
  check_device("adding a mesh");
  s->dirty = false;
  impl_->shapes.push_back(std::move(s));
  impl_->dirty = true;
  return static_cast<Index>(id);
}

namespace {
RTCGeometry new_quadric_geometry(Shape* s) {
  RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, 1);
  rtcSetGeometryUserData(g, s);
  rtcSetGeometryBoundsFunction(g, quadric_bounds, nullptr);
  rtcSetGeometryIntersectFunction(g, quadric_intersect);
  rtcSetGeometryOccludedFunction(g, quadric_occluded);
  rtcCommitGeometry(g);
  return g;
}
}  // namespace

Index RayScene::add_sphere(const double* center, double radius) {
  if (!(radius > 0) || !std::isfinite(radius)) throw InvalidInput("the sphere radius must be positive and finite, got " + std::to_string(radius));
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(center[k])) throw InvalidInput("the sphere centre has a non-finite coordinate");
  auto s = std::make_unique<Shape>();
  s->kind = Kind::Sphere;
  const double c[3] = {center[0], center[1], center[2]};
  // x^2 + y^2 + z^2 - 2 c.p + |c|^2 - r^2
  const double q[10] = {1, 1, 1, 0, 0, 0, -2 * c[0], -2 * c[1], -2 * c[2], c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - radius * radius};
  std::copy(q, q + 10, s->q);
  for (int k = 0; k < 3; ++k) {
    s->center[k] = c[k];
    s->lo[k] = s->bounds_lo[k] = c[k] - radius;
    s->hi[k] = s->bounds_hi[k] = c[k] + radius;
  }
  s->radius = radius;
  s->geometry = new_quadric_geometry(s.get());
  const unsigned id = static_cast<unsigned>(impl_->shapes.size());
  rtcAttachGeometryByID(impl_->scene, s->geometry, id);
  rtcAttachGeometryByID(impl_->collect, s->geometry, id);
  check_device("adding a sphere");
  impl_->shapes.push_back(std::move(s));
  impl_->has_user = true;
  impl_->dirty = true;
  return static_cast<Index>(id);
}

namespace {
// The quadric f(x) = [x 1] Q [x 1]^T as the symmetric 4x4 Q (row-major) and back to A..J.
void quadric_matrix(const double* c, double* Q) {
  const double m[16] = {c[0], c[3] / 2, c[4] / 2, c[6] / 2, c[3] / 2, c[1], c[5] / 2, c[7] / 2,
                        c[4] / 2, c[5] / 2, c[2], c[8] / 2, c[6] / 2, c[7] / 2, c[8] / 2, c[9]};
  std::copy(m, m + 16, Q);
}
void quadric_coefficients(const double* Q, double* c) {
  const double out[10] = {Q[0], Q[5], Q[10], 2 * Q[1], 2 * Q[2], 2 * Q[6], 2 * Q[3], 2 * Q[7], 2 * Q[11], Q[15]};
  std::copy(out, out + 10, c);
}
// Inverse of an affine 4x4 (row-major, last row 0 0 0 1) as 3 rows of 4; false if singular.
bool affine_inverse(const double* m, double* out) {
  const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  const double scale = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(d) + std::abs(e) + std::abs(f) +
                       std::abs(g) + std::abs(h) + std::abs(i);
  if (!(std::abs(det) > 1e-12 * scale * scale * scale)) return false;
  const double inv[9] = {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
                         (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
                         (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) out[4 * r + k] = inv[3 * r + k];
    out[4 * r + 3] = -(inv[3 * r] * m[3] + inv[3 * r + 1] * m[7] + inv[3 * r + 2] * m[11]);
  }
  return true;
}
}  // namespace

Index RayScene::add_quadric(const double* coefficients, const double* lo, const double* hi, const double* transform) {
  for (int k = 0; k < 10; ++k)
    if (!std::isfinite(coefficients[k])) throw InvalidInput("quadric coefficient " + std::to_string(k) + " is not finite");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(lo[k]) || !std::isfinite(hi[k]) || !(lo[k] <= hi[k]))
      throw InvalidInput("the quadric's bounding box must be finite with lo <= hi (axis " + std::to_string(k) + ")");
  auto s = std::make_unique<Shape>();
  s->kind = Kind::Quadric;
  std::copy(lo, lo + 3, s->lo);
  std::copy(hi, hi + 3, s->hi);
  if (!transform) {
    std::copy(coefficients, coefficients + 10, s->q);
    std::copy(lo, lo + 3, s->bounds_lo);
    std::copy(hi, hi + 3, s->bounds_hi);
  } else {
    for (int k = 0; k < 16; ++k)
      if (!std::isfinite(transform[k])) throw InvalidInput("the quadric's transform has a non-finite entry");
    if (transform[12] != 0 || transform[13] != 0 || transform[14] != 0 || transform[15] != 1)
      throw InvalidInput("the quadric's transform must be affine (last row 0 0 0 1)");
    if (!affine_inverse(transform, s->world_to_local)) throw InvalidInput("the quadric's transform is singular");
    std::copy(transform, transform + 16, s->xf);  // local -> world, for the box's faces and edges
    s->box_in_local_frame = true;
    // World quadric f(N x) for N = world -> local: Q_world = N^T Q N (exact algebra, O(1)).
    double Q[16], N[16] = {0}, NQ[16] = {0}, W[16] = {0};
    quadric_matrix(coefficients, Q);
    std::copy(s->world_to_local, s->world_to_local + 12, N);
    N[15] = 1;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) NQ[4 * r + c] += N[4 * k + r] * Q[4 * k + c];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) W[4 * r + c] += NQ[4 * r + k] * N[4 * k + c];
    quadric_coefficients(W, s->q);
    for (int k = 0; k < 3; ++k) {
      s->bounds_lo[k] = kInf;
      s->bounds_hi[k] = -kInf;
    }
    for (int corner = 0; corner < 8; ++corner) {
      const double p[3] = {corner & 1 ? hi[0] : lo[0], corner & 2 ? hi[1] : lo[1], corner & 4 ? hi[2] : lo[2]};
      for (int r = 0; r < 3; ++r) {
        const double w = transform[4 * r] * p[0] + transform[4 * r + 1] * p[1] + transform[4 * r + 2] * p[2] + transform[4 * r + 3];
        s->bounds_lo[r] = std::min(s->bounds_lo[r], w);
        s->bounds_hi[r] = std::max(s->bounds_hi[r], w);
      }
    }
  }
  s->geometry = new_quadric_geometry(s.get());
  const unsigned id = static_cast<unsigned>(impl_->shapes.size());
  rtcAttachGeometryByID(impl_->scene, s->geometry, id);
  rtcAttachGeometryByID(impl_->collect, s->geometry, id);
  check_device("adding a quadric");
  impl_->shapes.push_back(std::move(s));
  impl_->has_user = true;
  impl_->dirty = true;
  return static_cast<Index>(id);
}

void RayScene::update_mesh(Index shape, const double* points, std::size_t n_vertices) {
  if (!is_mesh(shape)) throw InvalidInput("shape " + std::to_string(shape) + " is not a mesh of this scene");
  Shape& s = *impl_->shapes[shape];
  if (n_vertices != s.n_vertices)
    throw InvalidInput("mesh " + std::to_string(shape) + " has " + std::to_string(s.n_vertices) + " vertices, got " +
                       std::to_string(n_vertices));
  validate_points(points, n_vertices);
  impl_->write_vertices(s, points);
  // From now on this geometry is refit in place instead of rebuilt.
  rtcSetGeometryBuildQuality(s.triangles, RTC_BUILD_QUALITY_REFIT);
  rtcUpdateGeometryBuffer(s.triangles, RTC_BUFFER_TYPE_VERTEX, 0);
  s.dirty = true;
  impl_->dirty = true;
}

void RayScene::commit() {
  // Queries commit on demand with the GIL released: two threads may get here at once.
  std::lock_guard<std::mutex> lock(impl_->commit_mutex);
  if (!impl_->dirty) return;
  for (auto& s : impl_->shapes) {
    if (s->kind != Kind::Mesh || !s->dirty) continue;
    rtcCommitGeometry(s->triangles);
    if (s->child) {
      rtcCommitScene(s->child);
      rtcCommitGeometry(s->geometry);
    }
    s->dirty = false;
  }
  rtcCommitScene(impl_->scene);
  check_device("building the BVH");
  impl_->dirty = false;
  impl_->collect_dirty = true;
  impl_->flat_dirty = true;
  if (impl_->has_instances) impl_->build_flat();
}

// ------------------------------------------------------------------ first hit

namespace {

constexpr std::size_t kBlock = 256;

// Loads ray i as floats. A ray validate_rays would reject is replaced by an inactive one
// (tfar < tnear: Embree skips it) and reported by returning false; the caller then throws.
bool to_float_ray(const RayBatch& rays, std::size_t i, float* o, float* d, float& tn, float& tf) {
  double od[3], dd[3];
  rays.origin(i, od);
  rays.direction(i, dd);
  const double near = rays.near(i), far = rays.far(i);
  const bool ok = std::isfinite(od[0]) && std::isfinite(od[1]) && std::isfinite(od[2]) && std::isfinite(dd[0]) &&
                  std::isfinite(dd[1]) && std::isfinite(dd[2]) && (dd[0] != 0 || dd[1] != 0 || dd[2] != 0) &&
                  near >= 0 && !std::isinf(near) && far >= near;
  if (!ok) {
    o[0] = o[1] = o[2] = 0;
    d[0] = d[1] = 0;
    d[2] = 1;
    tn = 1;
    tf = 0;
    return false;
  }
  for (int k = 0; k < 3; ++k) {
    o[k] = static_cast<float>(od[k]);
    d[k] = static_cast<float>(dd[k]);
  }
  tn = static_cast<float>(near);
  tf = far >= static_cast<double>(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                                    : static_cast<float>(far);
  return true;
}

// Loads ray i of the batch into a single Embree ray; an invalid ray flags the batch.
void load_ray(const RayBatch& rays, std::size_t i, unsigned id, RTCRay& ray, std::atomic<bool>& invalid) {
  float o[3], d[3], tn, tf;
  if (!to_float_ray(rays, i, o, d, tn, tf)) invalid = true;
  ray.org_x = o[0], ray.org_y = o[1], ray.org_z = o[2];
  ray.dir_x = d[0], ray.dir_y = d[1], ray.dir_z = d[2];
  ray.tnear = tn, ray.tfar = tf, ray.time = 0;
  ray.mask = 0xFFFFFFFFu, ray.id = id, ray.flags = 0;
}

// Packets pay off when a block's rays run nearly parallel (camera rays); scattered rays go
// through the stream interface. Measured on armadillo with 1M rays, 2 cores.
int pick_packet(const RayBatch& rays, std::size_t begin, std::size_t end) {
  // Neighbouring samples (every 4th ray) within ~11 degrees of each other, for all but a few
  // pairs (a camera block may wrap from the end of one image row to the start of the next).
  double prev[3], d[3];
  rays.direction(begin, prev);
  double n_prev = std::sqrt(prev[0] * prev[0] + prev[1] * prev[1] + prev[2] * prev[2]);
  int pairs = 0, coherent = 0;
  for (std::size_t i = begin + 4; i < end; i += 4) {
    rays.direction(i, d);
    const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    ++pairs;
    coherent += d[0] * prev[0] + d[1] * prev[1] + d[2] * prev[2] >= 0.98 * n * n_prev;
    std::copy(d, d + 3, prev);
    n_prev = n;
  }
  return pairs > 0 && coherent * 8 >= pairs * 7 ? 16 : -1;
}

}  // namespace

void RayScene::intersect(const RayBatch& rays, const HitArrays& out, int packet) const {
  const Impl& im = *impl_;
  const int requested = packet;
  std::atomic<bool> invalid{false};
  auto write = [&](std::size_t i, float tfar, unsigned geom, unsigned inst, unsigned prim, float u, float v, float nx,
                   float ny, float nz) {
    if (geom == RTC_INVALID_GEOMETRY_ID) {
      out.t[i] = kInf;
      if (out.shape) out.shape[i] = -1;
      if (out.face) out.face[i] = -1;
      if (out.triangle) out.triangle[i] = -1;
      if (out.u) out.u[i] = kNaNf;
      if (out.v) out.v[i] = kNaNf;
      if (out.normal) out.normal[3 * i] = out.normal[3 * i + 1] = out.normal[3 * i + 2] = kNaNf;
      if (out.point) out.point[3 * i] = out.point[3 * i + 1] = out.point[3 * i + 2] = kNaN;
      return;
    }
    const unsigned shape_id = inst != RTC_INVALID_GEOMETRY_ID ? inst : geom;
    const Shape& s = *im.shapes[shape_id];
    out.t[i] = tfar;
    if (out.shape) out.shape[i] = static_cast<Index>(shape_id);
    const bool mesh = s.kind == Kind::Mesh;
    if (out.face) out.face[i] = mesh ? s.face_of(prim) : 0;
    if (out.triangle) out.triangle[i] = mesh ? s.fan_of(prim) : 0;
    if (out.u) out.u[i] = u;
    if (out.v) out.v[i] = v;
    if (out.normal) {
      double n[3] = {nx, ny, nz};
      if (s.transformed) {
        const double* m = s.normal_matrix;
        const double w[3] = {m[0] * n[0] + m[1] * n[1] + m[2] * n[2], m[3] * n[0] + m[4] * n[1] + m[5] * n[2],
                             m[6] * n[0] + m[7] * n[1] + m[8] * n[2]};
        n[0] = w[0], n[1] = w[1], n[2] = w[2];
      }
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const double inv = len > 0 ? 1.0 / len : 0.0;
      for (int k = 0; k < 3; ++k) out.normal[3 * i + k] = static_cast<float>(n[k] * inv);
    }
    if (out.point) {
      double o[3], d[3];
      rays.origin(i, o);
      rays.direction(i, d);
      for (int k = 0; k < 3; ++k) out.point[3 * i + k] = o[k] + static_cast<double>(tfar) * d[k];
    }
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.n, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    const int packet = requested != 0 ? requested : (im.has_user ? 1 : pick_packet(rays, r.begin(), r.end()));
    if (packet < 0) {
      if (packet == -2) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      RTCRayHit stream[kBlock];
      const std::size_t m = r.end() - r.begin();
      for (std::size_t k = 0; k < m; ++k) {
        RTCRayHit& rh = stream[k];
        load_ray(rays, r.begin() + k, static_cast<unsigned>(k), rh.ray, invalid);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect1M(im.scene, &context, stream, static_cast<unsigned>(m), sizeof(RTCRayHit));
      for (std::size_t k = 0; k < m; ++k) {
        const RTCRayHit& rh = stream[k];
        write(r.begin() + k, rh.ray.tfar, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v, rh.hit.Ng_x,
              rh.hit.Ng_y, rh.hit.Ng_z);
      }
    } else if (packet == 16) {
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      for (std::size_t b = r.begin(); b < r.end(); b += 16) {
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        const std::size_t m = std::min<std::size_t>(16, r.end() - b);
        for (std::size_t k = 0; k < 16; ++k) {
          float o[3] = {0, 0, 0}, d[3] = {0, 0, 1}, tn = 0, tf = 0;
          valid[k] = k < m ? -1 : 0;
          if (k < m && !to_float_ray(rays, b + k, o, d, tn, tf)) invalid = true;
          rh.ray.org_x[k] = o[0], rh.ray.org_y[k] = o[1], rh.ray.org_z[k] = o[2];
          rh.ray.dir_x[k] = d[0], rh.ray.dir_y[k] = d[1], rh.ray.dir_z[k] = d[2];
          rh.ray.tnear[k] = tn, rh.ray.tfar[k] = tf, rh.ray.time[k] = 0;
          rh.ray.mask[k] = 0xFFFFFFFFu, rh.ray.id[k] = static_cast<unsigned>(k), rh.ray.flags[k] = 0;
          rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, im.scene, &context, &rh);
        for (std::size_t k = 0; k < m; ++k)
          write(b + k, rh.ray.tfar[k], rh.hit.geomID[k], rh.hit.instID[0][k], rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k],
                rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]);
      }
    } else {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        RTCRayHit rh;
        load_ray(rays, i, 0, rh.ray, invalid);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(im.scene, &context, &rh);
        write(i, rh.ray.tfar, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v, rh.hit.Ng_x, rh.hit.Ng_y,
              rh.hit.Ng_z);
      }
    }
  }, tbb::simple_partitioner());
  if (invalid) throw_invalid_rays(rays);
}

void RayScene::occluded(const RayBatch& rays, std::uint8_t* out, int packet) const {
  const Impl& im = *impl_;
  const int requested = packet;
  std::atomic<bool> invalid{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.n, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    const int packet = requested != 0 ? requested : (im.has_user ? 1 : pick_packet(rays, r.begin(), r.end()));
    if (packet < 0) {
      if (packet == -2) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      RTCRay stream[kBlock];
      const std::size_t m = r.end() - r.begin();
      for (std::size_t k = 0; k < m; ++k) {
        RTCRay& ray = stream[k];
        load_ray(rays, r.begin() + k, static_cast<unsigned>(k), ray, invalid);
      }
      rtcOccluded1M(im.scene, &context, stream, static_cast<unsigned>(m), sizeof(RTCRay));
      for (std::size_t k = 0; k < m; ++k) out[r.begin() + k] = stream[k].tfar == -std::numeric_limits<float>::infinity();
    } else if (packet == 16) {
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      for (std::size_t b = r.begin(); b < r.end(); b += 16) {
        alignas(64) RTCRay16 ray;
        alignas(64) int valid[16];
        const std::size_t m = std::min<std::size_t>(16, r.end() - b);
        for (std::size_t k = 0; k < 16; ++k) {
          float o[3] = {0, 0, 0}, d[3] = {0, 0, 1}, tn = 0, tf = 0;
          valid[k] = k < m ? -1 : 0;
          if (k < m && !to_float_ray(rays, b + k, o, d, tn, tf)) invalid = true;
          ray.org_x[k] = o[0], ray.org_y[k] = o[1], ray.org_z[k] = o[2];
          ray.dir_x[k] = d[0], ray.dir_y[k] = d[1], ray.dir_z[k] = d[2];
          ray.tnear[k] = tn, ray.tfar[k] = tf, ray.time[k] = 0;
          ray.mask[k] = 0xFFFFFFFFu, ray.id[k] = static_cast<unsigned>(k), ray.flags[k] = 0;
        }
        rtcOccluded16(valid, im.scene, &context, &ray);
        for (std::size_t k = 0; k < m; ++k) out[b + k] = ray.tfar[k] == -std::numeric_limits<float>::infinity();
      }
    } else {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        RTCRay ray;
        load_ray(rays, i, 0, ray, invalid);
        rtcOccluded1(im.scene, &context, &ray);
        out[i] = ray.tfar == -std::numeric_limits<float>::infinity();
      }
    }
  }, tbb::simple_partitioner());
  if (invalid) throw_invalid_rays(rays);
}

// ------------------------------------------------------------------ all hits

namespace {

// Sorts the hits of one ray by t and merges duplicates: the same face twice (the diagonal of a
// fan-triangulated polygon), and two faces of the same shape at the same t facing the same way
// (a ray through a shared edge: one crossing). Two faces at the same t facing opposite ways
// (grazing a silhouette edge) stay two hits, so parity is unchanged.
void sort_and_merge(std::vector<RawHit>& hits, std::size_t begin, double t_eps) {
  std::sort(hits.begin() + begin, hits.end(), [](const RawHit& a, const RawHit& b) {
    return a.t < b.t || (a.t == b.t && (a.shape < b.shape || (a.shape == b.shape && a.face < b.face)));
  });
  std::size_t w = begin;
  for (std::size_t k = begin; k < hits.size(); ++k) {
    bool duplicate = false;
    for (std::size_t j = w; j-- > begin;) {
      if (hits[k].t - hits[j].t > t_eps * (1.0 + std::abs(hits[k].t))) break;
      if (hits[j].shape != hits[k].shape) continue;
      if (hits[j].face == hits[k].face || (hits[j].facing > 0) == (hits[k].facing > 0)) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) hits[w++] = hits[k];
  }
  hits.resize(w);
}

constexpr double kMergeEps = 1e-6;

void cast_collect(RTCScene scene, CollectContext& c, const float* o, const float* d, float tn, float tf) {
  RTCRayHit rh;
  rh.ray.org_x = o[0], rh.ray.org_y = o[1], rh.ray.org_z = o[2];
  rh.ray.dir_x = d[0], rh.ray.dir_y = d[1], rh.ray.dir_z = d[2];
  rh.ray.tnear = tn, rh.ray.tfar = tf, rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu, rh.ray.id = 0, rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &c.context, &rh);
}

}  // namespace

AllHits RayScene::all_hits(const RayBatch& rays) const {
  impl_->ensure_collect();
  const Impl& im = *impl_;
  std::atomic<bool> invalid{false};
  const std::size_t n_blocks = (rays.n + kBlock - 1) / kBlock;
  std::vector<std::vector<RawHit>> block_hits(n_blocks);
  AllHits result;
  result.offsets.assign(rays.n + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) {
      std::vector<RawHit>& hits = block_hits[b];
      CollectContext c;
      rtcInitIntersectContext(&c.context);
      c.context.filter = collect_filter;
      c.hits = &hits;
      c.shapes = &im.shapes;
      const std::size_t end = std::min(rays.n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        float o[3], d[3], tn, tf;
        if (!to_float_ray(rays, i, o, d, tn, tf)) invalid = true;
        const std::size_t before = hits.size();
        cast_collect(im.collect, c, o, d, tn, tf);
        sort_and_merge(hits, before, kMergeEps);
        result.offsets[i + 1] = static_cast<std::int64_t>(hits.size() - before);
      }
    }
  });
  if (invalid) throw_invalid_rays(rays);
  for (std::size_t i = 0; i < rays.n; ++i) result.offsets[i + 1] += result.offsets[i];
  const auto total = static_cast<std::size_t>(result.offsets[rays.n]);
  result.t.resize(total);
  result.shape.resize(total);
  result.face.resize(total);
  tbb::parallel_for(std::size_t{0}, n_blocks, [&](std::size_t b) {
    std::size_t at = static_cast<std::size_t>(result.offsets[b * kBlock]);
    for (const RawHit& h : block_hits[b]) {
      result.t[at] = h.t;
      result.shape[at] = h.shape;
      result.face[at] = h.face;
      ++at;
    }
  });
  return result;
}

// ------------------------------------------------------------------ containment

// ------------------------------------------------------------------ winding numbers

namespace {

// Generalized winding number of one mesh's triangles around p (Jacobson, Kavan and
// Sorkine-Hornung 2013): the signed solid angles (Van Oosterom-Strackee) summed over 4 pi. 1
// inside a closed outward mesh, 0 outside, in between near holes and gaps. O(triangles).
double mesh_winding_number(const Shape& s, const double* p) {
  double total = 0;
  const std::size_t n_tri = s.corners.size() / 3;
  for (std::size_t t = 0; t < n_tri; ++t) {
    double a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = s.world[3 * s.corners[3 * t] + k] - p[k];
      b[k] = s.world[3 * s.corners[3 * t + 1] + k] - p[k];
      c[k] = s.world[3 * s.corners[3 * t + 2] + k] - p[k];
    }
    const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    const double lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                       a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const double bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
    const double ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
    total += 2 * std::atan2(det, la * lb * lc + ab * lc + bc * la + ca * lb);
  }
  return total / (4 * M_PI);
}

// Inside by winding number (>= 1/2) for the mesh `shape`, or any mesh when shape < 0.
bool inside_by_winding(const std::vector<std::unique_ptr<Shape>>& shapes, Index shape, const double* p) {
  for (std::size_t id = 0; id < shapes.size(); ++id) {
    if (shape >= 0 && static_cast<Index>(id) != shape) continue;
    if (shapes[id]->kind == Kind::Mesh && mesh_winding_number(*shapes[id], p) >= 0.5) return true;
  }
  return false;
}

}  // namespace

void RayScene::winding_number(const double* points, std::size_t n, Index shape, double* out) const {
  const Impl& im = *impl_;
  if (shape >= 0 && static_cast<std::size_t>(shape) >= im.shapes.size())
    throw InvalidInput("shape " + std::to_string(shape) + " is not in the scene");
  if (shape >= 0 && im.shapes[shape]->kind != Kind::Mesh)
    throw InvalidInput("shape " + std::to_string(shape) + " is a quadric: winding numbers are for meshes");
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      double w = 0;
      for (std::size_t id = 0; id < im.shapes.size(); ++id)
        if ((shape < 0 || static_cast<Index>(id) == shape) && im.shapes[id]->kind == Kind::Mesh)
          w += mesh_winding_number(*im.shapes[id], points + 3 * i);
      out[i] = w;
    }
  });
}

void RayScene::contains(const double* points, std::size_t n, int n_directions, Index shape, std::uint8_t* out,
                        ContainsMethod method) const {
  impl_->ensure_collect();
  const Impl& im = *impl_;
  if (n_directions < 1) throw InvalidInput("contains needs at least one ray direction");
  if (shape >= 0 && static_cast<std::size_t>(shape) >= im.shapes.size())
    throw InvalidInput("shape " + std::to_string(shape) + " is not in the scene");
  bool only_meshes = true;
  for (std::size_t id = 0; id < im.shapes.size(); ++id)
    if ((shape < 0 || static_cast<Index>(id) == shape) && im.shapes[id]->kind != Kind::Mesh) only_meshes = false;
  if (method == ContainsMethod::WindingNumber) {
    if (!only_meshes) throw InvalidInput("contains by winding number needs meshes only (the selection holds a quadric)");
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        const double* p = points + 3 * i;
        const bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
        out[i] = finite && inside_by_winding(im.shapes, shape, p);
      }
    });
    return;
  }
  // A split vote means a ray grazed an edge or passed through a gap: the winding number, exact
  // but O(triangles), settles just those points.
  const bool fallback = method == ContainsMethod::VoteThenWinding && only_meshes;
  // Fixed directions with irrational-looking components: unlikely to line up with mesh edges.
  static const double dirs[7][3] = {{0.5773502691896258, 0.5773502691896258, 0.5773502691896258},
                                    {-0.6741998624632421, 0.2630009181348474, 0.6901965803891013},
                                    {0.1883697049286298, -0.8719898543217645, 0.4518901376345245},
                                    {-0.3420201433256687, -0.4131759111665348, -0.8440344034224543},
                                    {0.8112421851755609, -0.3151447707826385, -0.4924038765061041},
                                    {-0.2268733937712658, 0.9194711580165135, -0.3210770655208627},
                                    {0.4226182617406994, 0.3830222215594890, -0.8213938048432697}};
  const int k_dirs = std::min(n_directions, 7);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 128), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<RawHit> hits;
    std::vector<std::uint8_t> parity(im.shapes.size(), 0);
    CollectContext c;
    rtcInitIntersectContext(&c.context);
    c.context.filter = collect_filter;
    c.hits = &hits;
    c.shapes = &im.shapes;
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const double* p = points + 3 * i;
      bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
      if (!finite || im.shapes.empty()) {
        out[i] = 0;
        continue;
      }
      const float o[3] = {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
      int inside_votes = 0, outside_votes = 0;
      for (int k = 0; k < k_dirs; ++k) {
        const float d[3] = {static_cast<float>(dirs[k][0]), static_cast<float>(dirs[k][1]), static_cast<float>(dirs[k][2])};
        hits.clear();
        cast_collect(im.collect, c, o, d, 0.0f, std::numeric_limits<float>::infinity());
        sort_and_merge(hits, 0, kMergeEps);
        bool inside = false;
        if (shape >= 0) {
          int count = 0;
          for (const RawHit& h : hits) count += h.shape == shape;
          inside = count & 1;
        } else {
          for (const RawHit& h : hits) parity[h.shape] ^= 1;
          for (const RawHit& h : hits) {
            inside |= parity[h.shape] != 0;
            parity[h.shape] = 0;
          }
        }
        (inside ? inside_votes : outside_votes)++;
        // Stop once the majority is decided (a tie counts as outside).
        if (2 * inside_votes > k_dirs || 2 * outside_votes >= k_dirs) break;
      }
      out[i] = (fallback && inside_votes > 0 && outside_votes > 0) ? inside_by_winding(im.shapes, shape, p)
                                                                  : 2 * inside_votes > k_dirs;
    }
  });
}

// ------------------------------------------------------------------ closest point on a clipped quadric

namespace {

// Cyclic Jacobi rotations on a symmetric n x n matrix (n <= 3): a's diagonal ends as the
// eigenvalues, v's columns as the eigenvectors. Quadratically convergent: a few sweeps.
void jacobi_eigen(int n, double a[3][3], double v[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v[i][j] = i == j;
  for (int sweep = 0; sweep < 30; ++sweep) {
    double off = 0, total = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) (i == j ? total : off) += a[i][j] * a[i][j];
    if (off <= 1e-32 * (total + off) || off < 1e-300) return;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = std::abs(theta) > 1e150 ? 0.5 / theta
                                                 : (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
}

// Polynomials with ascending coefficients, degree < 8.
struct Poly {
  double c[8] = {0};
  int degree = 0;
  double operator()(double x) const {
    double r = 0;
    for (int k = degree; k >= 0; --k) r = r * x + c[k];
    return r;
  }
};

Poly poly_mul(const Poly& a, const Poly& b) {
  Poly r;
  r.degree = a.degree + b.degree;
  for (int i = 0; i <= a.degree; ++i)
    for (int j = 0; j <= b.degree; ++j) r.c[i + j] += a.c[i] * b.c[j];
  return r;
}

// The root of p in [a, b], where p(a) and p(b) have opposite signs: Newton steps, falling back
// to bisection whenever a step leaves the bracket.
double bracketed_root(const Poly& p, const Poly& dp, double a, double b) {
  double fa = p(a);
  double x = 0.5 * (a + b);
  for (int it = 0; it < 200; ++it) {
    const double fx = p(x);
    double size = 0;  // the rounding scale of p(x): below it the sign is noise
    for (int j = p.degree; j >= 0; --j) size = size * std::abs(x) + std::abs(p.c[j]);
    if (std::abs(fx) <= 4e-16 * size) return x;
    if ((fx < 0) == (fa < 0)) {
      a = x;
      fa = fx;
    } else {
      b = x;
    }
    const double d = dp(x);
    double next = d != 0 ? x - fx / d : 0.5 * (a + b);
    if (!(next > std::min(a, b) && next < std::max(a, b))) next = 0.5 * (a + b);
    // 1e-14 relative: the roots are polished on the rational function afterwards.
    if (std::abs(next - x) <= 1e-14 * std::abs(x) || std::abs(b - a) <= 1e-14 * (std::abs(a) + std::abs(b))) return next;
    x = next;
  }
  return x;
}

// Real roots of p in (lo, hi), ascending: the derivative's roots cut the interval into
// monotone pieces, each holding at most one root (recursion on the degree, O(degree^3)). A
// derivative root where p nearly vanishes is reported too (a double root).
int real_roots(Poly p, double lo, double hi, double* out) {
  double scale = 0;
  for (int k = 0; k <= p.degree; ++k) scale = std::max(scale, std::abs(p.c[k]));
  while (p.degree > 0 && std::abs(p.c[p.degree]) <= 1e-300) --p.degree;
  if (p.degree == 0 || scale == 0) return 0;
  if (p.degree <= 2) {  // closed form (the stable quadratic formula)
    double r[2];
    int m = 0;
    if (p.degree == 1) {
      r[m++] = -p.c[0] / p.c[1];
    } else {
      const double disc = p.c[1] * p.c[1] - 4 * p.c[2] * p.c[0];
      if (disc >= 0) {
        const double qq = -0.5 * (p.c[1] + (p.c[1] >= 0 ? 1 : -1) * std::sqrt(disc));
        r[m++] = qq / p.c[2];
        if (qq != 0) r[m++] = p.c[0] / qq;
        if (m == 2 && r[0] > r[1]) std::swap(r[0], r[1]);
      }
    }
    int n = 0;
    for (int k = 0; k < m; ++k)
      if (r[k] > lo && r[k] < hi) out[n++] = r[k];
    return n;
  }
  Poly dp;
  dp.degree = p.degree - 1;
  for (int k = 1; k <= p.degree; ++k) dp.c[k - 1] = k * p.c[k];
  double cuts[9];
  int n_cuts = 0;
  cuts[n_cuts++] = lo;
  if (p.degree > 1) n_cuts += real_roots(dp, lo, hi, cuts + 1);
  cuts[n_cuts++] = hi;
  int n = 0;
  for (int k = 0; k + 1 < n_cuts; ++k) {
    const double a = cuts[k], b = cuts[k + 1];
    const double fa = p(a), fb = p(b);
    if (k > 0) {
      double size = 0;  // the rounding scale of p(a)
      for (int j = p.degree; j >= 0; --j) size = size * std::abs(a) + std::abs(p.c[j]);
      if (std::abs(fa) <= 1e-14 * size) {
        out[n++] = a;
        continue;  // a (near) double root: p keeps its sign on both sides
      }
    }
    if ((fa < 0) != (fb < 0) && fb != 0) out[n++] = bracketed_root(p, dp, a, b);
  }
  return n;
}

// Points of the quadric z^T A z + b^T z + c = 0 (n <= 3 dimensions, A symmetric) that include
// every critical point of the distance to the origin, passed to emit(z). Lagrange: z = -lambda
// (I + 2 lambda A)^-1 b; in A's eigenbasis (alpha_i, beta = Q^T b) the constraint is
// g(lambda) = c - sum_i beta_i^2 lambda (1 + alpha_i lambda) / (1 + 2 alpha_i lambda)^2 = 0, a
// rational function with poles at -1 / (2 alpha_i); its numerator polynomial (degree <= 6) is
// solved on the whole real line. Where a pole's weight beta_i^2 vanishes (the origin on a
// symmetry plane) the critical points sit at the pole with a free coordinate: those circles
// (or point pairs) are emitted directly, sampled. A singular A (cylinders, planes,
// paraboloids) just drops its poles; a cone's apex (the centre, on the surface) is emitted too.
template <class Emit>
void quadric_critical_points(int n, const double A[3][3], const double* b, double c, Emit&& emit) {
  double a[3][3], Q[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = i < n && j < n ? A[i][j] : 0;
  jacobi_eigen(n, a, Q);
  double alpha[3] = {0, 0, 0}, beta[3] = {0, 0, 0};
  double s = 0, b2 = 0;
  for (int i = 0; i < n; ++i) {
    alpha[i] = a[i][i];
    s = std::max(s, std::abs(alpha[i]));
    for (int k = 0; k < n; ++k) beta[i] += Q[k][i] * b[k];
    b2 += beta[i] * beta[i];
  }
  // Back to the caller's frame, polished onto the surface by Newton steps along the gradient.
  auto finish = [&](const double* y) {
    double z[3] = {0, 0, 0};
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i) z[k] += Q[k][i] * y[i];
    double f = 0, size = 0;
    for (int it = 0; it < 8; ++it) {
      double g[3];
      f = c;
      size = std::abs(c);
      for (int k = 0; k < n; ++k) {
        g[k] = b[k];
        for (int j = 0; j < n; ++j) g[k] += 2 * A[k][j] * z[j];
        f += b[k] * z[k];
        size += std::abs(b[k] * z[k]);
        for (int j = 0; j < n; ++j) {
          f += A[k][j] * z[k] * z[j];
          size += std::abs(A[k][j] * z[k] * z[j]);
        }
      }
      double gg = 0;
      for (int k = 0; k < n; ++k) gg += g[k] * g[k];
      if (std::abs(f) <= 1e-15 * size || !(gg > 0)) break;
      for (int k = 0; k < n; ++k) z[k] -= f * g[k] / gg;
    }
    // Off the surface after polishing (a degenerate conic, e.g. a tangent face's single point,
    // approached too slowly): not a point of the surface, dropped.
    if (!(std::abs(f) <= 1e-10 * size)) return;
    if (std::isfinite(z[0]) && std::isfinite(z[1]) && std::isfinite(z[2])) emit(z);
  };
  if (s == 0) {  // a plane (or nothing, or everything)
    if (b2 > 0) {
      double y[3];
      for (int i = 0; i < n; ++i) y[i] = -c * beta[i] / b2;
      finish(y);
    } else if (c == 0) {
      const double y[3] = {0, 0, 0};
      finish(y);
    }
    return;
  }
  // Eigenvalue groups (equal within rounding: one pole each) and the null space.
  int group[3];
  int n_groups = 0;
  double galpha[3], gweight[3];
  double null_weight = 0;
  bool has_null = false;
  for (int i = 0; i < n; ++i) {
    if (std::abs(alpha[i]) <= 1e-13 * s) {
      alpha[i] = 0;
      group[i] = -1;
      has_null = true;
      null_weight += beta[i] * beta[i];
      continue;
    }
    group[i] = -1;
    for (int g = 0; g < n_groups; ++g)
      if (std::abs(alpha[i] - galpha[g]) <= 1e-10 * s) group[i] = g;
    if (group[i] < 0) {
      group[i] = n_groups;
      galpha[n_groups] = alpha[i];
      gweight[n_groups++] = 0;
    }
    gweight[group[i]] += beta[i] * beta[i];
  }
  for (int i = 0; i < n; ++i)
    if (group[i] >= 0) alpha[i] = galpha[group[i]];
  // In mu = s lambda: s g = s c - sum_g w_g mu (1 + a_g mu) / D_g^2 - w_0 mu, a_g = alpha_g / s,
  // D_g = 1 + 2 a_g mu; times prod D_g^2 over the weighted groups, a polynomial.
  Poly P;
  P.c[0] = s * c;
  Poly square[3];
  for (int g = 0; g < n_groups; ++g) {
    const double ag = galpha[g] / s;
    square[g].degree = 2;
    square[g].c[0] = 1;
    square[g].c[1] = 4 * ag;
    square[g].c[2] = 4 * ag * ag;
  }
  for (int g = 0; g < n_groups; ++g)
    if (gweight[g] > 0) P = poly_mul(P, square[g]);
  for (int k = -1; k < n_groups; ++k) {
    const double w = k < 0 ? null_weight : gweight[k];
    if (!(w > 0)) continue;
    Poly term;
    term.degree = k < 0 ? 1 : 2;
    term.c[1] = -w;
    if (k >= 0) term.c[2] = -w * galpha[k] / s;
    for (int g = 0; g < n_groups; ++g)
      if (g != k && gweight[g] > 0) term = poly_mul(term, square[g]);
    P.degree = std::max(P.degree, term.degree);
    for (int j = 0; j <= term.degree; ++j) P.c[j] += term.c[j];
  }
  double pmax = 0;
  for (int k = 0; k <= P.degree; ++k) pmax = std::max(pmax, std::abs(P.c[k]));
  if (pmax == 0) {  // the origin lies on the surface where every weight vanishes
    const double y[3] = {0, 0, 0};
    finish(y);
  } else {
    for (int k = 0; k <= P.degree; ++k) P.c[k] /= pmax;
    // The leading coefficient is s f(centre) prod 4 a_g^2: with the centre on the surface (a
    // cone's apex, emitted below) it vanishes up to rounding, a root at infinity; dropping it
    // keeps the other roots well conditioned.
    if (null_weight == 0) {
      double fc = c, size = std::abs(c);
      for (int g = 0; g < n_groups; ++g) {
        fc -= gweight[g] / (4 * galpha[g]);
        size += std::abs(gweight[g] / (4 * galpha[g]));
      }
      if (std::abs(fc) <= 1e-12 * size && P.degree > 0) P.c[P.degree--] = 0;
    }
    // Fujiwara's bound on the roots' magnitude: 2 max_k |c_(d-k) / c_d|^(1/k).
    double bound = 0;
    for (int k = 1; k <= P.degree; ++k)
      bound = std::max(bound, std::pow(std::abs(P.c[P.degree - k] / P.c[P.degree]), 1.0 / k));
    bound = std::min(2 * bound * (1 + 1e-12) + 1e-300, 1e16);
    double mus[8];
    const int m = real_roots(P, -bound, bound, mus);
    for (int r = 0; r < m; ++r) {
      double mu = mus[r];
      // Polish on the rational g itself, better conditioned than the expanded polynomial.
      for (int it = 0; it < 2; ++it) {
        double gv = s * c - null_weight * mu, dg = -null_weight;
        for (int g = 0; g < n_groups; ++g) {
          const double ag = galpha[g] / s, D = 1 + 2 * ag * mu;
          gv -= gweight[g] * mu * (1 + ag * mu) / (D * D);
          dg -= gweight[g] / (D * D * D);
        }
        if (!(dg != 0) || !std::isfinite(gv / dg)) break;
        mu -= gv / dg;
      }
      double y[3] = {0, 0, 0};
      bool near_pole = false;
      for (int i = 0; i < n; ++i) {
        const double D = 1 + 2 * alpha[i] / s * mu;
        if (group[i] >= 0 && std::abs(D) < 1e-8) near_pole = true;
        y[i] = -(mu / s) * beta[i] / D;
      }
      if (!near_pole) finish(y);
    }
  }
  // At each pole: the coordinates outside the group follow from lambda, those inside lie on a
  // sphere (a point pair, a circle) of the group's subspace, sampled (nearest point first).
  for (int g = 0; g < n_groups; ++g) {
    const double lambda = -1 / (2 * galpha[g]);
    double y[3] = {0, 0, 0}, centre[3] = {0, 0, 0};
    double rest = c, centre_len2 = 0;
    int members[3], n_members = 0;
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      if (group[i] == g) {
        members[n_members++] = i;
        centre[i] = -beta[i] / (2 * galpha[g]);
        centre_len2 += centre[i] * centre[i];
        continue;
      }
      const double D = 1 + 2 * alpha[i] * lambda;
      if (D == 0) ok = false;
      y[i] = -lambda * beta[i] / D;
      rest += alpha[i] * y[i] * y[i] + beta[i] * y[i];
    }
    const double r2 = (gweight[g] / (4 * galpha[g]) - rest) / galpha[g];
    if (!ok || !(r2 >= 0)) continue;
    const double r = std::sqrt(r2), clen = std::sqrt(centre_len2);
    double dirs[16][3];
    int n_dirs = 0;
    if (clen > 0) {
      for (int sign = -1; sign <= 1; sign += 2) {
        for (int k = 0; k < n_members; ++k) dirs[n_dirs][k] = sign * centre[members[k]] / clen;
        ++n_dirs;
      }
    }
    if (n_members == 1) {
      dirs[n_dirs++][0] = 1;
      dirs[n_dirs++][0] = -1;
    } else if (n_members == 2) {
      for (int k = 0; k < 8; ++k) {
        dirs[n_dirs][0] = std::cos(k * M_PI / 4);
        dirs[n_dirs++][1] = std::sin(k * M_PI / 4);
      }
    } else {
      for (int k = 0; k < 6; ++k) {
        for (int j = 0; j < 3; ++j) dirs[n_dirs][j] = j == k / 2 ? (k % 2 ? -1 : 1) : 0;
        ++n_dirs;
      }
      for (int k = 0; k < 8; ++k) {
        for (int j = 0; j < 3; ++j) dirs[n_dirs][j] = (k >> j & 1 ? -1 : 1) / std::sqrt(3.0);
        ++n_dirs;
      }
    }
    for (int d = 0; d < n_dirs; ++d) {
      for (int k = 0; k < n_members; ++k) y[members[k]] = centre[members[k]] + r * dirs[d][k];
      finish(y);
    }
  }
  // A singular point (a cone's apex) is no Lagrange point: the centre, when it is on the surface.
  if (!has_null || null_weight == 0) {
    double y[3] = {0, 0, 0}, fc = c, size = std::abs(c);
    for (int i = 0; i < n; ++i) {
      if (alpha[i] == 0) continue;
      y[i] = -beta[i] / (2 * alpha[i]);
      fc -= beta[i] * beta[i] / (4 * alpha[i]);
      size += std::abs(beta[i] * beta[i] / (4 * alpha[i]));
    }
    if (std::abs(fc) <= 1e-10 * size) finish(y);
  }
}

double quadric_value(const Shape& s, const double* p) {
  const double* q = s.q;
  return q[0] * p[0] * p[0] + q[1] * p[1] * p[1] + q[2] * p[2] * p[2] + q[3] * p[0] * p[1] + q[4] * p[0] * p[2] +
         q[5] * p[1] * p[2] + q[6] * p[0] + q[7] * p[1] + q[8] * p[2] + q[9];
}

// The closest point of the quadric clipped to its box, in world space (the world coefficients
// are exact, and distances are measured there even under a non-rigid placement). Candidates:
// the surface's critical points (3D), those of the conic in each box face plane (the same
// solver in 2D, in an orthonormal frame of the plane) and the surface's crossings of the 12
// box edges; those outside the box are dropped, the nearest wins. Faces farther than the best
// so far are skipped. Returns the squared distance (inf: the clipped surface is empty).
double closest_on_quadric(const Shape& s, const double* p, double bound_d2, double* out) {
  double best = kInf;
  auto consider = [&](const double* x) {
    const double d2 = (x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) + (x[2] - p[2]) * (x[2] - p[2]);
    if (d2 < best && in_box(s, x)) {
      best = d2;
      std::copy(x, x + 3, out);
    }
  };
  const double* q = s.q;
  const double A[3][3] = {{q[0], q[3] / 2, q[4] / 2}, {q[3] / 2, q[1], q[5] / 2}, {q[4] / 2, q[5] / 2, q[2]}};
  double g[3];
  quadric_gradient(s, p, g);
  quadric_critical_points(3, A, g, quadric_value(s, p), [&](const double* z) {
    const double x[3] = {p[0] + z[0], p[1] + z[1], p[2] + z[2]};
    consider(x);
  });
  // The box's corners and edge vectors in world space.
  auto to_world = [&](const double* local, double* w, bool vector) {
    for (int r = 0; r < 3; ++r)
      w[r] = s.xf[4 * r] * local[0] + s.xf[4 * r + 1] * local[1] + s.xf[4 * r + 2] * local[2] + (vector ? 0 : s.xf[4 * r + 3]);
  };
  double edge[3][3];
  for (int a = 0; a < 3; ++a) {
    double local[3] = {0, 0, 0};
    local[a] = s.hi[a] - s.lo[a];
    to_world(local, edge[a], true);
  }
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      double local[3];
      std::copy(s.lo, s.lo + 3, local);
      local[axis] = side ? s.hi[axis] : s.lo[axis];
      double o[3];
      to_world(local, o, false);
      // Edges of this face along u (at v = lo, hi): each edge once over the six faces.
      for (int e = 0; e < 2; ++e) {
        double eo[3];
        for (int k = 0; k < 3; ++k) eo[k] = o[k] + (e ? edge[v][k] : 0);
        double roots[2];
        const int m = quadric_roots(s, eo, edge[u], roots);
        for (int r = 0; r < m; ++r)
          if (roots[r] >= -1e-9 && roots[r] <= 1 + 1e-9) {
            const double x[3] = {eo[0] + roots[r] * edge[u][0], eo[1] + roots[r] * edge[u][1], eo[2] + roots[r] * edge[u][2]};
            consider(x);
          }
      }
      // The face plane: an orthonormal frame e1, e2 from its edge vectors (degenerate box: skip).
      double e1[3], e2[3], nrm[3];
      const double l1 = std::sqrt(edge[u][0] * edge[u][0] + edge[u][1] * edge[u][1] + edge[u][2] * edge[u][2]);
      if (!(l1 > 0)) continue;
      for (int k = 0; k < 3; ++k) e1[k] = edge[u][k] / l1;
      const double dv = edge[v][0] * e1[0] + edge[v][1] * e1[1] + edge[v][2] * e1[2];
      for (int k = 0; k < 3; ++k) e2[k] = edge[v][k] - dv * e1[k];
      const double l2 = std::sqrt(e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]);
      if (!(l2 > 0)) continue;
      for (int k = 0; k < 3; ++k) e2[k] /= l2;
      nrm[0] = e1[1] * e2[2] - e1[2] * e2[1];
      nrm[1] = e1[2] * e2[0] - e1[0] * e2[2];
      nrm[2] = e1[0] * e2[1] - e1[1] * e2[0];
      const double h = (p[0] - o[0]) * nrm[0] + (p[1] - o[1]) * nrm[1] + (p[2] - o[2]) * nrm[2];
      if (h * h >= std::min(best, bound_d2)) continue;  // nothing on this face can be closer
      const double x0[3] = {p[0] - h * nrm[0], p[1] - h * nrm[1], p[2] - h * nrm[2]};
      const double* E[2] = {e1, e2};
      double A2[3][3] = {{0}}, b2[3] = {0, 0, 0}, gx[3];
      quadric_gradient(s, x0, gx);
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j)
          for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) A2[i][j] += E[i][r] * A[r][k] * E[j][k];
        for (int r = 0; r < 3; ++r) b2[i] += E[i][r] * gx[r];
      }
      quadric_critical_points(2, A2, b2, quadric_value(s, x0), [&](const double* w) {
        const double x[3] = {x0[0] + w[0] * e1[0] + w[1] * e2[0], x0[1] + w[0] * e1[1] + w[1] * e2[1],
                             x0[2] + w[0] * e1[2] + w[1] * e2[2]};
        consider(x);
      });
    }
  }
  return best;
}

}  // namespace

// ------------------------------------------------------------------ closest point

namespace {

struct ClosestQuery {
  const std::vector<std::unique_ptr<Shape>>* shapes;
  Index only_shape;  // < 0: any shape
  double p[3];
  double best_d2;
  double best[3];
  Index shape;
  Index face;
  unsigned prim;       // the closest triangle (meshes)
  double weights[3];   // barycentric weights of `best` on it: zeros off the closest feature
};

bool closest_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const unsigned inst = args->context->instStackSize > 0 ? args->context->instID[0] : RTC_INVALID_GEOMETRY_ID;
  const unsigned shape_id = inst != RTC_INVALID_GEOMETRY_ID ? inst : args->geomID;
  if (q->only_shape >= 0 && static_cast<Index>(shape_id) != q->only_shape) return false;
  const Shape& s = *(*q->shapes)[shape_id];
  double c[3], d2, w[3] = {0, 0, 0};
  if (s.kind == Kind::Mesh) {
    const std::uint32_t* t = s.corners.data() + 3 * static_cast<std::size_t>(args->primID);
    d2 = closest_on_triangle(q->p, &s.world[3 * t[0]], &s.world[3 * t[1]], &s.world[3 * t[2]], c, w);
  } else if (s.kind == Kind::Sphere) {
    const double v[3] = {q->p[0] - s.center[0], q->p[1] - s.center[1], q->p[2] - s.center[2]};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) c[k] = len > 0 ? s.center[k] + v[k] * (s.radius / len) : s.center[k] + (k == 0 ? s.radius : 0);
    const double e = len - s.radius;
    d2 = e * e;
  } else {
    d2 = closest_on_quadric(s, q->p, q->best_d2, c);
    if (!(d2 < q->best_d2)) return false;
  }
  if (d2 < q->best_d2) {
    q->best_d2 = d2;
    std::copy(c, c + 3, q->best);
    std::copy(w, w + 3, q->weights);
    q->shape = static_cast<Index>(shape_id);
    q->face = s.kind == Kind::Mesh ? s.face_of(args->primID) : 0;
    q->prim = args->primID;
    const double d = std::sqrt(d2);
    // The query (and its radius) is in instance space when the instance is a similarity.
    const float radius = static_cast<float>(args->context->instStackSize > 0 && args->similarityScale > 0
                                                ? d * args->similarityScale
                                                : d);
    // Shrink conservatively: float rounding must never cut off the true closest point.
    const float shrunk = radius * (1.0f + 1e-5f) + 1e-30f;
    if (shrunk < args->query->radius) {
      args->query->radius = shrunk;
      return true;
    }
  }
  return false;
}

// The closest point to p on shape `only_shape` (< 0: any), searching within `radius` (an upper
// bound on the distance prunes the BVH walk), then everywhere if nothing lies within it and
// `widen` (else shape = -1).
ClosestQuery find_closest(const RayScene::Impl& im, const double* p, double radius, Index only_shape,
                          bool widen = true) {
  ClosestQuery q;
  q.shapes = &im.shapes;
  q.only_shape = only_shape;
  std::copy(p, p + 3, q.p);
  q.best_d2 = kInf;
  q.best[0] = q.best[1] = q.best[2] = kNaN;
  q.shape = q.face = -1;
  q.prim = 0;
  if (im.shapes.empty() || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return q;
  for (double r : {radius, kInf}) {
    alignas(16) RTCPointQuery query;
    query.x = static_cast<float>(p[0]);
    query.y = static_cast<float>(p[1]);
    query.z = static_cast<float>(p[2]);
    query.time = 0;
    query.radius = std::isfinite(r) ? static_cast<float>(r) * (1.0f + 1e-5f) + 1e-30f : std::numeric_limits<float>::infinity();
    alignas(16) RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(im.flat ? im.flat : im.scene, &query, &context, closest_callback, &q);
    if (q.shape >= 0 || !std::isfinite(r) || !widen) break;
  }
  return q;
}

// Angle-weighted pseudonormals (Baerentzen & Aanaes 2005) of one mesh's triangles: the sign of
// dot(p - c, n) at the closest point c, with n the normal of the feature c lies on (face, edge:
// sum of its faces' normals, vertex: angle-weighted sum), is exact for a closed, consistently
// wound mesh. O(T log T) for the edge pairing.
struct Pseudonormals {
  std::vector<double> face;    // 3 per triangle, unit
  std::vector<double> edge;    // 9 per triangle: edge k joins corners k and k + 1
  std::vector<double> vertex;  // 3 per vertex
};

Pseudonormals pseudonormals(const Shape& s) {
  const std::size_t n_tri = s.corners.size() / 3;
  Pseudonormals pn;
  pn.face.assign(3 * n_tri, 0.0);
  pn.edge.assign(9 * n_tri, 0.0);
  pn.vertex.assign(3 * s.n_vertices, 0.0);
  auto at = [&](std::uint32_t v) { return &s.world[3 * static_cast<std::size_t>(v)]; };
  std::vector<std::array<std::uint32_t, 3>> edges(3 * n_tri);  // (low, high, triangle edge)
  for (std::size_t t = 0; t < n_tri; ++t) {
    const std::uint32_t* c = &s.corners[3 * t];
    const double *a = at(c[0]), *b = at(c[1]), *d = at(c[2]);
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0) for (double& x : n) x /= len;
    std::copy(n, n + 3, &pn.face[3 * t]);
    for (int k = 0; k < 3; ++k) {
      const double *p0 = at(c[k]), *p1 = at(c[(k + 1) % 3]), *p2 = at(c[(k + 2) % 3]);
      const double e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
      const double e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
      const double l1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
      const double l2 = std::sqrt(e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]);
      const double cosine = l1 > 0 && l2 > 0 ? (e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]) / (l1 * l2) : 1.0;
      const double angle = std::acos(std::clamp(cosine, -1.0, 1.0));
      for (int i = 0; i < 3; ++i) pn.vertex[3 * c[k] + i] += angle * n[i];
      edges[3 * t + k] = {std::min(c[k], c[(k + 1) % 3]), std::max(c[k], c[(k + 1) % 3]), std::uint32_t(3 * t + k)};
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t first = 0; first < edges.size();) {
    std::size_t last = first;
    double sum[3] = {0, 0, 0};
    for (; last < edges.size() && edges[last][0] == edges[first][0] && edges[last][1] == edges[first][1]; ++last)
      for (int i = 0; i < 3; ++i) sum[i] += pn.face[3 * (edges[last][2] / 3) + i];
    for (std::size_t e = first; e < last; ++e) std::copy(sum, sum + 3, &pn.edge[3 * edges[e][2]]);
    first = last;
  }
  return pn;
}

// The pseudonormal of the feature a closest point lies on (weights: its barycentric weights).
const double* feature_normal(const Pseudonormals& pn, const Shape& s, unsigned tri, const double* weights) {
  int zeros = 0, zero = 0, one = 0;
  for (int k = 0; k < 3; ++k) {
    if (weights[k] == 0) ++zeros, zero = k;
    if (weights[k] == 1) one = k;
  }
  if (zeros >= 2) return &pn.vertex[3 * static_cast<std::size_t>(s.corners[3 * std::size_t(tri) + one])];
  if (zeros == 1) return &pn.edge[3 * (3 * std::size_t(tri) + (zero + 1) % 3)];
  return &pn.face[3 * std::size_t(tri)];
}

// The signed distance at p of its closest point q on mesh s: negative where p lies behind the
// pseudonormal of q's feature.
double signed_from_closest(const Pseudonormals& pn, const Shape& s, const ClosestQuery& q) {
  const double d = std::sqrt(q.best_d2);
  const double* n = feature_normal(pn, s, q.prim, q.weights);
  const double side = (q.p[0] - q.best[0]) * n[0] + (q.p[1] - q.best[1]) * n[1] + (q.p[2] - q.best[2]) * n[2];
  return side < 0 ? -d : d;
}

constexpr unsigned kNoTriangle = std::numeric_limits<unsigned>::max();

// p's distance to triangle `tri` of mesh s (+inf for kNoTriangle): an upper bound on its
// distance to the mesh. Queries of neighbouring points pass the previous point's closest
// triangle, whose bound is tight (its excess is second order in the spacing), so the BVH walk
// visits only the triangles near the answer.
double distance_to_triangle(const Shape& s, unsigned tri, const double* p) {
  if (tri == kNoTriangle) return kInf;
  const std::uint32_t* t = &s.corners[3 * std::size_t(tri)];
  double c[3];
  return std::sqrt(closest_on_triangle(p, &s.world[3 * t[0]], &s.world[3 * t[1]], &s.world[3 * t[2]], c));
}

const Shape& mesh_shape(const RayScene::Impl& im, Index shape, const char* operation) {
  if (shape < 0 || static_cast<std::size_t>(shape) >= im.shapes.size() || im.shapes[shape]->kind != Kind::Mesh)
    throw InvalidInput(std::string(operation) + ": shape " + std::to_string(shape) + " is not a mesh of this scene");
  return *im.shapes[shape];
}

}  // namespace

void RayScene::closest_point(const double* points, std::size_t n, const ClosestPoints& out) const {
  const Impl& im = *impl_;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const ClosestQuery q = find_closest(im, points + 3 * i, kInf, -1);
      if (out.point) std::copy(q.best, q.best + 3, out.point + 3 * i);
      if (out.shape) out.shape[i] = q.shape;
      if (out.face) out.face[i] = q.face;
      if (out.distance) out.distance[i] = std::sqrt(q.best_d2);
    }
  });
}

void RayScene::signed_distance(const double* points, std::size_t n, Index shape, double max_distance,
                               double* out) const {
  const Impl& im = *impl_;
  const Shape& s = mesh_shape(im, shape, "signed_distance");
  const Pseudonormals pn = pseudonormals(s);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    unsigned previous = kNoTriangle;
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const double bound = std::min(max_distance, distance_to_triangle(s, previous, points + 3 * i));
      const ClosestQuery q = find_closest(im, points + 3 * i, bound, shape, false);
      previous = q.shape >= 0 ? q.prim : previous;
      out[i] = q.shape >= 0 && std::sqrt(q.best_d2) <= max_distance ? signed_from_closest(pn, s, q) : kNaN;
    }
  });
}

void RayScene::signed_distance_lattice(const double* origin, double spacing, const std::int64_t* dims, Index shape,
                                       float* out) const {
  const Impl& im = *impl_;
  const Shape& s = mesh_shape(im, shape, "signed_distance_lattice");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw InvalidInput("signed_distance_lattice: spacing must be a positive number, got " + std::to_string(spacing));
  for (int k = 0; k < 3; ++k)
    if (dims[k] < 0) throw InvalidInput("signed_distance_lattice: negative dimension " + std::to_string(dims[k]));
  const Pseudonormals pn = pseudonormals(s);
  const std::int64_t rows = dims[0] * dims[1];
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, rows, 16), [&](const tbb::blocked_range<std::int64_t>& r) {
    for (std::int64_t row = r.begin(); row < r.end(); ++row) {
      const std::int64_t i = row / dims[1], j = row % dims[1];
      float* line = out + row * dims[2];
      unsigned previous = kNoTriangle;
      for (std::int64_t k = 0; k < dims[2]; ++k) {
        const double p[3] = {origin[0] + spacing * double(i), origin[1] + spacing * double(j),
                             origin[2] + spacing * double(k)};
        const ClosestQuery q = find_closest(im, p, distance_to_triangle(s, previous, p), shape);
        previous = q.shape >= 0 ? q.prim : previous;
        line[k] = static_cast<float>(signed_from_closest(pn, s, q));
      }
    }
  });
}

}  // namespace shapekit
