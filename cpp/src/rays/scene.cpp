// Ray queries on Embree 3 (see rays.hpp): the device, ray batches, and building the scene. One
// process-wide RTCDevice; a top-level scene holds one geometry per shape at geometry id = shape
// id: a triangle geometry for an untransformed mesh, an instance of a one-geometry child scene
// for a transformed one, a user geometry for each analytic quadric. First hits and occlusion
// traverse that scene; all_hits and contains a second one holding the same geometries with the
// context-filter flag (which slows plain traversal); closest points a flat world-space copy
// when there are instances. The queries live in the other files of this folder (see scene.hpp).
#include "shapekit/rays.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>
#include <string>

#include "io/detail.hpp"
#include "rays/scene.hpp"
#include "shapekit/error.hpp"

namespace shapekit {

using namespace rays::detail;

namespace {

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

}  // namespace

namespace rays::detail {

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

void check_coordinate_limit(const double* xyz, std::size_t n_values, const char* what, bool vertices) {
  for (std::size_t k = 0; k < n_values; ++k)
    if (std::abs(xyz[k]) > kCoordinateLimit)
      throw InvalidInput(
          std::string(what) + " has coordinate " + io::detail::format_double(xyz[k]) +
          (vertices ? " at vertex " + std::to_string(k / 3) : std::string()) +
          ", beyond +-1e18, the largest a RayScene traces (Embree works in float); scale the scene down");
}

void throw_invalid_rays(const RayBatch& rays) {
  validate_rays(rays);
  throw InvalidInput("invalid ray in the batch");
}

}  // namespace rays::detail

// ------------------------------------------------------------------ batches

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

// ------------------------------------------------------------------ the Embree frame

namespace {

// The middle of lo..hi and the exponent e with the largest half-extent in [2^(e-1), 2^e) (0 for
// an empty or single-point box).
void box_frame(const double* lo, const double* hi, double* mid, int& exponent) {
  double half = 0;
  for (int k = 0; k < 3; ++k) {
    mid[k] = lo[k] + 0.5 * (hi[k] - lo[k]);
    half = std::max(half, 0.5 * (hi[k] - lo[k]));
  }
  exponent = 0;
  if (half > 0) std::frexp(half, &exponent);
}

}  // namespace

bool RayScene::Impl::place_frame() {
  double mid[3] = {0, 0, 0};
  int exponent = 0;
  if (!box_empty) box_frame(box_lo, box_hi, mid, exponent);
  const double u = std::ldexp(1.0, -exponent);
  if (frame_set && std::abs(exponent - unit_exponent) <= 2) {
    // Keep the frame while the box stays well inside it: no rewrite when a mesh moves a little.
    bool inside = true;
    for (int k = 0; k < 3; ++k) inside &= std::abs(mid[k] - centre[k]) * u <= 0.5;
    if (inside) return false;
  }
  std::copy(mid, mid + 3, centre);
  unit_exponent = exponent;
  unit = u;
  per_unit = std::ldexp(1.0, exponent);
  frame_set = true;
  return true;
}

void RayScene::Impl::write_buffer(Shape& s) {
  auto* buffer = static_cast<float*>(rtcGetGeometryBufferData(s.triangles, RTC_BUFFER_TYPE_VERTEX, 0));
  if (s.transformed) {
    double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    for (std::size_t v = 0; v < s.n_vertices; ++v)
      for (int k = 0; k < 3; ++k)
        lo[k] = std::min(lo[k], s.object[3 * v + k]), hi[k] = std::max(hi[k], s.object[3 * v + k]);
    int exponent = 0;
    if (s.n_vertices > 0) box_frame(lo, hi, s.object_centre, exponent);
    s.object_unit = std::ldexp(1.0, -exponent);
    for (std::size_t k = 0; k < 3 * s.n_vertices; ++k)
      buffer[k] = static_cast<float>((s.object[k] - s.object_centre[k % 3]) * s.object_unit);
  } else {
    for (std::size_t k = 0; k < 3 * s.n_vertices; ++k) buffer[k] = to_embree(s.world[k], static_cast<int>(k % 3));
  }
  rtcUpdateGeometryBuffer(s.triangles, RTC_BUFFER_TYPE_VERTEX, 0);
}

void RayScene::Impl::place_instance(Shape& s) const {
  // world x = A x_o + b with x_o = object_centre + z / object_unit, handed to Embree as
  // (x - centre) * unit: z -> (unit / object_unit) A z + unit (A object_centre + b - centre).
  float m[12];  // RTC_FORMAT_FLOAT3X4_ROW_MAJOR
  for (int r = 0; r < 3; ++r) {
    double shift = s.xf[4 * r + 3] - centre[r];
    for (int c = 0; c < 3; ++c) {
      shift += s.xf[4 * r + c] * s.object_centre[c];
      m[4 * r + c] = static_cast<float>(s.xf[4 * r + c] * (unit / s.object_unit));
    }
    m[4 * r + 3] = static_cast<float>(shift * unit);
  }
  rtcSetGeometryTransform(s.geometry, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, m);
}

namespace {
// The quadric f(x) = [x 1] Q [x 1]^T as the symmetric 4x4 Q (row-major) and back to A..J.
void quadric_matrix(const double* c, double* Q) {
  const double m[16] = {c[0],     c[3] / 2, c[4] / 2, c[6] / 2, c[3] / 2, c[1],     c[5] / 2, c[7] / 2,
                        c[4] / 2, c[5] / 2, c[2],     c[8] / 2, c[6] / 2, c[7] / 2, c[8] / 2, c[9]};
  std::copy(m, m + 16, Q);
}
void quadric_coefficients(const double* Q, double* c) {
  const double out[10] = {Q[0], Q[5], Q[10], 2 * Q[1], 2 * Q[2], 2 * Q[6], 2 * Q[3], 2 * Q[7], 2 * Q[11], Q[15]};
  std::copy(out, out + 10, c);
}
// The coefficients of the quadric c after the affine change of variables x -> M x (M: 4x4
// row-major, last row 0 0 0 1): M^T Q M, exact algebra.
void substitute_quadric(const double* c, const double* M, double* out) {
  double Q[16], MQ[16] = {0}, W[16] = {0};
  quadric_matrix(c, Q);
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col)
      for (int k = 0; k < 4; ++k) MQ[4 * r + col] += M[4 * k + r] * Q[4 * k + col];
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col)
      for (int k = 0; k < 4; ++k) W[4 * r + col] += MQ[4 * r + k] * M[4 * k + col];
  quadric_coefficients(W, out);
}
}  // namespace

