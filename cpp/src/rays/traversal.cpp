// First hits, occlusion and all hits of ray batches on a RayScene (see rays.hpp). Batches are
// split into blocks of 256 rays across TBB's workers; each ray is first mapped to one Embree
// can trace (map_ray), and hits are mapped back to the caller's ray.
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "rays/scene.hpp"

namespace shapekit {

using namespace rays::detail;

namespace {

// A callable with the overloads of all the lambdas it is made of.
template <class... F>
struct overload : F... {
  using F::operator()...;
};
template <class... F>
overload(F...) -> overload<F...>;

constexpr std::size_t kBlock = 256;

// Each ray is handed to Embree as an equivalent ray in the scene's Embree frame (Impl::centre,
// Impl::unit: the scene's box within [-1, 1]^3): its direction scaled by a power of two (exact)
// when its largest component is outside [2^-20, 2^20] (Embree's float arithmetic flushes the
// squares of components below about 1e-19 and asserts they stay within FLT_LARGE), and an origin
// farther than kFarOrigin frame units from the centre moved along the ray, in double, to where
// it enters the scene's (padded) box, so that its float32 rounding is relative to the scene's
// size and not to its distance. EmbreeRay maps Embree's hit distance back to the caller's ray.
constexpr double kFarOrigin = 4;
// The padding of the scene's box (frame units) that moved origins stay outside of.
constexpr double kBoxPad = 1e-6;

struct EmbreeRay {
  enum Status { Ok, Miss, Invalid };
  Status status = Ok;
  float o[3] = {0, 0, 0}, d[3] = {0, 0, 1};
  float tn = 1, tf = 0;                                    // inactive (tfar < tnear: Embree skips it) unless Ok
  double origin[3] = {0, 0, 0}, direction[3] = {0, 0, 1};  // the (moved, scaled) ray in world space, double
  double shift = 0;                                        // Embree's t = 0 is the caller's t = shift * scale
  double scale = 1;
  double per_unit = 1;  // world t along `direction` per Embree t (1 / Impl::unit)

