// Inside or outside a RayScene's shapes: the parity of a ray's crossings voted over several
// fixed directions, settled by the generalized winding number where the vote splits (see
// RayScene::contains in rays.hpp).
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ray_scene.hpp"
#include "shapekit/error.hpp"

namespace shapekit {

using namespace ray_detail;

namespace ray_detail {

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

}  // namespace ray_detail

namespace {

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
    CollectContext c(hits, im.shapes);
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const double* p = points + 3 * i;
      bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
      // Outside the scene's box is outside every shape (and a far point is no ray origin Embree takes).
      if (!finite || im.shapes.empty() || !im.in_box(p)) {
        out[i] = 0;
        continue;
      }
      const float o[3] = {im.to_embree(p[0], 0), im.to_embree(p[1], 1), im.to_embree(p[2], 2)};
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

}  // namespace shapekit