void RayScene::Impl::place_quadric(Shape& s) const {
  for (int k = 0; k < 3; ++k) {
    s.ebounds_lo[k] = (s.bounds_lo[k] - centre[k]) * unit;
    s.ebounds_hi[k] = (s.bounds_hi[k] - centre[k]) * unit;
  }
  if (s.kind == Kind::Sphere) {
    double c[3], c2 = 0;
    for (int k = 0; k < 3; ++k) c[k] = (s.center[k] - centre[k]) * unit, c2 += c[k] * c[k];
    const double r = s.radius * unit;
    const double q[10] = {1, 1, 1, 0, 0, 0, -2 * c[0], -2 * c[1], -2 * c[2], c2 - r * r};
    std::copy(q, q + 10, s.eq);
    return;
  }
  // An Embree-frame point y is the quadric-frame point M y: M = [N / unit | N (centre - b)] for
  // the placement x = A u + b, N = A^-1 (N = I, b = 0 unplaced); its coefficients M^T Q M.
  double M[16] = {0};
  M[15] = 1;
  for (int r = 0; r < 3; ++r) {
    double shift = 0;
    for (int c = 0; c < 3; ++c) {
      const double n = s.box_in_local_frame ? s.world_to_local[4 * r + c] : (r == c ? 1.0 : 0.0);
      const double b = s.box_in_local_frame ? s.xf[4 * c + 3] : 0.0;
      M[4 * r + c] = n / unit;
      shift += n * (centre[c] - b);
    }
    M[4 * r + 3] = shift;
  }
  std::copy(M, M + 12, s.embree_to_local);
  substitute_quadric(s.own_q, M, s.eq);
  double largest = 0;
  for (double x : s.eq) largest = std::max(largest, std::abs(x));
  if (largest > 0)
    for (double& x : s.eq) x /= largest;
  for (int k = 0; k < 3; ++k) {
    s.elo[k] = (s.lo[k] - centre[k]) * unit;
    s.ehi[k] = (s.hi[k] - centre[k]) * unit;
  }
}

