#include "shapekit/repair.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numeric>
#include <string>
#include <unordered_set>

#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"

namespace shapekit {
namespace {

struct V3 {
  double x, y, z;
  V3 operator-(const V3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  V3 operator+(const V3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  V3 operator*(double s) const { return {x * s, y * s, z * s}; }
  double dot(const V3& o) const { return x * o.x + y * o.y + z * o.z; }
  V3 cross(const V3& o) const { return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x}; }
  double norm() const { return std::sqrt(dot(*this)); }
};

V3 point(const double* points, Index v) {
  const double* p = points + 3 * static_cast<std::size_t>(v);
  return {p[0], p[1], p[2]};
}

// Newell vector (twice the vector area) of the polygon corners[0..k), taken about its first
// corner so that far-from-origin meshes keep their precision.
V3 newell(const double* points, const Index* corners, std::size_t k) {
  const V3 origin = point(points, corners[0]);
  V3 n{0, 0, 0};
  for (std::size_t i = 0; i < k; ++i) {
    const V3 p = point(points, corners[i]) - origin, q = point(points, corners[(i + 1) % k]) - origin;
    n = n + p.cross(q);
  }
  return n;
}

// Number of distinct values in [first, last); `scratch` avoids reallocations.
std::size_t count_distinct(const Index* first, const Index* last, std::vector<Index>& scratch) {
  const std::size_t k = static_cast<std::size_t>(last - first);
  if (k <= 8) {
    std::size_t distinct = 0;
    for (const Index* a = first; a != last; ++a) distinct += std::find(first, a, *a) == a;
    return distinct;
  }
  scratch.assign(first, last);
  std::sort(scratch.begin(), scratch.end());
  return static_cast<std::size_t>(std::unique(scratch.begin(), scratch.end()) - scratch.begin());
}

void check_sizes(std::size_t n_vertices, FaceListView faces) {
  if (n_vertices > static_cast<std::size_t>(INT32_MAX) || faces.n_corners() > static_cast<std::size_t>(INT32_MAX))
    throw InvalidInput("meshes are limited to 2^31 - 1 vertices and face corners");
}

void append_flipped(const Index* corners, Index k, bool flip, std::vector<Index>& out) {
  out.push_back(corners[0]);
  if (flip)
    for (Index i = k - 1; i >= 1; --i) out.push_back(corners[i]);
  else
    out.insert(out.end(), corners + 1, corners + k);
}

// Faces with each flip[f] applied.
Csr apply_flips(FaceListView faces, const std::vector<char>& flip) {
  Csr out;
  out.offsets.assign(faces.offsets, faces.offsets + faces.n_faces + 1);
  if (faces.n_faces == 0) out.offsets.assign(1, 0);
  out.indices.reserve(faces.n_corners());
  for (std::size_t f = 0; f < faces.n_faces; ++f)
    append_flipped(faces.indices + faces.offsets[f], faces.size(f), flip[f] != 0, out.indices);
  return out;
}

// BFS orientation; fills everything of OrientResult except faces and the outward fields, and
// returns the flip flags.
std::vector<char> orient_faces(FaceListView faces, const EdgeIncidence& inc, OrientResult& out) {
  const std::size_t m = faces.n_faces;
  std::vector<char> flip(m, 0);
  out.face_component.assign(m, -1);
  out.n_components = 0;
  std::vector<Index> queue;
  queue.reserve(m);
  for (std::size_t root = 0; root < m; ++root) {
    if (out.face_component[root] >= 0) continue;
    const Index component = out.n_components++;
    bool consistent = true;
    queue.clear();
    queue.push_back(static_cast<Index>(root));
    out.face_component[root] = component;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const Index f = queue[head];
      for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
        const Index e = inc.corner_edge[c];
        if (e < 0 || inc.face_count(e) != 2) continue;
        const Index* pair = inc.corners.indices.data() + inc.corners.offsets[e];
        const Index other = pair[0] == c ? pair[1] : pair[0];
        const Index g = inc.corner_face[other];
        const char same_direction = faces.indices[c] == faces.indices[other];
        const char wanted = static_cast<char>(flip[f] ^ same_direction);
        if (out.face_component[g] < 0) {
          out.face_component[g] = component;
          flip[g] = wanted;
          queue.push_back(g);
        } else if (flip[g] != wanted) {
          consistent = false;
        }
      }
    }
    if (!consistent) out.nonorientable_components.push_back(component);
  }

