// Inside or outside a RayScene's shapes: the parity of one ray's crossings where they are all
// clear of edges (closed meshes), else voted over several fixed directions and settled by the
// generalized winding number where the vote splits (see RayScene::contains in rays.hpp).
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "rays/scene.hpp"
#include "shapekit/error.hpp"
#include "splitmix.hpp"

namespace shapekit {

using namespace rays::detail;

namespace rays::detail {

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
    const double det =
        a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const double bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
    const double ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
    total += 2 * std::atan2(det, la * lb * lc + ab * lc + bc * la + ca * lb);
  }
  return total / (4 * M_PI);
}

}  // namespace rays::detail

namespace {

// Inside by winding number (>= 1/2) for the mesh `shape`, or any mesh when shape < 0.
bool inside_by_winding(const std::vector<std::unique_ptr<Shape>>& shapes, Index shape, const double* p) {
  for (std::size_t id = 0; id < shapes.size(); ++id) {
    if (shape >= 0 && static_cast<Index>(id) != shape) continue;
    if (shapes[id]->kind == Kind::Mesh && mesh_winding_number(*shapes[id], p) >= 0.5) return true;
  }
  return false;
}

// Whether the triangles (3 corners each) use every edge an even number of times: a closed
// surface mod 2 (manifold or not, self-intersecting or not), which every ray from a point off it
// crosses equally often mod 2. Each edge use XORs a 64-bit hash of the edge into one sum, so the
// sum is the XOR of the odd edges' hashes: zero when there are none, and otherwise zero only by
// a 2^-64 chance. Edges from a corner to itself (degenerate triangles) bound nothing. O(triangles).
bool closed_mod2(const std::vector<std::uint32_t>& corners) {
  std::uint64_t sum = 0;
  for (std::size_t t = 0; t < corners.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      const std::uint64_t a = corners[t + e], b = corners[t + (e + 1) % 3];
      if (a != b) sum ^= splitmix64(a < b ? a << 32 | b : b << 32 | a);
    }
  return sum == 0;
}

// Fixed directions with irrational-looking components: unlikely to line up with mesh edges.
constexpr double kDirections[7][3] = {{0.5773502691896258, 0.5773502691896258, 0.5773502691896258},
                                      {-0.6741998624632421, 0.2630009181348474, 0.6901965803891013},
                                      {0.1883697049286298, -0.8719898543217645, 0.4518901376345245},
                                      {-0.3420201433256687, -0.4131759111665348, -0.8440344034224543},
                                      {0.8112421851755609, -0.3151447707826385, -0.4924038765061041},
                                      {-0.2268733937712658, 0.9194711580165135, -0.3210770655208627},
                                      {0.4226182617406994, 0.3830222215594890, -0.8213938048432697}};

// The one-ray test casts from kBehind (Embree frame units, the scene's half-size being about 1)
// behind the point, so that a crossing just behind it, which the float32 rounding of the origin
// could put on either side, is seen too. A crossing is clear when it is at least kEdgeMargin
// (barycentric) inside its triangle, at least kTransversal in |cosine| to it, no closer than
// kClearance (across the surface) to the point and not within the merge distance of another.
constexpr double kBehind = 0x1p-16;
constexpr float kEdgeMargin = 1e-4f;
constexpr float kTransversal = 1e-3f;
constexpr double kClearance = 1e-6;

// Whether every crossing of the selection (`shape`, or all when < 0) in `hits` is clear; sorts
// the hits by t.
bool clear_crossings(std::vector<RawHit>& hits, Index shape) {
  std::sort(hits.begin(), hits.end(), [](const RawHit& a, const RawHit& b) { return a.t < b.t; });
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const RawHit& h = hits[k];
    if (k > 0 && h.t - hits[k - 1].t <= 10 * kMergeEps * (1 + h.t)) return false;
    if (shape >= 0 && h.shape != shape) continue;
    if (!(h.edge >= kEdgeMargin) || !(std::fabs(h.facing) >= kTransversal) ||
        std::fabs(h.t - kBehind) * std::fabs(h.facing) < kClearance)
      return false;
  }
  return true;
}

}  // namespace

