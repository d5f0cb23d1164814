// BSP tree of triangles (Fuchs, Kedem and Naylor): built once in world space, traversed back
// to front for any eye, painted in that order.
#include <algorithm>
#include <cmath>
#include <string>

#include "render/polygon_pieces.hpp"
#include "render/screen_setup.hpp"
#include "shapekit/error.hpp"
#include "shapekit/visible_surface.hpp"

namespace shapekit::render {

namespace {
constexpr int kCandidates = 5;  // splitter candidates tried per node (fewest splits wins)
}

BspTree::BspTree(const double* vertices, std::size_t n_vertices, const Index* triangles, std::size_t n_triangles)
    : vertices_(vertices, vertices + 3 * n_vertices), triangles_(triangles, triangles + 3 * n_triangles) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < 3 * n_vertices; ++i) {
    if (!std::isfinite(vertices[i])) throw InvalidInput("BSP: vertex " + std::to_string(i / 3) + " is not finite");
    lo[i % 3] = std::min(lo[i % 3], vertices[i]);
    hi[i % 3] = std::max(hi[i % 3], vertices[i]);
  }
  for (std::size_t i = 0; i < 3 * n_triangles; ++i)
    if (triangles[i] < 0 || std::size_t(triangles[i]) >= n_vertices)
      throw InvalidInput("BSP: triangle " + std::to_string(i / 3) + " has vertex index " +
                         std::to_string(triangles[i]) + " out of range (" + std::to_string(n_vertices) + " vertices)");
  double extent = 0;
  for (int d = 0; d < 3; ++d) extent = std::max(extent, hi[d] - lo[d]);
  const double eps = 1e-9 * std::max(extent, 1e-300);

  auto corner = [&](const Piece& P, std::size_t i, double out[3]) {
    const Index* t = &triangles_[3 * std::size_t(P.source)];
    for (int d = 0; d < 3; ++d)
      out[d] = P.weights[3 * i] * vertices_[3 * t[0] + d] + P.weights[3 * i + 1] * vertices_[3 * t[1] + d] +
               P.weights[3 * i + 2] * vertices_[3 * t[2] + d];
  };
  auto plane_of = [&](std::uint32_t tri, double pl[4]) {
    const Index* t = &triangles_[3 * std::size_t(tri)];
    const double* a = &vertices_[3 * t[0]];
    const double* b = &vertices_[3 * t[1]];
    const double* c = &vertices_[3 * t[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0)) return false;
    for (int d = 0; d < 3; ++d) pl[d] = n[d] / len;
    pl[3] = -(pl[0] * a[0] + pl[1] * a[1] + pl[2] * a[2]);
    return true;
  };
  auto distances = [&](const Piece& P, const double pl[4], std::vector<double>& d) {
    const std::size_t n = P.weights.size() / 3;
    d.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      double q[3];
      corner(P, i, q);
      d[i] = pl[0] * q[0] + pl[1] * q[1] + pl[2] * q[2] + pl[3];
    }
  };

  std::vector<std::uint32_t> all;
  for (std::size_t t = 0; t < n_triangles; ++t) {
    double pl[4] = {0, 0, 0, 0};
    if (!plane_of(std::uint32_t(t), pl)) continue;  // zero area: never visible
    pieces_.push_back({std::uint32_t(t), {1, 0, 0, 0, 1, 0, 0, 0, 1}});
    all.push_back(std::uint32_t(pieces_.size() - 1));
  }

  // Iterative build (a convex mesh gives a chain as deep as the mesh is large).
  struct Task {
    std::vector<std::uint32_t> pieces;
    std::int64_t parent;
    bool front;
    int level;
  };
  std::vector<Task> stack;
  if (!all.empty()) stack.push_back({std::move(all), -1, false, 1});
  std::vector<double> d, front_w, back_w;
  while (!stack.empty()) {
    Task task = std::move(stack.back());
    stack.pop_back();
    // Splitter: among a few evenly spread candidates, the one cutting the fewest pieces
    // (then the best balance). O(candidates * pieces) per node.
    std::size_t best = 0;
    std::int64_t best_cost = -1;
    const std::size_t m = task.pieces.size();
    const std::size_t n_cand = std::min<std::size_t>(kCandidates, m);
    for (std::size_t ci = 0; ci < n_cand && m > 1; ++ci) {
      const std::size_t cand = ci * m / n_cand;
      double pl[4] = {0, 0, 0, 0};  // every piece's source has a plane (zero-area ones were dropped)
      plane_of(pieces_[task.pieces[cand]].source, pl);
      std::int64_t cuts = 0, n_front = 0, n_back = 0;
      for (std::uint32_t id : task.pieces) {
        distances(pieces_[id], pl, d);
        bool pos = false, neg = false;
        for (double x : d) pos |= x > eps, neg |= x < -eps;
        cuts += pos && neg;
        n_front += pos && !neg;
        n_back += neg && !pos;
      }
      const std::int64_t cost = 8 * cuts + std::abs(n_front - n_back);
      if (best_cost < 0 || cost < best_cost) best_cost = cost, best = cand;
    }
    Node node;
    plane_of(pieces_[task.pieces[best]].source, node.plane);
    std::vector<std::uint32_t> front, back;
    for (std::uint32_t id : task.pieces) {
      distances(pieces_[id], node.plane, d);
      bool pos = false, neg = false;
      for (double x : d) pos |= x > eps, neg |= x < -eps;
      if (!pos && !neg) {
        node.pieces.push_back(id);
      } else if (!neg) {
        front.push_back(id);
      } else if (!pos) {
        back.push_back(id);
      } else {
        detail::split_by_plane(pieces_[id].weights, d, eps, front_w, back_w);
        const std::uint32_t source = pieces_[id].source;
        ++splits_;
        // The original piece becomes the front part; the back part is a new piece.
        if (!front_w.empty()) {
          pieces_[id].weights = front_w;
          front.push_back(id);
        }
        if (!back_w.empty()) {
          pieces_.push_back({source, back_w});
          back.push_back(std::uint32_t(pieces_.size() - 1));
        }
      }
    }
    const std::int64_t index = std::int64_t(nodes_.size());
    nodes_.push_back(std::move(node));
    if (task.parent >= 0) (task.front ? nodes_[task.parent].front : nodes_[task.parent].back) = index;
    depth_ = std::max(depth_, task.level);
    if (!front.empty()) stack.push_back({std::move(front), index, true, task.level + 1});
    if (!back.empty()) stack.push_back({std::move(back), index, false, task.level + 1});
  }
}