  for (std::size_t e = 0; e < inc.n_edges(); ++e) {
    if (inc.face_count(e) != 2) continue;
    const Index* pair = inc.corners.indices.data() + inc.corners.offsets[e];
    const Index f1 = inc.corner_face[pair[0]], f2 = inc.corner_face[pair[1]];
    const bool same = (faces.indices[pair[0]] == faces.indices[pair[1]]) != ((flip[f1] ^ flip[f2]) != 0);
    if (same) {
      out.inconsistent_edges.push_back(inc.vertices[2 * e]);
      out.inconsistent_edges.push_back(inc.vertices[2 * e + 1]);
    }
  }
  for (std::size_t f = 0; f < m; ++f)
    if (flip[f]) out.flipped_faces.push_back(static_cast<Index>(f));
  return flip;
}

}  // namespace

// ------------------------------------------------------------------------------- orientation

OrientResult orient_consistently(FaceListView faces, std::size_t n_vertices) {
  check_sizes(n_vertices, faces);
  validate_faces(faces, n_vertices);
  const EdgeIncidence inc = edge_incidence(faces, n_vertices);
  OrientResult out;
  const std::vector<char> flip = orient_faces(faces, inc, out);
  out.faces = apply_flips(faces, flip);
  return out;
}

OrientResult orient_outward(const double* points, std::size_t n_vertices, FaceListView faces) {
  check_sizes(n_vertices, faces);
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  const EdgeIncidence inc = edge_incidence(faces, n_vertices);
  OrientResult out;
  std::vector<char> flip = orient_faces(faces, inc, out);
  const std::size_t m = faces.n_faces, k = static_cast<std::size_t>(out.n_components);

  std::vector<char> orientable(k, 1);
  for (Index c : out.nonorientable_components) orientable[c] = 0;
  out.component_closed.assign(k, 1);
  out.component_volume.assign(k, 0.0);
  // Volumes of open or non-orientable components depend on the point they are taken about
  // and mean nothing: those are NaN.
  // Each component's volume is taken about a point of its own (its lowest face's first corner):
  // the same value for a closed surface, with less cancellation far from the origin.
  // In units of a power of two near the mesh's size (exact): the triple products neither
  // overflow (1e300) nor underflow (1e-300); each volume is scaled back once summed.
  double half = 0;
  if (n_vertices > 0) {
    V3 lo = point(points, 0), hi = lo;
    for (std::size_t v = 1; v < n_vertices; ++v) {
      const V3 p = point(points, static_cast<Index>(v));
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    half = std::max({0.5 * (hi.x - lo.x), 0.5 * (hi.y - lo.y), 0.5 * (hi.z - lo.z)});
  }
  int exponent = 0;
  if (half > 0 && std::isfinite(half)) std::frexp(half, &exponent);
  auto scaled = [&](const V3& a) {
    return V3{std::ldexp(a.x, -exponent), std::ldexp(a.y, -exponent), std::ldexp(a.z, -exponent)};
  };
  std::vector<V3> origin(k);
  std::vector<char> has_origin(k, 0);
  std::vector<Index> corners;
  for (std::size_t f = 0; f < m; ++f) {
    const Index comp = out.face_component[f];
    const Index first = faces.offsets[f], last = faces.offsets[f + 1];
    for (Index c = first; c < last; ++c) {
      const Index e = inc.corner_edge[c];
      if (e >= 0 && inc.face_count(e) != 2) out.component_closed[comp] = 0;
    }
    if (!has_origin[comp]) {
      origin[comp] = point(points, faces.indices[first]);
      has_origin[comp] = 1;
    }
    corners.clear();
    append_flipped(faces.indices + first, last - first, flip[f] != 0, corners);
    const V3 p0 = scaled(point(points, corners[0]) - origin[comp]);
    double six_volume = 0;
    for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
      const V3 p1 = scaled(point(points, corners[i]) - origin[comp]),
               p2 = scaled(point(points, corners[i + 1]) - origin[comp]);
      six_volume += p0.dot(p1.cross(p2));
    }
    out.component_volume[comp] += six_volume / 6.0;
  }
  for (double& v : out.component_volume) v = std::ldexp(v, 3 * exponent);

  std::vector<char> reverse(k, 0);
  for (std::size_t c = 0; c < k; ++c) {
    if (!out.component_closed[c] || !orientable[c]) out.component_volume[c] = std::nan("");
    if (out.component_closed[c] && orientable[c] && out.component_volume[c] < 0) {
      reverse[c] = 1;
      out.component_volume[c] = -out.component_volume[c];
      out.reversed_components.push_back(static_cast<Index>(c));
    }
  }
  if (!out.reversed_components.empty()) {
    out.flipped_faces.clear();
    for (std::size_t f = 0; f < m; ++f) {
      flip[f] = static_cast<char>(flip[f] ^ reverse[out.face_component[f]]);
      if (flip[f]) out.flipped_faces.push_back(static_cast<Index>(f));
    }
  }
  out.faces = apply_flips(faces, flip);
  return out;
}