void RayScene::winding_number(const double* points, std::size_t n, Index shape, double* out) const {
  const auto shared = impl_->reading(false);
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
  const auto shared = impl_->reading(true);
  const Impl& im = *impl_;
  if (n_directions < 1) throw InvalidInput("contains needs at least one ray direction");
  if (shape >= 0 && static_cast<std::size_t>(shape) >= im.shapes.size())
    throw InvalidInput("shape " + std::to_string(shape) + " is not in the scene");
  auto selected = [&](std::size_t id) { return shape < 0 || static_cast<Index>(id) == shape; };
  bool only_meshes = true;
  for (std::size_t id = 0; id < im.shapes.size(); ++id)
    if (selected(id) && im.shapes[id]->kind != Kind::Mesh) only_meshes = false;
  if (method == ContainsMethod::WindingNumber) {
    if (!only_meshes)
      throw InvalidInput("contains by winding number needs meshes only (the selection holds a quadric)");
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
  const int k_dirs = std::min(n_directions, 7);
  // One clear ray settles a point when every selected shape is an untransformed mesh closed
  // mod 2 (then all rays from a point cross it equally often mod 2) in a watertight (robust)
  // scene, where a crossing clear of the triangles' edges is reported exactly once.
  bool one_ray = k_dirs > 1 && only_meshes && im.robust;
  for (std::size_t id = 0; id < im.shapes.size() && one_ray; ++id) {
    if (!selected(id)) continue;
    Shape& s = *im.shapes[id];
    std::call_once(s.closed_once, [&s] { s.closed = closed_mod2(s.corners); });
    one_ray = s.closed && !s.transformed;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 128), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<RawHit> hits;
    std::vector<std::uint8_t> parity(im.shapes.size(), 0);
    CollectContext c(hits, im.shapes);
    // Inside by the crossings in `hits` of shape `shape` (odd), or of any one shape.
    auto odd_crossings = [&](double t_from) {
      if (shape >= 0) {
        int count = 0;
        for (const RawHit& h : hits) count += h.shape == shape && h.t > t_from;
        return (count & 1) != 0;
      }
      for (const RawHit& h : hits) parity[h.shape] ^= h.t > t_from;
      bool inside = false;
      for (const RawHit& h : hits) {
        inside |= parity[h.shape] != 0;
        parity[h.shape] = 0;
      }
      return inside;
    };
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const double* p = points + 3 * i;
      bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
      // Outside the scene's box is outside every shape (and a far point is no ray origin Embree takes).
      if (!finite || im.shapes.empty() || !im.in_box(p)) {
        out[i] = 0;
        continue;
      }
      if (one_ray) {
        hits.clear();
        float o[3], d[3];
        for (int k = 0; k < 3; ++k) {
          d[k] = static_cast<float>(kDirections[0][k]);
          o[k] = static_cast<float>(im.to_frame(p[k], k) - kBehind * kDirections[0][k]);
        }
        cast_collect(im.collect, c, o, d, 0.0f, std::numeric_limits<float>::infinity());
        if (clear_crossings(hits, shape)) {
          out[i] = odd_crossings(kBehind);
          continue;
        }
      }
      const float o[3] = {im.to_embree(p[0], 0), im.to_embree(p[1], 1), im.to_embree(p[2], 2)};
      int inside_votes = 0, outside_votes = 0;
      for (int k = 0; k < k_dirs; ++k) {
        const float d[3] = {static_cast<float>(kDirections[k][0]), static_cast<float>(kDirections[k][1]),
                            static_cast<float>(kDirections[k][2])};
        hits.clear();
        cast_collect(im.collect, c, o, d, 0.0f, std::numeric_limits<float>::infinity());
        sort_and_merge(hits, 0, kMergeEps);
        (odd_crossings(-kInf) ? inside_votes : outside_votes)++;
        // Stop once the majority is decided (a tie counts as outside).
        if (2 * inside_votes > k_dirs || 2 * outside_votes >= k_dirs) break;
      }
      out[i] = (fallback && inside_votes > 0 && outside_votes > 0) ? inside_by_winding(im.shapes, shape, p)
                                                                   : 2 * inside_votes > k_dirs;
    }
  });
}

}  // namespace shapekit