std::vector<std::uint32_t> BspTree::back_to_front(const double eye[4]) const {
  // In-order walk: the subtree on the far side of each plane, the plane's pieces, the near side.
  std::vector<std::uint32_t> out;
  out.reserve(pieces_.size());
  if (nodes_.empty()) return out;
  struct Visit {
    std::int64_t node;
    bool emit;  // second visit: emit the node's pieces, then its near side
  };
  std::vector<Visit> stack{{0, false}};
  while (!stack.empty()) {
    const Visit v = stack.back();
    stack.pop_back();
    const Node& n = nodes_[std::size_t(v.node)];
    const double side = n.plane[0] * eye[0] + n.plane[1] * eye[1] + n.plane[2] * eye[2] + n.plane[3] * eye[3];
    const std::int64_t near_child = side >= 0 ? n.front : n.back, far_child = side >= 0 ? n.back : n.front;
    if (v.emit) {
      out.insert(out.end(), n.pieces.begin(), n.pieces.end());
      if (near_child >= 0) stack.push_back({near_child, false});
    } else {
      stack.push_back({v.node, true});
      if (far_child >= 0) stack.push_back({far_child, false});
    }
  }
  return out;
}

RasterResult BspTree::render(const double M[16], const double eye[4], const Index* face_id, const float* attributes,
                             std::size_t k, const RasterOptions& options) const {
  const std::vector<std::uint32_t> order = back_to_front(eye);
  // Pieces fan-triangulated into one vertex soup (clip coordinates, attributes by weights).
  std::vector<double> clip;
  std::vector<float> attr;
  std::vector<Index> tris, ids;
  for (std::uint32_t id : order) {
    const Piece& P = pieces_[id];
    const Index* t = &triangles_[3 * std::size_t(P.source)];
    const std::size_t n = P.weights.size() / 3;
    const Index first = Index(clip.size() / 4);
    for (std::size_t i = 0; i < n; ++i) {
      const double* w = &P.weights[3 * i];
      double q[3];
      for (int d = 0; d < 3; ++d)
        q[d] = w[0] * vertices_[3 * t[0] + d] + w[1] * vertices_[3 * t[1] + d] + w[2] * vertices_[3 * t[2] + d];
      for (int r = 0; r < 4; ++r)
        clip.push_back(M[4 * r] * q[0] + M[4 * r + 1] * q[1] + M[4 * r + 2] * q[2] + M[4 * r + 3]);
      for (std::size_t j = 0; j < k; ++j)
        attr.push_back(
            float(w[0] * attributes[t[0] * k + j] + w[1] * attributes[t[1] * k + j] + w[2] * attributes[t[2] * k + j]));
    }
    for (std::size_t i = 1; i + 1 < n; ++i) {
      tris.insert(tris.end(), {first, Index(first + i), Index(first + i + 1)});
      ids.push_back(face_id ? face_id[P.source] : Index(P.source));
    }
  }
  RasterOptions paint = options;
  paint.depth_test = false;
  RasterStats stats;
  ScreenTriangles screen = clip_to_screen(clip.data(), clip.size() / 4, tris.data(), ids.size(), ids.data(),
                                          k ? attr.data() : nullptr, k, options.width, options.height, &stats);
  RasterResult result = rasterize_screen(screen, paint);
  result.stats.input_triangles = std::int64_t(n_triangles());
  result.stats.clipped_away = stats.clipped_away;
  result.stats.clipped_pieces = stats.clipped_pieces;
  return result;
}

}  // namespace shapekit::render