// ------------------------------------------------------------------------------- vertices

namespace {

// Renumbers the faces through vertex_map and fills the face fields of a VertexRemap.
void renumber_faces(FaceListView faces, const std::vector<Index>& vertex_map, bool find_degenerate,
                    bool remove_degenerate, VertexRemap& out) {
  out.faces.offsets.assign(1, 0);
  out.faces.offsets.reserve(faces.n_faces + 1);
  out.faces.indices.reserve(faces.n_corners());
  out.face_source.reserve(faces.n_faces);
  std::vector<Index> scratch;
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const std::size_t start = out.faces.indices.size();
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c)
      out.faces.indices.push_back(vertex_map[faces.indices[c]]);
    if (find_degenerate) {
      const Index* row = out.faces.indices.data() + start;
      if (count_distinct(row, row + faces.size(f), scratch) < 3) {
        out.degenerate_faces.push_back(static_cast<Index>(f));
        if (remove_degenerate) {
          out.faces.indices.resize(start);
          continue;
        }
      }
    }
    out.faces.offsets.push_back(static_cast<Index>(out.faces.indices.size()));
    out.face_source.push_back(static_cast<Index>(f));
  }
}

// Survivors are the vertices with keep[v]; fills points, vertex_map and source_vertex.
void compact_vertices(const double* points, std::size_t n_vertices, const std::vector<Index>& representative,
                      VertexRemap& out) {
  out.vertex_map.assign(n_vertices, -1);
  for (std::size_t v = 0; v < n_vertices; ++v) {
    if (representative[v] == static_cast<Index>(v)) {
      out.vertex_map[v] = static_cast<Index>(out.source_vertex.size());
      out.source_vertex.push_back(static_cast<Index>(v));
    }
  }
  for (std::size_t v = 0; v < n_vertices; ++v)
    if (representative[v] >= 0) out.vertex_map[v] = out.vertex_map[representative[v]];
  out.points.resize(3 * out.source_vertex.size());
  for (std::size_t i = 0; i < out.source_vertex.size(); ++i)
    std::copy(points + 3 * static_cast<std::size_t>(out.source_vertex[i]),
              points + 3 * static_cast<std::size_t>(out.source_vertex[i]) + 3, out.points.begin() + 3 * i);
}