void RayScene::Impl::commit_alone() {
  if (!dirty) return;
  compute_box();
  const bool moved = place_frame();
  for (auto& s : shapes) {
    if (s->kind != Kind::Mesh) {
      if (moved || s->dirty) {
        place_quadric(*s);
        rtcCommitGeometry(s->geometry);
      }
      s->dirty = false;
      continue;
    }
    // An instanced mesh's buffer is in its own frame: a moved scene frame only moves the instance.
    const bool rewrite = s->dirty || (moved && !s->transformed);
    if (rewrite) {
      write_buffer(*s);
      rtcCommitGeometry(s->triangles);
      if (s->child) rtcCommitScene(s->child);
    }
    if (s->transformed && (rewrite || moved)) {
      place_instance(*s);
      rtcCommitGeometry(s->geometry);
    }
    s->dirty = false;
  }
  rtcCommitScene(scene);
  check_device("building the BVH");
  dirty = false;
  collect_dirty = true;
  flat_dirty = true;
  if (has_instances) build_flat();
}

// ------------------------------------------------------------------ the scene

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

std::size_t RayScene::n_shapes() const {
  std::shared_lock<std::shared_mutex> shared(impl_->access);
  return impl_->shapes.size();
}
bool RayScene::is_mesh(Index shape) const {
  std::shared_lock<std::shared_mutex> shared(impl_->access);
  return impl_->is_mesh(shape);
}

