// Closest points and signed distances on a RayScene (see rays.hpp): Embree BVH point queries
// whose radius shrinks as closer candidates are found, with the sign from angle-weighted
// pseudonormals.
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "rays/scene.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"

namespace shapekit {

using namespace rays::detail;

namespace {

// Ericson, Real-Time Collision Detection 5.1.5, in a frame at p (the corners' differences from a
// point near them are exact, wherever they lie). Writes the closest point minus p (and, if
// asked, its barycentric weights: exact zeros off the closest feature), returns distance^2.
double closest_on_triangle(const double* p, const double* world_a, const double* world_b, const double* world_c,
                           double* out, double* weights = nullptr) {
  auto sub = [](const double* x, const double* y, double* r) {
    r[0] = x[0] - y[0];
    r[1] = x[1] - y[1];
    r[2] = x[2] - y[2];
  };
  auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  double a[3], b[3], c[3];
  sub(world_a, p, a);
  sub(world_b, p, b);
  sub(world_c, p, c);
  const double origin[3] = {0, 0, 0};
  p = origin;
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
  return dot(out, out);
}

// Angle-weighted pseudonormals (Baerentzen & Aanaes 2005) of one mesh's triangles: the sign of
// dot(p - c, n) at the closest point c, with n the normal of the feature c lies on (face, edge:
// sum of its faces' normals, vertex: angle-weighted sum), is exact for a closed, consistently
// wound mesh. O(T log T) for the edge pairing.
struct Pseudonormals {
  std::vector<double> face;    // 3 per triangle, unit
  std::vector<double> edge;    // 9 per triangle: edge k joins corners k and k + 1
  std::vector<double> vertex;  // 3 per vertex
  // 9 per triangle: its corners' world coordinates side by side, so that a candidate of a
  // query costs one or two cache lines instead of an index and three vertex rows.
  std::vector<double> corners;
};

Pseudonormals pseudonormals(const Shape& s) {
  const std::size_t n_tri = s.corners.size() / 3;
  Pseudonormals pn;
  pn.face.assign(3 * n_tri, 0.0);
  pn.edge.assign(9 * n_tri, 0.0);
  pn.vertex.assign(3 * s.n_vertices, 0.0);
  pn.corners.resize(9 * n_tri);
  auto at = [&](std::uint32_t v) { return &s.world[3 * static_cast<std::size_t>(v)]; };
  std::vector<std::array<std::uint32_t, 3>> edges(3 * n_tri);  // (low, high, triangle edge)
  for (std::size_t t = 0; t < n_tri; ++t) {
    const std::uint32_t* c = &s.corners[3 * t];
    const double *a = at(c[0]), *b = at(c[1]), *d = at(c[2]);
    for (int k = 0; k < 3; ++k) std::copy(at(c[k]), at(c[k]) + 3, &pn.corners[9 * t + 3 * k]);
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len > 0)
      for (double& x : n) x /= len;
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

struct ClosestQuery {
  const std::vector<std::unique_ptr<Shape>>* shapes;
  Index only_shape;  // < 0: any shape
  double p[3];
  double unit;  // the scene's Embree frame: query radii are distances times unit
  double best_d2;
  double best[3];  // the closest point minus p
  Index shape;
  Index face;
  unsigned prim;      // the closest triangle (meshes)
  double weights[3];  // barycentric weights of `best` on it: zeros off the closest feature
  // Signed distances: the pseudonormals of mesh only_shape, and the sum over the triangles at the
  // closest distance (ties within kTie) of dot(p - closest point, pseudonormal of its feature),
  // negative inside. Summing over ties gives the whole feature's normal where the mesh's
  // connectivity splits it (a zero-area face along an edge leaves each side half of it).
  const Pseudonormals* pn = nullptr;
  double side = 0;
  // The ties disagree (one side says inside, another outside: overlapping faces wound against
  // each other) or a zero-area triangle is among them (its corners' and edges' pseudonormals
  // miss the faces it separates, a vertex lying on a neighbour's edge): the sign is then the
  // winding number's.
  bool ambiguous = false;
  bool inside_seen = false, outside_seen = false;
};

constexpr double kTie = 1e-10;

bool closest_callback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const unsigned inst = args->context->instStackSize > 0 ? args->context->instID[0] : RTC_INVALID_GEOMETRY_ID;
  const unsigned shape_id = inst != RTC_INVALID_GEOMETRY_ID ? inst : args->geomID;
  if (q->only_shape >= 0 && static_cast<Index>(shape_id) != q->only_shape) return false;
  const Shape& s = *(*q->shapes)[shape_id];
  double c[3], d2, w[3] = {0, 0, 0};
  if (s.kind == Kind::Mesh && q->pn) {
    const double* t = &q->pn->corners[9 * static_cast<std::size_t>(args->primID)];
    // The triangle's box: farther than the closest distance so far (ties included), the
    // triangle cannot change the answer. Cheaper than the closest point, and it rejects most
    // of the candidates a leaf of the BVH hands over.
    double below = 0;
    for (int k = 0; k < 3; ++k) {
      const double lo = std::min({t[k], t[3 + k], t[6 + k]}), hi = std::max({t[k], t[3 + k], t[6 + k]});
      const double gap = std::max({lo - q->p[k], q->p[k] - hi, 0.0});
      below += gap * gap;
    }
    if (below > q->best_d2 * (1 + kTie)) return false;
    d2 = closest_on_triangle(q->p, t, t + 3, t + 6, c, w);
  } else if (s.kind == Kind::Mesh) {
    const std::uint32_t* t = s.corners.data() + 3 * static_cast<std::size_t>(args->primID);
    d2 = closest_on_triangle(q->p, &s.world[3 * t[0]], &s.world[3 * t[1]], &s.world[3 * t[2]], c, w);
  } else if (s.kind == Kind::Sphere) {
    const double v[3] = {q->p[0] - s.center[0], q->p[1] - s.center[1], q->p[2] - s.center[2]};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) c[k] = len > 0 ? v[k] * (s.radius / len - 1) : (k == 0 ? s.radius : 0) - v[k];
    const double e = len - s.radius;
    d2 = e * e;
  } else {
    d2 = closest_on_quadric(s, q->p, q->best_d2, c);
    if (!(d2 < q->best_d2)) return false;
    for (int k = 0; k < 3; ++k) c[k] -= q->p[k];
  }
  if (q->pn && s.kind == Kind::Mesh) {
    const bool tie = !(d2 < q->best_d2 * (1 - kTie));
    // Only a candidate at the closest distance so far reads its pseudonormals (most candidates
    // are farther, and those reads are cache misses).
    if (!tie || d2 <= q->best_d2 * (1 + kTie)) {
      const double* n = feature_normal(*q->pn, s, args->primID, w);
      const double side = -(c[0] * n[0] + c[1] * n[1] + c[2] * n[2]);
      const double* f = &q->pn->face[3 * std::size_t(args->primID)];
      const bool flat = f[0] == 0 && f[1] == 0 && f[2] == 0;
      if (!tie) q->side = 0, q->ambiguous = q->inside_seen = q->outside_seen = false;
      q->side += side;
      q->inside_seen |= side < 0;
      q->outside_seen |= side > 0;
      q->ambiguous |= flat || (q->inside_seen && q->outside_seen);
    }
  }
  if (d2 < q->best_d2) {
    q->best_d2 = d2;
    std::copy(c, c + 3, q->best);
    std::copy(w, w + 3, q->weights);
    q->shape = static_cast<Index>(shape_id);
    q->face = s.kind == Kind::Mesh ? s.face_of(args->primID) : 0;
    q->prim = args->primID;
    const double d = std::sqrt(d2) * q->unit;
    // The query (and its radius) is in instance space when the instance is a similarity.
    const float radius = static_cast<float>(
        args->context->instStackSize > 0 && args->similarityScale > 0 ? d * args->similarityScale : d);
    // Shrink conservatively: float rounding (of the query point and of the BVH's float boxes,
    // about 6e-8 of the scene's size, 1 in the Embree frame) must never cut off the true
    // closest point.
    const float shrunk = radius * (1.0f + 1e-5f) + 1e-6f;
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
ClosestQuery find_closest(const RayScene::Impl& im, const double* p, double radius, Index only_shape, bool widen = true,
                          const Pseudonormals* pn = nullptr) {
  ClosestQuery q;
  q.pn = pn;
  q.shapes = &im.shapes;
  q.only_shape = only_shape;
  std::copy(p, p + 3, q.p);
  q.unit = im.unit;
  q.best_d2 = kInf;
  q.best[0] = q.best[1] = q.best[2] = kNaN;
  q.shape = q.face = -1;
  q.prim = 0;
  if (im.shapes.empty() || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return q;
  for (double r : {radius, kInf}) {
    // Candidates farther than the bound are dropped as soon as they are seen; the bound's own
    // triangle (and any tie with it) still counts as closer, also at distance 0 (a point on it).
    // The floor is the smallest normal double: on a thread that flushes denormals to zero (seen
    // with ray queries running beside), a denormal bound reads as 0 and turns away a distance of 0.
    q.best_d2 = std::isfinite(r) ? std::max(r * r * (1 + 2 * kTie), std::numeric_limits<double>::min()) : kInf;
    alignas(16) RTCPointQuery query;
    query.x = im.to_embree(p[0], 0);
    query.y = im.to_embree(p[1], 1);
    query.z = im.to_embree(p[2], 2);
    query.time = 0;
    query.radius = std::isfinite(r) && r * im.unit < 1e30 ? static_cast<float>(r * im.unit) * (1.0f + 1e-5f) + 1e-6f
                                                          : std::numeric_limits<float>::infinity();
    alignas(16) RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    rtcPointQuery(im.flat ? im.flat : im.scene, &query, &context, closest_callback, &q);
    if (q.shape >= 0 || !std::isfinite(r) || !widen) break;
  }
  return q;
}

// The signed distance of a query with pseudonormals on mesh s: negative where p lies behind
// them (where they are ambiguous: where the winding number is 1/2 or more).
double signed_distance_of(const ClosestQuery& q, const Shape& s) {
  const double d = std::sqrt(q.best_d2);
  const bool inside = q.ambiguous ? mesh_winding_number(s, q.p) >= 0.5 : q.side < 0;
  return inside ? -d : d;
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
  const auto shared = impl_->reading(false);
  const Impl& im = *impl_;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const ClosestQuery q = find_closest(im, points + 3 * i, kInf, -1);
      if (out.point)
        for (int k = 0; k < 3; ++k) out.point[3 * i + k] = points[3 * i + k] + q.best[k];
      if (out.shape) out.shape[i] = q.shape;
      if (out.face) out.face[i] = q.face;
      if (out.distance) out.distance[i] = std::sqrt(q.best_d2);
    }
  });
}

void RayScene::signed_distance(const double* points, std::size_t n, Index shape, double max_distance,
                               double* out) const {
  const auto shared = impl_->reading(false);
  const Impl& im = *impl_;
  const Shape& s = mesh_shape(im, shape, "signed_distance");
  const Pseudonormals pn = pseudonormals(s);  // O(triangles log triangles): once a call, not a block
  ProgressCounter points_done(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    points_done.add(r.size());
    interruption_point();
    unsigned previous = kNoTriangle;
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const double bound = std::min(max_distance, distance_to_triangle(s, previous, points + 3 * i));
      const ClosestQuery q = find_closest(im, points + 3 * i, bound, shape, false, &pn);
      previous = q.shape >= 0 ? q.prim : previous;
      out[i] = q.shape >= 0 && std::sqrt(q.best_d2) <= max_distance ? signed_distance_of(q, s) : kNaN;
    }
  });
}