// For every vertex, the lowest index of its cluster.
std::vector<Index> weld_clusters(const double* points, std::size_t n, double tolerance) {
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), Index{0});
  std::vector<Index> representative(n);
  std::iota(representative.begin(), representative.end(), Index{0});

  if (tolerance == 0) {
    // Sort by exact coordinates (then index): runs of equal positions are the clusters and
    // the first of a run is its lowest index. -0.0 == 0.0 compare equal, as they should.
    std::sort(order.begin(), order.end(), [&](Index a, Index b) {
      const double *p = points + 3 * static_cast<std::size_t>(a), *q = points + 3 * static_cast<std::size_t>(b);
      if (p[0] != q[0]) return p[0] < q[0];
      if (p[1] != q[1]) return p[1] < q[1];
      if (p[2] != q[2]) return p[2] < q[2];
      return a < b;
    });
    for (std::size_t i = 1; i < n; ++i) {
      const double *p = points + 3 * static_cast<std::size_t>(order[i - 1]),
                   *q = points + 3 * static_cast<std::size_t>(order[i]);
      if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) representative[order[i]] = representative[order[i - 1]];
    }
    return representative;
  }

  // Grid of cells of size `tolerance`; cell coordinates are kept as doubles (floor(x / tol)),
  // which cannot overflow: for huge ratios neighbouring cells merely coincide, which only adds
  // candidate pairs, never loses one.
  std::vector<std::array<double, 3>> cell(n);
  for (std::size_t v = 0; v < n; ++v)
    for (int d = 0; d < 3; ++d) cell[v][d] = std::floor(points[3 * v + d] / tolerance) + 0.0;
  std::sort(order.begin(), order.end(),
            [&](Index a, Index b) { return cell[a] != cell[b] ? cell[a] < cell[b] : a < b; });
  std::vector<Index> cell_start;  // runs of `order` with one cell
  for (std::size_t i = 0; i < n; ++i)
    if (i == 0 || cell[order[i]] != cell[order[i - 1]]) cell_start.push_back(static_cast<Index>(i));
  cell_start.push_back(static_cast<Index>(n));
  const std::size_t n_cells = cell_start.size() - 1;

  // The 13 neighbour offsets lexicographically after (0, 0, 0): each pair of neighbouring
  // cells is visited once.
  std::vector<std::array<double, 3>> offsets;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (std::array<int, 3>{dx, dy, dz} > std::array<int, 3>{0, 0, 0})
          offsets.push_back({double(dx), double(dy), double(dz)});

  const double tol2 = tolerance * tolerance;
  UnionFind clusters(n);
  const auto close = [&](Index a, Index b) {
    const double *p = points + 3 * static_cast<std::size_t>(a), *q = points + 3 * static_cast<std::size_t>(b);
    const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    return dx * dx + dy * dy + dz * dz <= tol2;
  };
  const auto cell_key = [&](std::size_t i) -> const std::array<double, 3>& { return cell[order[cell_start[i]]]; };
  for (std::size_t ci = 0; ci < n_cells; ++ci) {
    const Index begin = cell_start[ci], end = cell_start[ci + 1];
    for (Index i = begin; i < end; ++i)
      for (Index j = i + 1; j < end; ++j)
        if (close(order[i], order[j])) clusters.unite(order[i], order[j]);
    const std::array<double, 3>& key = cell_key(ci);
    for (const auto& off : offsets) {
      const std::array<double, 3> target{key[0] + off[0], key[1] + off[1], key[2] + off[2]};
      if (target == key) continue;  // coinciding neighbour (huge cell coordinates): done above
      std::size_t lo = 0, hi = n_cells;
      while (lo < hi) {
        const std::size_t mid = (lo + hi) / 2;
        if (cell_key(mid) < target)
          lo = mid + 1;
        else
          hi = mid;
      }
      if (lo == n_cells || cell_key(lo) != target) continue;
      for (Index i = begin; i < end; ++i)
        for (Index j = cell_start[lo]; j < cell_start[lo + 1]; ++j)
          if (close(order[i], order[j])) clusters.unite(order[i], order[j]);
    }
  }
  for (std::size_t v = 0; v < n; ++v) representative[v] = clusters.find(static_cast<Index>(v));
  return representative;
}

}  // namespace