Index RayScene::add_mesh(const double* points, std::size_t n_vertices, FaceListView faces, const double* transform) {
  validate_faces(faces, n_vertices);
  validate_points(points, n_vertices);
  std::unique_lock<std::shared_mutex> alone(impl_->access);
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
  std::vector<double> world = Impl::world_positions(*s, points);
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
  rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                          std::max<std::size_t>(n_vertices, 1));
  auto* idx = static_cast<std::uint32_t*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), n_tris));
  std::copy(s->corners.begin(), s->corners.end(), idx);
  rtcSetGeometryBuildQuality(g, impl_->build_quality());
  s->triangles = g;
  Impl::set_vertices(*s, points, std::move(world));  // written to Embree at the commit
  const unsigned id = static_cast<unsigned>(impl_->shapes.size());
  if (s->transformed) {
    s->child = impl_->new_scene(true);
    rtcAttachGeometryByID(s->child, g, 0);
    RTCGeometry inst = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, s->child);
    s->geometry = inst;
    impl_->has_instances = true;
  } else {
    s->geometry = g;
  }
  rtcAttachGeometryByID(impl_->scene, s->geometry, id);
  rtcAttachGeometryByID(impl_->collect, s->geometry, id);
  check_device("adding a mesh");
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
  if (!(radius > 0) || !std::isfinite(radius))
    throw InvalidInput("the sphere radius must be positive and finite, got " + std::to_string(radius));
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(center[k])) throw InvalidInput("the sphere centre has a non-finite coordinate");
  std::unique_lock<std::shared_mutex> alone(impl_->access);
  auto s = std::make_unique<Shape>();
  s->kind = Kind::Sphere;
  const double c[3] = {center[0], center[1], center[2]};
  // x^2 + y^2 + z^2 - 2 c.p + |c|^2 - r^2
  const double q[10] = {1, 1,         1,         0,         0,
                        0, -2 * c[0], -2 * c[1], -2 * c[2], c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - radius * radius};
  std::copy(q, q + 10, s->q);
  std::copy(q, q + 10, s->own_q);
  for (int k = 0; k < 3; ++k) {
    s->center[k] = c[k];
    s->lo[k] = s->bounds_lo[k] = c[k] - radius;
    s->hi[k] = s->bounds_hi[k] = c[k] + radius;
  }
  s->radius = radius;
  check_coordinate_limit(s->bounds_lo, 3, "the sphere");
  check_coordinate_limit(s->bounds_hi, 3, "the sphere");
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
// Inverse of an affine 4x4 (row-major, last row 0 0 0 1) as 3 rows of 4; false if singular.
bool affine_inverse(const double* m, double* out) {
  const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  const double scale = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(d) + std::abs(e) + std::abs(f) + std::abs(g) +
                       std::abs(h) + std::abs(i);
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
    if (!std::isfinite(coefficients[k]))
      throw InvalidInput("quadric coefficient " + std::to_string(k) + " is not finite");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(lo[k]) || !std::isfinite(hi[k]) || !(lo[k] <= hi[k]))
      throw InvalidInput("the quadric's bounding box must be finite with lo <= hi (axis " + std::to_string(k) + ")");
  std::unique_lock<std::shared_mutex> alone(impl_->access);
  auto s = std::make_unique<Shape>();
  s->kind = Kind::Quadric;
  std::copy(lo, lo + 3, s->lo);
  std::copy(hi, hi + 3, s->hi);
  std::copy(coefficients, coefficients + 10, s->own_q);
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
    double N[16] = {0};
    std::copy(s->world_to_local, s->world_to_local + 12, N);
    N[15] = 1;
    substitute_quadric(coefficients, N, s->q);
    for (int k = 0; k < 3; ++k) {
      s->bounds_lo[k] = kInf;
      s->bounds_hi[k] = -kInf;
    }
    for (int corner = 0; corner < 8; ++corner) {
      const double p[3] = {corner & 1 ? hi[0] : lo[0], corner & 2 ? hi[1] : lo[1], corner & 4 ? hi[2] : lo[2]};
      for (int r = 0; r < 3; ++r) {
        const double w =
            transform[4 * r] * p[0] + transform[4 * r + 1] * p[1] + transform[4 * r + 2] * p[2] + transform[4 * r + 3];
        s->bounds_lo[r] = std::min(s->bounds_lo[r], w);
        s->bounds_hi[r] = std::max(s->bounds_hi[r], w);
      }
    }
  }
  check_coordinate_limit(s->bounds_lo, 3, "the quadric's box");
  check_coordinate_limit(s->bounds_hi, 3, "the quadric's box");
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
  std::unique_lock<std::shared_mutex> alone(impl_->access);
  if (!impl_->is_mesh(shape)) throw InvalidInput("shape " + std::to_string(shape) + " is not a mesh of this scene");
  Shape& s = *impl_->shapes[shape];
  if (n_vertices != s.n_vertices)
    throw InvalidInput("mesh " + std::to_string(shape) + " has " + std::to_string(s.n_vertices) + " vertices, got " +
                       std::to_string(n_vertices));
  validate_points(points, n_vertices);
  Impl::set_vertices(s, points, Impl::world_positions(s, points));
  // From now on this geometry is refit in place instead of rebuilt.
  rtcSetGeometryBuildQuality(s.triangles, RTC_BUILD_QUALITY_REFIT);
  impl_->dirty = true;
}

void RayScene::commit() {
  std::unique_lock<std::shared_mutex> alone(impl_->access);
  impl_->commit_alone();
}

}  // namespace shapekit