  double caller_t(double t) const { return (t * per_unit + shift) * scale; }
  void world_ray(double* o, double* d) const {
    for (int k = 0; k < 3; ++k) o[k] = origin[k], d[k] = direction[k];
  }
  void point_at(double t, double* out) const {
    for (int k = 0; k < 3; ++k) out[k] = origin[k] + (t * per_unit) * direction[k];
  }
};

// By value (one maxsd): std::max's references went through memory, a store-forwarding stall
// on every ray, and std::fmax is a libm call.
inline double larger(double a, double b) { return a > b ? a : b; }

// Whether direction d is nonzero, finite and in the range map_ray does not scale (largest
// component in [2^-21, 2^20)).
template <class Real>
bool plain_direction(const Real* d) {
  const Real a = std::fabs(d[0]), b = std::fabs(d[1]), c = std::fabs(d[2]);
  const Real largest = a > b ? (a > c ? a : c) : (b > c ? b : c);
  // (A NaN passes the comparisons over: the sum catches it, and infinities.)
  return largest >= Real(0x1p-21) && largest < Real(0x1p20) && std::isfinite(d[0] + d[1] + d[2]);
}

// The largest coordinate difference between world point o and the scene's centre.
double centre_offset(const RayScene::Impl& im, const double* o) {
  return larger(std::fabs(o[0] - im.centre[0]), larger(std::fabs(o[1] - im.centre[1]), std::fabs(o[2] - im.centre[2])));
}

// Whether every ray of the batch may take the common path, at a fraction of map_ray's general
// cost: float32 rays with tnear 0 and one tfar >= 0, a scene that is not empty.
bool common_batch(const RayScene::Impl& im, const RayBatch& rays) {
  return rays.origins_f && rays.directions_f && !rays.tnear && !rays.tfar && rays.tnear_value == 0 &&
         rays.tfar_value >= 0 && !im.box_empty;
}

// Embree's tfar for every ray of a common batch.
float common_tfar(const RayScene::Impl& im, const RayBatch& rays) {
  const double far = rays.tfar_value * im.unit;
  return far >= static_cast<double>(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                                       : static_cast<float>(far);
}

// Ray i of a common batch on the common path: its origin in the Embree frame (o), or false
// when that origin lies beyond kFarOrigin or the direction is not plain (map_ray's general
// path then maps it).
bool common_origin(const RayScene::Impl& im, const RayBatch& rays, std::size_t i, float* o) {
  const float *of = rays.origins_f + 3 * i, *df = rays.directions_f + 3 * i;
  if (!plain_direction(df)) return false;
  double frame[3];
  for (int k = 0; k < 3; ++k) frame[k] = im.to_frame(of[k], k);
  // (A NaN or infinite origin fails this too.)
  if (!(larger(std::fabs(frame[0]), larger(std::fabs(frame[1]), std::fabs(frame[2]))) <= kFarOrigin)) return false;
  for (int k = 0; k < 3; ++k) o[k] = static_cast<float>(frame[k]);
  return true;
}

// A ray on the common path as its hits map back: neither moved nor scaled, so Embree's t is
// the caller's times per_unit and the ray in world space is the caller's own. (What an
// EmbreeRay of the same ray gives, without the record.)
struct CommonRay {
  const RayBatch& rays;
  std::size_t i;
  double per_unit;
  static constexpr EmbreeRay::Status status = EmbreeRay::Ok;

  double caller_t(double t) const { return t * per_unit; }
  void world_ray(double* o, double* d) const {
    rays.origin(i, o);
    rays.direction(i, d);
  }
  void point_at(double t, double* out) const {
    double o[3], d[3];
    world_ray(o, d);
    for (int k = 0; k < 3; ++k) out[k] = o[k] + (t * per_unit) * d[k];
  }
};

// Sets every field of e to ray i on the common path, or returns false, e untouched.
bool map_common_ray(const RayScene::Impl& im, const RayBatch& rays, std::size_t i, EmbreeRay& e) {
  if (!common_batch(im, rays) || !common_origin(im, rays, i, e.o)) return false;
  e.status = EmbreeRay::Ok;
  const float *of = rays.origins_f + 3 * i, *df = rays.directions_f + 3 * i;
  for (int k = 0; k < 3; ++k) e.origin[k] = of[k], e.direction[k] = df[k], e.d[k] = df[k];
  e.tn = 0;
  e.tf = common_tfar(im, rays);
  e.shift = 0, e.scale = 1, e.per_unit = im.per_unit;
  return true;
}

// Sets e (every field) to ray i of the batch as Embree should trace it, without the common
// path's shortcut (for rays that already failed it). A ray validate_rays would reject comes out
// Invalid and flags `invalid` (the caller throws), one that cannot reach the scene's box comes
// out as Miss; both inactive.
void map_general_ray(const RayScene::Impl& im, const RayBatch& rays, std::size_t i, std::atomic<bool>& invalid,
                     EmbreeRay& e) {
  e = EmbreeRay{};
  double o[3], d[3];
  rays.origin(i, o);
  rays.direction(i, d);
  double near = rays.near(i), far = rays.far(i);
  const bool ok = std::isfinite(o[0]) && std::isfinite(o[1]) && std::isfinite(o[2]) && std::isfinite(d[0]) &&
                  std::isfinite(d[1]) && std::isfinite(d[2]) && (d[0] != 0 || d[1] != 0 || d[2] != 0) && near >= 0 &&
                  !std::isinf(near) && far >= near;
  if (!ok) {
    e.status = EmbreeRay::Invalid;
    invalid = true;
    return;
  }
  if (im.box_empty) {
    e.status = EmbreeRay::Miss;
    return;
  }
  const double largest = larger(std::fabs(d[0]), larger(std::fabs(d[1]), std::fabs(d[2])));
  if (!(largest >= 0x1p-21 && largest < 0x1p20)) {  // frexp's exponent outside [-20, 20]
    int exponent;
    std::frexp(largest, &exponent);
    e.scale = std::ldexp(1.0, -exponent);
    for (double& x : d) x *= e.scale;
    near /= e.scale;
    far /= e.scale;
  }
  const double u = im.unit;
  if (!(centre_offset(im, o) * u <= kFarOrigin)) {
    // Clip to the scene's box, padded so that the moved origin stays outside the geometry.
    const double pad = kBoxPad / u;
    double enter = near, leave = far, face = 0;
    int axis = -1;  // the box face the ray enters through (-1: it starts at tnear)
    for (int k = 0; k < 3 && enter <= leave; ++k) {
      const double lo = im.box_lo[k] - pad, hi = im.box_hi[k] + pad;
      if (d[k] == 0) {
        if (o[k] < lo || o[k] > hi) enter = kInf;
        continue;
      }
      const double t_lo = (lo - o[k]) / d[k], t_hi = (hi - o[k]) / d[k];
      const double t0 = std::min(t_lo, t_hi), t1 = std::max(t_lo, t_hi);
      if (t0 > enter) enter = t0, axis = k, face = d[k] > 0 ? lo : hi;
      leave = std::min(leave, t1);
    }
    if (!(enter <= leave)) {
      e.status = EmbreeRay::Miss;
      return;
    }
    // The moved origin on the entry face exactly, the other coordinates from the slopes: o + t d
    // would cancel (1e19 - t with t rounded to 2048 lands anywhere within the box).
    if (axis >= 0) {
      const double run = face - o[axis];
      for (int k = 0; k < 3; ++k) o[k] = k == axis ? face : o[k] + run * (d[k] / d[axis]);
    } else {
      for (int k = 0; k < 3; ++k) o[k] = std::fma(enter, d[k], o[k]);
    }
    e.shift = enter;
    near = 0;
    far -= enter;
  }
  e.per_unit = im.per_unit;
  near *= u;
  far *= u;
  if (!(near <= static_cast<double>(std::numeric_limits<float>::max()))) {
    e.status = EmbreeRay::Miss;  // starts beyond every scene coordinate
    return;
  }
  for (int k = 0; k < 3; ++k) {
    e.origin[k] = o[k];
    e.direction[k] = d[k];
    e.o[k] = im.to_embree(o[k], k);
    e.d[k] = static_cast<float>(d[k]);
  }
  // Within kFarOrigin of the centre, or moved onto the box: a frame origin farther out is the
  // rounding of a ray that passes a scene far smaller than its own origin's precision (a 1e-28
  // mesh seen from 10 away). Embree would assert on it; no hit can be resolved there.
  for (int k = 0; k < 3; ++k)
    if (!(std::fabs(e.o[k]) <= 2 * kFarOrigin)) {
      e.status = EmbreeRay::Miss;
      e.o[0] = e.o[1] = e.o[2] = 0;
      return;
    }
  e.tn = static_cast<float>(near);
  e.tf = far >= static_cast<double>(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity()
                                                                       : static_cast<float>(far);
}

// map_general_ray's ray, the common path tried first.
void map_ray(const RayScene::Impl& im, const RayBatch& rays, std::size_t i, std::atomic<bool>& invalid, EmbreeRay& e) {
  if (!map_common_ray(im, rays, i, e)) map_general_ray(im, rays, i, invalid, e);
}

// map_ray's ray i, by value.
EmbreeRay embree_ray(const RayScene::Impl& im, const RayBatch& rays, std::size_t i, std::atomic<bool>& invalid) {
  EmbreeRay e;
  map_ray(im, rays, i, invalid, e);
  return e;
}

// A block of camera rays: one origin (the eye: rays `begin` and `end` - 1 start there), one
// tnear and tfar, directions in the plain range (nonzero, finite, none that embree_ray would
// scale). The eye is checked and mapped once, and map() gives each such ray as embree_ray would
// map it at a few operations a ray; any other ray goes to embree_ray. An eye within kFarOrigin
// of the centre is handed to Embree as it is. A farther one (with tnear 0 and tfar inf) moves
// each ray's origin to where it crosses the plane of the padded box's face that the eye is
// farthest beyond: a ray must cross that plane before it can reach the box, and (the eye being
// more than kFarOrigin - 1 frame units beyond it, and no farther beyond any other face) one that
// reaches the box crosses it within the box's size of the box, so a crossing outside
// 2 kFarOrigin is a miss, as in embree_ray. The moved origin is the one embree_ray puts on that
// face, without its slab test per ray.
struct SharedOrigin {
  bool shared = false;

  SharedOrigin(const RayScene::Impl& im, const RayBatch& rays, std::size_t begin, std::size_t end,
               std::atomic<bool>& invalid) {
    if (rays.tnear || rays.tfar) return;
    rays.origin(begin, eye_);
    for (int k = 0; k < 3; ++k) eye_f_[k] = static_cast<float>(eye_[k]);
    double d[3], last[3];
    rays.direction(begin, d);
    rays.origin(end - 1, last);  // (scattered rays: not worth preparing lanes for)
    if (!plain_direction(d) || last[0] != eye_[0] || last[1] != eye_[1] || last[2] != eye_[2]) return;
    ray_ = embree_ray(im, rays, begin, invalid);
    if (ray_.status == EmbreeRay::Ok && ray_.shift == 0 && ray_.scale == 1) {
      shared = true;
      return;
    }
    if (ray_.status == EmbreeRay::Invalid || im.box_empty || !(centre_offset(im, eye_) * im.unit > kFarOrigin) ||
        rays.tnear_value != 0 || !(rays.tfar_value == kInf))
      return;
    const double pad = kBoxPad / im.unit;
    double widest = -kInf;
    for (int k = 0; k < 3; ++k) {
      lo_[k] = im.box_lo[k] - pad;
      hi_[k] = im.box_hi[k] + pad;
      const double below = lo_[k] - eye_[k], above = eye_[k] - hi_[k];
      if (larger(below, above) > widest) {
        widest = larger(below, above);
        axis_ = k;
        face_ = above > below ? hi_[k] : lo_[k];
      }
    }
    run_ = face_ - eye_[axis_];
    centre_ = im.centre;
    unit_ = im.unit;
    ray_.status = EmbreeRay::Ok;  // (ray `begin` itself may miss)
    ray_.scale = 1;
    ray_.per_unit = im.per_unit;
    ray_.tn = 0;
    ray_.tf = std::numeric_limits<float>::infinity();
    shared = far_ = true;
  }

  // Sets `lanes` to ray `begin` as embree_ray maps it: map() then writes only what differs.
  void prepare(EmbreeRay* lanes, std::size_t n) const { std::fill(lanes, lanes + n, ray_); }

  bool far() const { return far_; }
  double per_unit() const { return ray_.per_unit; }

  // Turns lane e (from prepare) into ray i of the block as map_ray maps it; false (e left for
  // map_ray, and for prepare before its next use) when ray i is not from the eye or its
  // direction is not plain.
  bool map(const RayBatch& rays, std::size_t i, EmbreeRay& e) const {
    if (!from_eye(rays, i, e.direction)) return false;
    for (int k = 0; k < 3; ++k) e.d[k] = static_cast<float>(e.direction[k]);
    if (!far_) return true;
    const bool traced = place(e.direction, e.origin, e.o, e.shift);
    e.status = traced ? EmbreeRay::Ok : EmbreeRay::Miss;
    e.tn = traced ? ray_.tn : 1.0f;
    e.tf = traced ? ray_.tf : 0.0f;
    return true;
  }

  // Writes rays b .. b + m - 1 of the block into lanes 0 .. m - 1 of packet p (origin,
  // direction, tnear, tfar; the lanes after them inactive) and their shifts and status, as
  // map() maps them, straight into the packet's arrays; `active` tells whether any lane is for
  // Embree. False when one of the rays is not from the eye or its direction is not plain (the
  // lanes are then to be written again, by map_ray).
  bool map_packet(const RayBatch& rays, std::size_t b, std::size_t m, RTCRay16& p, double* shift,
                  EmbreeRay::Status* status, bool& active) const {
    active = false;
    if (!far_ && rays.origins_f && rays.directions_f) {
      // A near eye and float32 rays: every lane is the eye's ray with the caller's direction,
      // copied as it is (no double a lane).
      static constexpr float kInactive[3] = {0, 0, 1};
      for (std::size_t k = 0; k < 16; ++k) {
        const bool traced = k < m;
        const float* d = traced ? rays.directions_f + 3 * (b + k) : kInactive;
        if (traced) {
          const float* o = rays.origins_f + 3 * (b + k);
          if (o[0] != eye_f_[0] || o[1] != eye_f_[1] || o[2] != eye_f_[2] || !plain_direction(d)) return false;
        }
        p.org_x[k] = ray_.o[0], p.org_y[k] = ray_.o[1], p.org_z[k] = ray_.o[2];
        p.dir_x[k] = d[0], p.dir_y[k] = d[1], p.dir_z[k] = d[2];
        p.tnear[k] = traced ? ray_.tn : 1.0f;
        p.tfar[k] = traced ? ray_.tf : 0.0f;
        shift[k] = 0;
        status[k] = EmbreeRay::Ok;
      }
      active = m > 0;
      return true;
    }
    for (std::size_t k = 0; k < 16; ++k) {
      double d[3] = {0, 0, 1}, origin[3];
      float o[3] = {0, 0, 0};
      bool traced = false;
      if (k < m) {
        if (!from_eye(rays, b + k, d)) return false;
        traced = place(d, origin, o, shift[k]);
        status[k] = traced ? EmbreeRay::Ok : EmbreeRay::Miss;
        active |= traced;
      }
      p.org_x[k] = o[0], p.org_y[k] = o[1], p.org_z[k] = o[2];
      p.dir_x[k] = static_cast<float>(d[0]), p.dir_y[k] = static_cast<float>(d[1]),
      p.dir_z[k] = static_cast<float>(d[2]);
      p.tnear[k] = traced ? ray_.tn : 1.0f;
      p.tfar[k] = traced ? ray_.tf : 0.0f;
    }
    return true;
  }

  // The ray with direction d from the eye as map() maps it: its origin in world space (moved
  // onto the face plane for a far eye) and in the Embree frame (zero for a miss), and its
  // shift; false when it misses the box.
  bool place(const double* d, double* origin, float* o, double& shift) const {
    if (!far_) {
      for (int k = 0; k < 3; ++k) origin[k] = ray_.origin[k], o[k] = ray_.o[k];
      shift = 0;
      return true;
    }
    shift = run_ / d[axis_];  // > 0 when the ray heads for the face
    bool beyond = !(shift > 0);
    for (int k = 0; k < 3; ++k) {
      origin[k] = k == axis_ ? face_ : eye_[k] + shift * d[k];
      o[k] = static_cast<float>((origin[k] - centre_[k]) * unit_);
      // Off the face and heading away from the box along k (a miss: most rays around a far
      // scene), or too far out to resolve.
      beyond |= (origin[k] > hi_[k] && d[k] >= 0) || (origin[k] < lo_[k] && d[k] <= 0) ||
                !(std::fabs(o[k]) <= 2 * kFarOrigin);
    }
    if (beyond) o[0] = o[1] = o[2] = 0;
    return !beyond;
  }

 private:
  // Whether ray i starts at the eye with a plain direction, which it reads into d.
  bool from_eye(const RayBatch& rays, std::size_t i, double* d) const {
    if (rays.origins_f && rays.directions_f) {  // compared as they are
      const float *o = rays.origins_f + 3 * i, *df = rays.directions_f + 3 * i;
      if (o[0] != eye_f_[0] || o[1] != eye_f_[1] || o[2] != eye_f_[2] || !plain_direction(df)) return false;
      for (int k = 0; k < 3; ++k) d[k] = df[k];
      return true;
    }
    double o[3];
    rays.origin(i, o);
    rays.direction(i, d);
    return o[0] == eye_[0] && o[1] == eye_[1] && o[2] == eye_[2] && plain_direction(d);
  }

  EmbreeRay ray_;  // ray `begin` as embree_ray maps it
  double eye_[3] = {0, 0, 0};
  float eye_f_[3] = {0, 0, 0};  // the same, for float32 batches (read from them exactly)
  bool far_ = false;
  int axis_ = 0;
  double face_ = 0, run_ = 0, unit_ = 1;
  double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};  // the padded box
  const double* centre_ = nullptr;
};

// A ray of a SharedOrigin's packet (map_packet) as its hits map back: the same caller's t and
// world-space ray as its EmbreeRay from map() would give, from the eye and the ray's shift.
struct EyeRay {
  const SharedOrigin& eye;
  const RayBatch& rays;
  std::size_t i;
  double shift;
  EmbreeRay::Status status;

  double caller_t(double t) const { return t * eye.per_unit() + shift; }
  void world_ray(double* o, double* d) const {
    rays.direction(i, d);
    float o_frame[3];
    double same_shift;
    eye.place(d, o, o_frame, same_shift);
  }
  void point_at(double t, double* out) const {
    double o[3], d[3];
    world_ray(o, d);
    for (int k = 0; k < 3; ++k) out[k] = o[k] + (t * eye.per_unit()) * d[k];
  }
};

// Room for n mapped rays, left uninitialised (each is written before it is read): a plain
// array would run the member initialisers of every element, 112 bytes a ray, on every block.
template <std::size_t N>
union MappedRays {
  MappedRays() {}
  EmbreeRay ray[N];
};

// Loads a ray in the Embree frame into a single Embree ray.
void load_ray(const float* o, const float* d, float tn, float tf, unsigned id, RTCRay& ray) {
  ray.org_x = o[0], ray.org_y = o[1], ray.org_z = o[2];
  ray.dir_x = d[0], ray.dir_y = d[1], ray.dir_z = d[2];
  ray.tnear = tn, ray.tfar = tf, ray.time = 0;
  ray.mask = 0xFFFFFFFFu, ray.id = id, ray.flags = 0;
}
void load_ray(const EmbreeRay& e, unsigned id, RTCRay& ray) { load_ray(e.o, e.d, e.tn, e.tf, id, ray); }

// Packets pay off when a block's rays run nearly parallel (camera rays); scattered rays go
// through the stream interface. Measured on armadillo with 1M rays, 2 cores.
int pick_packet(const RayBatch& rays, std::size_t begin, std::size_t end) {
  // Neighbouring samples (every 4th ray) within ~11 degrees of each other, for all but a few
  // pairs (a camera block may wrap from the end of one image row to the start of the next).
  // (cos >= 0.98 as dot >= 0 and dot^2 >= 0.98^2 |d|^2 |prev|^2: no square root a sample)
  double prev[3], d[3];
  rays.direction(begin, prev);
  double n2_prev = prev[0] * prev[0] + prev[1] * prev[1] + prev[2] * prev[2];
  int pairs = 0, coherent = 0;
  for (std::size_t i = begin + 4; i < end; i += 4) {
    rays.direction(i, d);
    const double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double dot = d[0] * prev[0] + d[1] * prev[1] + d[2] * prev[2];
    ++pairs;
    coherent += dot >= 0 && dot * dot >= 0.9604 * n2 * n2_prev;
    std::copy(d, d + 3, prev);
    n2_prev = n2;
  }
  return pairs > 0 && coherent * 8 >= pairs * 7 ? 16 : -1;
}

// Loads a mapped ray into lane k of a 16-wide Embree packet.
void load_lane(const EmbreeRay& e, std::size_t k, RTCRay16& ray) {
  ray.org_x[k] = e.o[0], ray.org_y[k] = e.o[1], ray.org_z[k] = e.o[2];
  ray.dir_x[k] = e.d[0], ray.dir_y[k] = e.d[1], ray.dir_z[k] = e.d[2];
  ray.tnear[k] = e.tn, ray.tfar[k] = e.tf, ray.time[k] = 0;
  ray.mask[k] = 0xFFFFFFFFu, ray.id[k] = static_cast<unsigned>(k), ray.flags[k] = 0;
}

// The Embree calls and types of a first-hit query (Query = FirstHit) and of an occlusion query
// (Query = Occlusion), for trace_batch.
struct FirstHit {
  using Single = RTCRayHit;
  using Packet = RTCRayHit16;
  static RTCRay& ray(Single& r) { return r.ray; }
  static RTCRay16& ray(Packet& r) { return r.ray; }
  static void clear(Single& r) { r.hit.geomID = r.hit.instID[0] = RTC_INVALID_GEOMETRY_ID; }
  static void clear(Packet& r, std::size_t k) { r.hit.geomID[k] = r.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID; }
  static void trace(RTCScene s, RTCIntersectContext* c, Single* r) { rtcIntersect1(s, c, r); }
  static void trace(RTCScene s, RTCIntersectContext* c, Single* r, std::size_t m) {
    rtcIntersect1M(s, c, r, static_cast<unsigned>(m), sizeof(Single));
  }
  static void trace(const int* valid, RTCScene s, RTCIntersectContext* c, Packet* r) { rtcIntersect16(valid, s, c, r); }
};

struct Occlusion {
  using Single = RTCRay;
  using Packet = RTCRay16;
  static RTCRay& ray(Single& r) { return r; }
  static RTCRay16& ray(Packet& r) { return r; }
  static void clear(Single&) {}
  static void clear(Packet&, std::size_t) {}
  static void trace(RTCScene s, RTCIntersectContext* c, Single* r) { rtcOccluded1(s, c, r); }
  static void trace(RTCScene s, RTCIntersectContext* c, Single* r, std::size_t m) {
    rtcOccluded1M(s, c, r, static_cast<unsigned>(m), sizeof(Single));
  }
  static void trace(const int* valid, RTCScene s, RTCIntersectContext* c, Packet* r) { rtcOccluded16(valid, s, c, r); }
};

// Traces every ray of the batch through the scene in blocks of kBlock across TBB's workers:
// scattered rays as an Embree stream, coherent ones (pick_packet) as 16-wide packets, and one
// by one where user geometry (quadrics) is present; `requested` != 0 forces one of those (-1
// stream, -2 coherent stream, 16 packets, 1 single). Each result goes to
// emit(i, mapped ray, Embree's Single) or emit(i, mapped ray, Embree's Packet, lane), the
// mapped ray an EmbreeRay, or a CommonRay or EyeRay where the ray took those paths (the
// same caller's t and world-space ray without a record). Throws naming the first invalid ray
// after the batch.
template <class Query, class Emit>
void trace_batch(const RayScene::Impl& im, const RayBatch& rays, int requested, Emit&& emit) {
  using Single = typename Query::Single;
  using Packet = typename Query::Packet;
  std::atomic<bool> invalid{false};
  const bool common = common_batch(im, rays);
  const float common_far = common ? common_tfar(im, rays) : 0;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, rays.n, kBlock),
      [&](const tbb::blocked_range<std::size_t>& r) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        const int packet = requested != 0 ? requested : (im.has_user ? 1 : pick_packet(rays, r.begin(), r.end()));
        SharedOrigin eye(im, rays, r.begin(), r.end(), invalid);
        const EmbreeRay inactive;
        if (packet < 0) {
          if (packet == -2) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          Single stream[kBlock];
          MappedRays<kBlock> loaded;
          bool mapped_common[kBlock];  // else loaded.ray[k] holds the mapped ray
          const std::size_t m = r.end() - r.begin();
          // A near eye maps its rays as the common path does.
          const bool by_eye = eye.shared && (eye.far() || !common);
          if (by_eye) eye.prepare(loaded.ray, m);
          for (std::size_t k = 0; k < m; ++k) {
            const std::size_t i = r.begin() + k;
            float o[3];
            mapped_common[k] = common && common_origin(im, rays, i, o);
            if (mapped_common[k]) {
              load_ray(o, rays.directions_f + 3 * i, 0, common_far, static_cast<unsigned>(k), Query::ray(stream[k]));
            } else {
              // (The common path was tried above.)
              if (!(by_eye && eye.map(rays, i, loaded.ray[k]))) map_general_ray(im, rays, i, invalid, loaded.ray[k]);
              load_ray(loaded.ray[k], static_cast<unsigned>(k), Query::ray(stream[k]));
            }
            Query::clear(stream[k]);
          }
          Query::trace(im.scene, &context, stream, m);
          for (std::size_t k = 0; k < m; ++k) {
            const std::size_t i = r.begin() + k;
            if (mapped_common[k])
              emit(i, CommonRay{rays, i, im.per_unit}, stream[k]);
            else
              emit(i, loaded.ray[k], stream[k]);
          }
        } else if (packet == 16) {
          context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          MappedRays<16> loaded;
          alignas(64) Packet p{};
          for (std::size_t k = 0; k < 16; ++k) {  // the fields map_packet leaves as they are
            Query::ray(p).mask[k] = 0xFFFFFFFFu;
            Query::ray(p).id[k] = static_cast<unsigned>(k);
          }
          double shift[16];
          EmbreeRay::Status status[16];
          for (std::size_t b = r.begin(); b < r.end(); b += 16) {
            alignas(64) int valid[16];
            const std::size_t m = std::min<std::size_t>(16, r.end() - b);
            bool active = false;  // any lane for Embree (around a far scene most packets have none)
            const bool by_eye = eye.shared && eye.map_packet(rays, b, m, Query::ray(p), shift, status, active);
            if (!by_eye) {
              active = false;
              for (std::size_t k = 0; k < 16; ++k) {
                if (k < m) {
                  map_ray(im, rays, b + k, invalid, loaded.ray[k]);
                  active |= loaded.ray[k].status == EmbreeRay::Ok;
                }
                load_lane(k < m ? loaded.ray[k] : inactive, k, Query::ray(p));
              }
            }
            for (std::size_t k = 0; k < 16; ++k) {
              valid[k] = k < m ? -1 : 0;
              Query::clear(p, k);
            }
            // A lane not traced keeps the tfar loaded (0: what occlusion's emit reads as not
            // occluded) and the cleared hit.
            if (active) Query::trace(valid, im.scene, &context, &p);
            for (std::size_t k = 0; k < m; ++k) {
              if (by_eye)
                emit(b + k, EyeRay{eye, rays, b + k, shift[k], status[k]}, p, k);
              else
                emit(b + k, loaded.ray[k], p, k);
            }
          }
        } else {
          for (std::size_t i = r.begin(); i < r.end(); ++i) {
            Single one;
            EmbreeRay e;
            if (eye.shared) eye.prepare(&e, 1);
            if (!(eye.shared && eye.map(rays, i, e))) map_ray(im, rays, i, invalid, e);
            load_ray(e, 0, Query::ray(one));
            Query::clear(one);
            Query::trace(im.scene, &context, &one);
            emit(i, e, one);
          }
        }
      },
      tbb::simple_partitioner());
  if (invalid) throw_invalid_rays(rays);
}

}  // namespace