VertexRemap weld_vertices(const double* points, std::size_t n_vertices, FaceListView faces, double tolerance,
                          bool remove_degenerate) {
  check_sizes(n_vertices, faces);
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw InvalidInput("tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  VertexRemap out;
  compact_vertices(points, n_vertices, weld_clusters(points, n_vertices, tolerance), out);
  out.n_merged = static_cast<Index>(n_vertices - out.source_vertex.size());
  renumber_faces(faces, out.vertex_map, true, remove_degenerate, out);
  return out;
}

VertexRemap remove_unreferenced_vertices(const double* points, std::size_t n_vertices, FaceListView faces) {
  check_sizes(n_vertices, faces);
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  std::vector<Index> representative(n_vertices, -1);
  for (std::size_t c = 0; c < faces.n_corners(); ++c) representative[faces.indices[c]] = faces.indices[c];
  VertexRemap out;
  compact_vertices(points, n_vertices, representative, out);
  renumber_faces(faces, out.vertex_map, false, false, out);
  return out;
}

// ------------------------------------------------------------------------------- faces

FaceRepair remove_degenerate_faces(const double* points, std::size_t n_vertices, FaceListView faces,
                                   double area_tolerance) {
  check_sizes(n_vertices, faces);
  if (std::isnan(area_tolerance)) throw InvalidInput("area_tolerance must be a number, got NaN");
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  FaceRepair out;
  out.faces.offsets.reserve(faces.n_faces + 1);
  out.faces.indices.reserve(faces.n_corners());
  std::vector<Index> polygon, scratch;
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    polygon.clear();
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c)
      if (polygon.empty() || polygon.back() != faces.indices[c]) polygon.push_back(faces.indices[c]);
    while (polygon.size() > 1 && polygon.back() == polygon.front()) polygon.pop_back();
    const bool collapsed = polygon.size() != static_cast<std::size_t>(faces.size(f));
    bool keep = count_distinct(polygon.data(), polygon.data() + polygon.size(), scratch) >= 3;
    if (keep) keep = 0.5 * newell(points, polygon.data(), polygon.size()).norm() > area_tolerance;
    if (!keep) {
      out.removed_faces.push_back(static_cast<Index>(f));
      continue;
    }
    if (collapsed) out.repaired_faces.push_back(static_cast<Index>(f));
    out.faces.indices.insert(out.faces.indices.end(), polygon.begin(), polygon.end());
    out.faces.offsets.push_back(static_cast<Index>(out.faces.indices.size()));
    out.face_source.push_back(static_cast<Index>(f));
  }
  return out;
}