void RayScene::signed_distance_lattice(const double* origin, double spacing, const std::int64_t* dims, Index shape,
                                       float* out) const {
  const auto shared = impl_->reading(false);
  const Impl& im = *impl_;
  const Shape& s = mesh_shape(im, shape, "signed_distance_lattice");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw InvalidInput("signed_distance_lattice: spacing must be a positive number, got " + std::to_string(spacing));
  for (int k = 0; k < 3; ++k)
    if (dims[k] < 0) throw InvalidInput("signed_distance_lattice: negative dimension " + std::to_string(dims[k]));
  const Pseudonormals pn = pseudonormals(s);
  const std::int64_t rows = dims[0] * dims[1];
  ProgressCounter rows_done(static_cast<std::size_t>(rows));
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, rows, 16), [&](const tbb::blocked_range<std::int64_t>& r) {
    for (std::int64_t row = r.begin(); row < r.end(); ++row) {
      rows_done.add();
      interruption_point();  // a row is dims[2] closest-point queries
      const std::int64_t i = row / dims[1], j = row % dims[1];
      float* line = out + row * dims[2];
      unsigned previous = kNoTriangle;
      for (std::int64_t k = 0; k < dims[2]; ++k) {
        const double p[3] = {origin[0] + spacing * double(i), origin[1] + spacing * double(j),
                             origin[2] + spacing * double(k)};
        const ClosestQuery q = find_closest(im, p, distance_to_triangle(s, previous, p), shape, true, &pn);
        previous = q.shape >= 0 ? q.prim : previous;
        line[k] = static_cast<float>(signed_distance_of(q, s));
      }
    }
  });
}

}  // namespace shapekit