// ------------------------------------------------------------------ first hit, occlusion

void RayScene::intersect(const RayBatch& rays, const HitArrays& out, int packet) const {
  const auto shared = impl_->reading(false);
  const Impl& im = *impl_;
  // (e: the lane's EmbreeRay, CommonRay or EyeRay)
  auto write = [&](std::size_t i, const auto& e, float tfar, unsigned geom, unsigned inst, unsigned prim, float u,
                   float v, float nx, float ny, float nz) {
    if (geom == RTC_INVALID_GEOMETRY_ID || e.status != EmbreeRay::Ok) {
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
    double t = tfar;
    if (s.kind != Kind::Mesh) {  // an analytic surface: its hit to double precision
      double o[3], d[3];
      e.world_ray(o, d);
      for (int k = 0; k < 3; ++k) o[k] = im.to_frame(o[k], k);
      t = refine_quadric_hit(s, o, d, t);
    }
    out.t[i] = e.caller_t(t);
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
    if (out.point) e.point_at(t, out.point + 3 * i);
  };
  trace_batch<FirstHit>(im, rays, packet,
                        overload{[&](std::size_t i, const auto& e, const RTCRayHit& rh) {
                                   write(i, e, rh.ray.tfar, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u,
                                         rh.hit.v, rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
                                 },
                                 [&](std::size_t i, const auto& e, const RTCRayHit16& rh, std::size_t k) {
                                   write(i, e, rh.ray.tfar[k], rh.hit.geomID[k], rh.hit.instID[0][k], rh.hit.primID[k],
                                         rh.hit.u[k], rh.hit.v[k], rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]);
                                 }});
}

void RayScene::occluded(const RayBatch& rays, std::uint8_t* out, int packet) const {
  const auto shared = impl_->reading(false);
  // Embree marks an occluded ray by setting its tfar to -inf.
  constexpr float kOccluded = -std::numeric_limits<float>::infinity();
  trace_batch<Occlusion>(
      *impl_, rays, packet,
      overload{
          [&](std::size_t i, const auto&, const RTCRay& ray) { out[i] = ray.tfar == kOccluded; },
          [&](std::size_t i, const auto&, const RTCRay16& ray, std::size_t k) { out[i] = ray.tfar[k] == kOccluded; }});
}

// ------------------------------------------------------------------ all hits

namespace rays::detail {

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
    const float d[3] = {RTCRayN_dir_x(args->ray, N, i), RTCRayN_dir_y(args->ray, N, i), RTCRayN_dir_z(args->ray, N, i)};
    const float n[3] = {RTCHitN_Ng_x(args->hit, N, i), RTCHitN_Ng_y(args->hit, N, i), RTCHitN_Ng_z(args->hit, N, i)};
    const float dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
    const float dd_nn = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const float u = RTCHitN_u(args->hit, N, i), v = RTCHitN_v(args->hit, N, i);
    c->hits->push_back({static_cast<double>(RTCRayN_tfar(args->ray, N, i)), static_cast<Index>(shape),
                        s.kind == Kind::Mesh ? s.face_of(prim) : 0, dd_nn > 0 ? dn / std::sqrt(dd_nn) : dn,
                        std::min(std::min(u, v), 1 - u - v)});
    args->valid[i] = 0;  // reject: traversal goes on and finds every hit
  }
}