namespace {

std::uint64_t edge_key(Index a, Index b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// The edges of the mesh, for the ear clipper's preference for diagonals that are new edges.
class EdgeSet {
 public:
  EdgeSet(FaceListView faces, std::size_t n_vertices) {
    const EdgeIncidence inc = edge_incidence(faces, n_vertices);
    existing_.reserve(inc.n_edges());
    for (std::size_t e = 0; e < inc.n_edges(); ++e)
      existing_.push_back(edge_key(inc.vertices[2 * e], inc.vertices[2 * e + 1]));
    // edge_incidence orders edges by (lo, hi), so the keys are sorted already.
  }
  bool contains(Index a, Index b) const {
    const std::uint64_t key = edge_key(a, b);
    return std::binary_search(existing_.begin(), existing_.end(), key) || added_.count(key) != 0;
  }
  void add(Index a, Index b) { added_.insert(edge_key(a, b)); }

 private:
  std::vector<std::uint64_t> existing_;
  std::unordered_set<std::uint64_t> added_;
};

struct P2 {
  double x, y;
};

// (b - a) x (c - a): positive when a, b, c turn counter-clockwise.
double orient2d(const P2& a, const P2& b, const P2& c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

bool same_point(const P2& a, const P2& b) { return a.x == b.x && a.y == b.y; }

// Ear clipping of one polygon (k > 3 corners). Appends triangles (vertex indices) to `out`;
// returns false if it had to clip a corner that is not a clean ear.
bool ear_clip(const double* points, const Index* corners, std::size_t k, EdgeSet& edges, std::vector<Index>& out) {
  const V3 normal = newell(points, corners, k);
  const double length = normal.norm();
  if (!(length > 0) || !std::isfinite(length)) {
    for (std::size_t i = 1; i + 1 < k; ++i) out.insert(out.end(), {corners[0], corners[i], corners[i + 1]});
    return false;
  }
  // A right-handed basis (u, v, n): counter-clockwise in (u, v) is the polygon's own winding.
  const V3 n = normal * (1.0 / length);
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  const V3 axis = (ax <= ay && ax <= az) ? V3{1, 0, 0} : (ay <= az ? V3{0, 1, 0} : V3{0, 0, 1});
  V3 u = n.cross(axis);
  u = u * (1.0 / u.norm());
  const V3 v = n.cross(u);
  const V3 origin = point(points, corners[0]);
  std::vector<P2> p(k);
  for (std::size_t i = 0; i < k; ++i) {
    const V3 q = point(points, corners[i]) - origin;
    p[i] = {q.dot(u), q.dot(v)};
  }

  std::vector<std::size_t> next(k), prev(k);
  for (std::size_t i = 0; i < k; ++i) {
    next[i] = (i + 1) % k;
    prev[i] = (i + k - 1) % k;
  }
  const auto turn = [&](std::size_t i) { return orient2d(p[prev[i]], p[i], p[next[i]]); };
  const auto is_ear = [&](std::size_t i) {
    const std::size_t a = prev[i], c = next[i];
    if (!(turn(i) > 0)) return false;
    // Only non-convex corners can lie inside an ear of a simple polygon.
    for (std::size_t j = next[c]; j != a; j = next[j]) {
      if (turn(j) > 0) continue;
      const P2& q = p[j];
      if (same_point(q, p[a]) || same_point(q, p[i]) || same_point(q, p[c])) continue;
      if (orient2d(p[a], p[i], q) >= 0 && orient2d(p[i], p[c], q) >= 0 && orient2d(p[c], p[a], q) >= 0) return false;
    }
    return true;
  };
  const auto fresh = [&](std::size_t i) {
    const Index a = corners[prev[i]], c = corners[next[i]];
    return a != c && !edges.contains(a, c);
  };

  bool clean = true;
  std::size_t remaining = k, current = 1;  // starting at corner 1 gives the fan for convex polygons
  while (remaining > 3) {
    std::size_t chosen = k;
    for (int pass = 0; pass < 2 && chosen == k; ++pass) {
      std::size_t i = current;
      for (std::size_t t = 0; t < remaining; ++t, i = next[i])
        if (is_ear(i) && (pass == 1 || fresh(i))) {
          chosen = i;
          break;
        }
    }
    if (chosen == k) {  // no ear: clip the most convex corner
      clean = false;
      chosen = current;
      double best = turn(current);
      for (std::size_t i = next[current]; i != current; i = next[i])
        if (turn(i) > best) {
          best = turn(i);
          chosen = i;
        }
    }
    const std::size_t a = prev[chosen], c = next[chosen];
    out.insert(out.end(), {corners[a], corners[chosen], corners[c]});
    edges.add(corners[a], corners[c]);
    next[a] = c;
    prev[c] = a;
    --remaining;
    current = c;
  }
  // The last triangle is no ear test's business: it is wound against the polygon only when the
  // projected polygon is not simple (a folded or bow-tie polygon).
  if (!(turn(current) > 0)) clean = false;
  out.insert(out.end(), {corners[prev[current]], corners[current], corners[next[current]]});
  return clean;
}

}  // namespace

FaceRepair triangulate(const double* points, std::size_t n_vertices, FaceListView faces, TriangulationMethod method) {
  check_sizes(n_vertices, faces);
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  FaceRepair out;
  std::size_t n_triangles = 0;
  for (std::size_t f = 0; f < faces.n_faces; ++f) n_triangles += static_cast<std::size_t>(faces.size(f) - 2);
  if (3 * n_triangles > static_cast<std::size_t>(INT32_MAX)) throw InvalidInput("too many triangles for int32 indices");
  out.faces.indices.reserve(3 * n_triangles);
  out.face_source.reserve(n_triangles);

  bool any_polygon = false;
  for (std::size_t f = 0; f < faces.n_faces && !any_polygon; ++f) any_polygon = faces.size(f) > 3;
  std::unique_ptr<EdgeSet> edges;
  if (any_polygon && method == TriangulationMethod::Ear) edges = std::make_unique<EdgeSet>(faces, n_vertices);

  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const Index* corners = faces.indices + faces.offsets[f];
    const std::size_t k = static_cast<std::size_t>(faces.size(f));
    const std::size_t before = out.faces.indices.size();
    if (k == 3) {
      out.faces.indices.insert(out.faces.indices.end(), corners, corners + 3);
    } else {
      ++out.n_triangulated;
      if (method == TriangulationMethod::Fan) {
        for (std::size_t i = 1; i + 1 < k; ++i)
          out.faces.indices.insert(out.faces.indices.end(), {corners[0], corners[i], corners[i + 1]});
      } else if (!ear_clip(points, corners, k, *edges, out.faces.indices)) {
        out.fallback_faces.push_back(static_cast<Index>(f));
      }
    }
    for (std::size_t t = before; t < out.faces.indices.size(); t += 3) out.face_source.push_back(static_cast<Index>(f));
  }
  out.faces.offsets.resize(out.face_source.size() + 1);
  for (std::size_t t = 0; t < out.faces.offsets.size(); ++t) out.faces.offsets[t] = static_cast<Index>(3 * t);
  return out;
}

}  // namespace shapekit