CollectContext::CollectContext(std::vector<RawHit>& into, const std::vector<std::unique_ptr<Shape>>& scene_shapes)
    : hits(&into), shapes(&scene_shapes) {
  rtcInitIntersectContext(&context);
  context.filter = collect_filter;
}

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

}  // namespace rays::detail

AllHits RayScene::all_hits(const RayBatch& rays) const {
  const auto shared = impl_->reading(true);
  const Impl& im = *impl_;
  std::atomic<bool> invalid{false};
  const std::size_t n_blocks = (rays.n + kBlock - 1) / kBlock;
  std::vector<std::vector<RawHit>> block_hits(n_blocks);
  AllHits result;
  result.offsets.assign(rays.n + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) {
      std::vector<RawHit>& hits = block_hits[b];
      CollectContext c(hits, im.shapes);
      const std::size_t end = std::min(rays.n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        const EmbreeRay e = embree_ray(im, rays, i, invalid);
        const std::size_t before = hits.size();
        if (e.status == EmbreeRay::Ok) cast_collect(im.collect, c, e.o, e.d, e.tn, e.tf);
        sort_and_merge(hits, before, kMergeEps);  // in Embree's t: the scene's size is about 1
        for (std::size_t k = before; k < hits.size(); ++k) hits[k].t = e.caller_t(hits[k].t);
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

}  // namespace shapekit
