// Snapping nearly coplanar faces of two Boolean operands onto common planes (see
// coplanar_snap.hpp; GPL-3.0-or-later).
#include "coplanar_snap.hpp"

#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>

#include "shapekit/edges.hpp"
#include "splitmix.hpp"

namespace shapekit::csg {
namespace {

using Vec = std::array<double, 3>;
constexpr double kInf = std::numeric_limits<double>::infinity();

Vec sub(const Vec& p, const Vec& q) { return {p[0] - q[0], p[1] - q[1], p[2] - q[2]}; }
double dot(const Vec& p, const Vec& q) { return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]; }
Vec cross(const Vec& p, const Vec& q) {
  return {p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]};
}
double norm(const Vec& p) { return std::sqrt(dot(p, p)); }

Vec approx(const ExactPoint& p) {
  const auto& a = p.approx();
  return {CGAL::to_double(a.x()), CGAL::to_double(a.y()), CGAL::to_double(a.z())};
}

// One operand's triangles on the points' double approximations. Faces of both operands are
// numbered together: operand 1's face f is `first_face + f`.
struct Operand {
  const ExactMesh* mesh = nullptr;
  std::vector<Vec> points;  // by vertex index
  std::vector<std::array<ExactMesh::Vertex_index, 3>> corners;
  std::vector<Vec> normals;  // cross products of the edges (twice the area), by face index
  std::size_t first_face = 0;

  Operand(const ExactMesh& m, std::size_t first) : mesh(&m), first_face(first) {
    points.resize(m.num_vertices());
    for (auto v : m.vertices()) points[v.idx()] = approx(m.point(v));
    corners.resize(m.num_faces());
    normals.resize(m.num_faces());
    for (auto f : m.faces()) {
      const auto h = m.halfedge(f);
      corners[f.idx()] = {m.target(h), m.target(m.next(h)), m.target(m.next(m.next(h)))};
      const auto& c = corners[f.idx()];
      normals[f.idx()] = cross(sub(point(c[1]), point(c[0])), sub(point(c[2]), point(c[0])));
    }
  }
  const Vec& point(ExactMesh::Vertex_index v) const { return points[v.idx()]; }
};

// Whether the corners of face g (of operand og) lie within `tolerance` of the plane of face f
// (of operand of), and the other way round.
bool nearly_coplanar(const Operand& of, std::size_t f, const Operand& og, std::size_t g, double tolerance) {
  auto within = [tolerance](const Operand& o, std::size_t face, const Operand& other, std::size_t other_face) {
    const Vec& n = o.normals[face];
    const double limit = tolerance * norm(n);
    if (!(limit > 0)) return false;  // a degenerate face has no plane
    const Vec& origin = o.point(o.corners[face][0]);
    for (auto v : other.corners[other_face])
      if (!(std::fabs(dot(n, sub(other.point(v), origin))) <= limit)) return false;
    return true;
  };
  return within(of, f, og, g) && within(og, g, of, f);
}

// Whether faces f (of operand of) and g (of og), nearly coplanar, overlap in their plane by
// more than `tolerance`: no edge of either separates them in the projection along the largest
// component of f's normal (the separating axis test in 2D).
bool overlap_in_plane(const Operand& of, std::size_t f, const Operand& og, std::size_t g, double tolerance) {
  const Vec& n = of.normals[f];
  const int drop = std::fabs(n[0]) >= std::fabs(n[1]) ? (std::fabs(n[0]) >= std::fabs(n[2]) ? 0 : 2)
                                                      : (std::fabs(n[1]) >= std::fabs(n[2]) ? 1 : 2);
  const int u = (drop + 1) % 3, w = (drop + 2) % 3;
  std::array<std::array<double, 2>, 3> t[2];
  for (int c = 0; c < 3; ++c) {
    t[0][c] = {of.point(of.corners[f][c])[u], of.point(of.corners[f][c])[w]};
    t[1][c] = {og.point(og.corners[g][c])[u], og.point(og.corners[g][c])[w]};
  }
  for (const auto& tri : t)
    for (int c = 0; c < 3; ++c) {
      const auto &p = tri[c], &q = tri[(c + 1) % 3];
      const double ax = q[1] - p[1], ay = p[0] - q[0];  // perpendicular to the edge
      const double margin = tolerance * std::hypot(ax, ay);
      double lo[2] = {kInf, kInf}, hi[2] = {-kInf, -kInf};
      for (int k = 0; k < 2; ++k)
        for (const auto& x : t[k]) {
          const double along = ax * x[0] + ay * x[1];
          lo[k] = std::min(lo[k], along), hi[k] = std::max(hi[k], along);
        }
      if (hi[0] <= lo[1] + margin || hi[1] <= lo[0] + margin) return false;
    }
  return true;
}

// Whether every corner of face g lies exactly in the plane of face f and the other way round
// (exact predicates; filtered, so exact zeros of identical or axis-aligned points are cheap).
bool exactly_coplanar(const Operand& of, std::size_t f, const Operand& og, std::size_t g) {
  auto in_plane = [](const Operand& o, std::size_t face, const Operand& other, std::size_t other_face) {
    const auto& c = o.corners[face];
    const ExactMesh &m = *o.mesh, &n = *other.mesh;
    for (auto v : other.corners[other_face])
      if (CGAL::orientation(m.point(c[0]), m.point(c[1]), m.point(c[2]), n.point(v)) != CGAL::COPLANAR) return false;
    return true;
  };
  return in_plane(of, f, og, g) && in_plane(og, g, of, f);
}

// A group's points go onto a plane near its largest face's, with the normal rounded to this
// many bits (of its largest component) and the offset a double: within ~2^-45 of the operands'
// size of the face's plane, far below the tolerance, with short coefficients. The moved
// points, and the points corefinement constructs from them in the shared plane, are then
// rationals of a few hundred bits instead of about a thousand (from the exact plane through
// three corners), which every exact predicate on them pays for.
constexpr int kPlaneBits = 44;

// Faces of at least this many squared diagonals of the operands' joint box are always paired.
constexpr double kLargeFace = 1e-4;

// The operands' joint box (of the points' approximations).
struct JointBox {
  Vec lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
  explicit JointBox(const Operand (&operands)[2]) {
    for (const Operand& op : operands)
      for (const Vec& p : op.points)
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  }
  double diagonal() const { return norm(sub(hi, lo)); }
  Vec centre() const { return {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2}; }
};

// The faces of operand `op` worth pairing with the other operand's. Faces in curved regions
// are never nearly coplanar with the other operand in practice, and are most faces of most
// meshes, so only these are: faces of at least `large_face` area (a mesh has few), and faces
// of flat regions: with two or more nearly coplanar neighbours, or one such neighbour that has
// two (a planar quad's two triangles alone, as on a uv-sphere, are not a flat region). O(n).
std::vector<std::uint32_t> paired_faces(const Operand& op, double tolerance, double large_face) {
  const ExactMesh& m = *op.mesh;
  std::vector<std::uint8_t> flat_neighbours(op.corners.size(), 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> flat_edges;
  for (auto e : m.edges()) {
    const auto h = m.halfedge(e), o = m.opposite(h);
    const auto f = m.face(h), g = m.face(o);
    if (f == ExactMesh::null_face() || g == ExactMesh::null_face()) continue;
    // The two faces share an edge: each one's far corner against the other's plane.
    auto within = [&](ExactMesh::Face_index face, ExactMesh::Vertex_index corner) {
      const Vec& n = op.normals[face.idx()];
      return std::fabs(dot(n, sub(op.point(corner), op.point(m.target(h))))) <= tolerance * norm(n);
    };
    if (within(f, m.target(m.next(o))) && within(g, m.target(m.next(h)))) {
      ++flat_neighbours[f.idx()], ++flat_neighbours[g.idx()];
      flat_edges.emplace_back(static_cast<std::uint32_t>(f.idx()), static_cast<std::uint32_t>(g.idx()));
    }
  }
  std::vector<char> paired(op.corners.size(), 0);
  for (std::size_t f = 0; f < paired.size(); ++f)
    paired[f] = flat_neighbours[f] >= 2 || norm(op.normals[f]) >= 2 * large_face;  // |normal| = 2 area
  for (const auto& [f, g] : flat_edges) {
    if (flat_neighbours[f] >= 2) paired[g] = 1;
    if (flat_neighbours[g] >= 2) paired[f] = 1;
  }
  std::vector<std::uint32_t> faces;
  for (std::size_t f = 0; f < paired.size(); ++f)
    if (paired[f]) faces.push_back(static_cast<std::uint32_t>(f));
  return faces;
}

// The hash of a face's quantized plane.
std::uint64_t cell_key(const std::array<std::int64_t, 4>& q) {
  std::uint64_t h = 0;
  for (std::int64_t x : q) h = splitmix64(h ^ static_cast<std::uint64_t>(x));
  return h;
}

// Calls pair(f, g) for faces f in faces[0] of operand 0 and g in faces[1] of operand 1 (their
// own indices) whose planes are close and whose boxes, grown by `tolerance`, overlap: every pair that can be
// nearly coplanar, and few others. Faces are bucketed by their plane (unit normal with either
// sign, offset from the operands' joint centre) on a grid of kNormalCell and kOffsetCell times
// the diagonal; a face of operand 0 is also listed in the neighbouring cells it lies within a
// twentieth of a cell of. Nearly coplanar faces of at least 1e-4 diagonals (whose normals then
// differ by at most 2 tolerance / size) share a cell. O(n) expected, instead of a box
// intersection of all faces.
template <class Pair>
void for_candidate_pairs(const Operand (&operands)[2], const std::vector<std::uint32_t> (&faces)[2],
                         const JointBox& joint, double tolerance, Pair&& pair) {
  constexpr double kNormalCell = 1e-4, kMargin = 0.05;
  const Vec centre = joint.centre();
  const double offset_cell = kNormalCell * std::max(joint.diagonal(), 1e-300);
  // A face's plane in cell units: unit normal, then offset; false for a degenerate face.
  auto plane = [&](const Operand& op, std::size_t f, double sign, std::array<double, 4>& x) {
    const Vec& n = op.normals[f];
    const double length = norm(n);
    if (!(length > 0)) return false;
    const double s = sign / length;
    for (int k = 0; k < 3; ++k) x[k] = n[k] * s / kNormalCell;
    x[3] = dot(n, sub(op.point(op.corners[f][0]), centre)) * s / offset_cell;
    return std::isfinite(x[0] + x[1] + x[2] + x[3]);
  };
  // Operand 0's faces by cell: a hash table of list heads (open addressing) over `entries`.
  struct Entry {
    std::uint64_t key;
    std::uint32_t face, next;
  };
  std::vector<Entry> entries;
  entries.reserve(3 * faces[0].size());
  for (const std::uint32_t f : faces[0]) {
    for (double sign : {1.0, -1.0}) {
      std::array<double, 4> x;
      if (!plane(operands[0], f, sign, x)) continue;
      // The cell, and across each boundary the face lies near, the neighbour too.
      std::array<std::int64_t, 4> base, step{};
      for (int k = 0; k < 4; ++k) {
        base[k] = static_cast<std::int64_t>(std::floor(x[k]));
        const double frac = x[k] - double(base[k]);
        step[k] = frac < kMargin ? -1 : frac > 1 - kMargin ? 1 : 0;
      }
      for (int corner = 0; corner < 16; ++corner) {
        std::array<std::int64_t, 4> q = base;
        bool listed = true;
        for (int k = 0; k < 4; ++k)
          if (corner >> k & 1) listed &= step[k] != 0, q[k] += step[k];
        if (listed) entries.push_back({cell_key(q), f, UINT32_MAX});
      }
    }
  }
  std::size_t size = 16;
  while (size < 2 * entries.size()) size *= 2;
  std::vector<std::uint32_t> heads(size, UINT32_MAX);  // entry index of a list's first
  std::vector<std::uint64_t> keys(size, 0);
  for (std::uint32_t e = 0; e < entries.size(); ++e) {
    std::size_t slot = entries[e].key & (size - 1);
    while (heads[slot] != UINT32_MAX && keys[slot] != entries[e].key) slot = (slot + 1) & (size - 1);
    keys[slot] = entries[e].key;
    entries[e].next = heads[slot];
    heads[slot] = e;
  }
  auto overlap = [&](std::size_t f, std::size_t g) {
    for (int k = 0; k < 3; ++k) {
      double flo = kInf, fhi = -kInf, glo = kInf, ghi = -kInf;
      for (auto v : operands[0].corners[f])
        flo = std::min(flo, operands[0].point(v)[k]), fhi = std::max(fhi, operands[0].point(v)[k]);
      for (auto v : operands[1].corners[g])
        glo = std::min(glo, operands[1].point(v)[k]), ghi = std::max(ghi, operands[1].point(v)[k]);
      if (flo > ghi + 2 * tolerance || glo > fhi + 2 * tolerance) return false;
    }
    return true;
  };
  // A cell holding many faces of both (a large flat region shared by the operands) is left to
  // a box intersection of its faces, not every pair.
  constexpr std::size_t kCrowded = 32;
  std::vector<std::uint32_t> crowd(size, 0);  // faces of operand 0 in the cell
  for (std::size_t slot = 0; slot < size; ++slot)
    for (std::uint32_t e = heads[slot]; e != UINT32_MAX; e = entries[e].next) ++crowd[slot];
  std::vector<std::pair<std::size_t, std::uint32_t>> crowded;  // (slot, face of operand 1)
  for (const std::uint32_t g : faces[1]) {
    std::array<double, 4> x;
    if (!plane(operands[1], g, 1.0, x)) continue;
    std::array<std::int64_t, 4> q;
    for (int k = 0; k < 4; ++k) q[k] = static_cast<std::int64_t>(std::floor(x[k]));
    const std::uint64_t key = cell_key(q);
    std::size_t slot = key & (size - 1);
    while (heads[slot] != UINT32_MAX && keys[slot] != key) slot = (slot + 1) & (size - 1);
    if (heads[slot] == UINT32_MAX) continue;
    if (crowd[slot] > kCrowded) {
      crowded.emplace_back(slot, g);
      continue;
    }
    for (std::uint32_t e = heads[slot]; e != UINT32_MAX; e = entries[e].next)
      if (overlap(entries[e].face, g)) pair(entries[e].face, g);
  }
  std::sort(crowded.begin(), crowded.end());
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t>;
  auto box = [&](const Operand& op, std::uint32_t f) {
    double blo[3], bhi[3];
    for (int k = 0; k < 3; ++k) {
      blo[k] = kInf, bhi[k] = -kInf;
      for (auto v : op.corners[f]) blo[k] = std::min(blo[k], op.point(v)[k]), bhi[k] = std::max(bhi[k], op.point(v)[k]);
      blo[k] -= tolerance, bhi[k] += tolerance;
    }
    return Box(blo, bhi, f);
  };
  for (std::size_t i = 0; i < crowded.size();) {
    const std::size_t slot = crowded[i].first;
    std::vector<Box> first, second;
    for (std::uint32_t e = heads[slot]; e != UINT32_MAX; e = entries[e].next)
      first.push_back(box(operands[0], entries[e].face));
    for (; i < crowded.size() && crowded[i].first == slot; ++i) second.push_back(box(operands[1], crowded[i].second));
    CGAL::box_intersection_d(first.begin(), first.end(), second.begin(), second.end(),
                             [&](const Box& f, const Box& g) { pair(f.info(), g.info()); });
  }
}

}  // namespace

std::vector<CoplanarSnap> coplanar_snaps(const ExactMesh& a, const ExactMesh& b, double relative_tolerance) {
  // (The two operands' passes run side by side: they are memory-bound walks of each mesh.)
  std::optional<Operand> read[2];
  tbb::parallel_invoke([&] { read[0].emplace(a, 0); }, [&] { read[1].emplace(b, a.num_faces()); });
  const Operand operands[2] = {std::move(*read[0]), std::move(*read[1])};
  const JointBox box(operands);
  const double tolerance = relative_tolerance * box.diagonal();
  if (!(tolerance > 0 && std::isfinite(tolerance))) return {};  // coordinates near overflow: no plane hash
  const std::size_t n_faces = a.num_faces() + b.num_faces();
  auto operand_of = [&](std::size_t face) -> const Operand& { return operands[face < a.num_faces() ? 0 : 1]; };
  auto local = [&](std::size_t face) { return face - operand_of(face).first_face; };

  const double large_face = kLargeFace * CGAL::square(box.diagonal());
  std::vector<std::uint32_t> candidates[2];
  tbb::parallel_invoke([&] { candidates[0] = paired_faces(operands[0], tolerance, large_face); },
                       [&] { candidates[1] = paired_faces(operands[1], tolerance, large_face); });
  // Faces of the two operands that overlap in their common plane form groups; a group snaps
  // if one of its pairs is not exactly coplanar (pairs that only touch along an edge, or lie
  // exactly in one plane, as identical operands or axis-aligned boxes do, leave no thin wall).
  UnionFind groups(n_faces);  // shapekit/edges.hpp: each group's root is its smallest face
  std::vector<char> grouped(n_faces, 0);
  std::vector<std::uint32_t> inexact;  // a face of each pair that is not exactly coplanar
  for_candidate_pairs(operands, candidates, box, tolerance, [&](std::size_t f, std::size_t g) {
    if (!nearly_coplanar(operands[0], f, operands[1], g, tolerance) ||
        !overlap_in_plane(operands[0], f, operands[1], g, tolerance))
      return;
    const std::size_t other = operands[1].first_face + g;
    groups.unite(static_cast<Index>(f), static_cast<Index>(other));
    grouped[f] = grouped[other] = 1;
    if (!exactly_coplanar(operands[0], f, operands[1], g)) inexact.push_back(static_cast<std::uint32_t>(f));
  });
  // Within each operand, grouped neighbours that are nearly coplanar join one group (the two
  // triangles of a box's face, its grid of quads): one plane for all of them.
  for (std::size_t face = 0; face < n_faces; ++face) {
    if (!grouped[face]) continue;
    const Operand& op = operand_of(face);
    const ExactMesh& m = *op.mesh;
    const ExactMesh::Face_index f(static_cast<ExactMesh::size_type>(local(face)));
    for (auto h : CGAL::halfedges_around_face(m.halfedge(f), m)) {
      const auto g = m.face(m.opposite(h));
      if (g == ExactMesh::null_face()) continue;
      const std::size_t other = op.first_face + g.idx();
      if (grouped[other] && nearly_coplanar(op, f.idx(), op, g.idx(), tolerance))
        groups.unite(static_cast<Index>(face), static_cast<Index>(other));
    }
  }

  // Each group's plane, near its largest face's.
  struct Group {
    std::size_t reference = 0;        // the largest face
    bool snaps = false;               // one of its pairs is not exactly coplanar
    ExactKernel::Plane_3 snap_plane;  // the points' destination (kPlaneBits)
    Vec normal{};                     // unit, for telling the planes at a point apart
  };
  std::vector<std::uint32_t> group_of(n_faces, UINT32_MAX);
  std::vector<Group> planes;
  for (std::size_t face = 0; face < n_faces; ++face) {
    if (!grouped[face]) continue;
    const auto root = static_cast<std::size_t>(groups.find(static_cast<Index>(face)));
    if (group_of[root] == UINT32_MAX) {
      group_of[root] = static_cast<std::uint32_t>(planes.size());
      planes.emplace_back();
      planes.back().reference = face;
    }
    group_of[face] = group_of[root];
    Group& g = planes[group_of[face]];
    const Operand &op = operand_of(face), &ref = operand_of(g.reference);
    if (norm(op.normals[local(face)]) > norm(ref.normals[local(g.reference)])) g.reference = face;
  }
  for (Group& g : planes) {
    const Operand& ref = operand_of(g.reference);
    const auto& c = ref.corners[local(g.reference)];
    const Vec& n = ref.normals[local(g.reference)];
    g.normal = {n[0] / norm(n), n[1] / norm(n), n[2] / norm(n)};
    const double largest = std::max({std::fabs(n[0]), std::fabs(n[1]), std::fabs(n[2])});
    Vec q;
    for (int k = 0; k < 3; ++k) q[k] = std::ldexp(std::round(std::ldexp(n[k] / largest, kPlaneBits)), -kPlaneBits);
    g.snap_plane = ExactKernel::Plane_3(q[0], q[1], q[2], -dot(q, ref.point(c[0])));
  }
  for (std::uint32_t face : inexact) planes[group_of[face]].snaps = true;

  // The points of snapping groups with their groups, one entry per (point, group).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> memberships;  // (operand << 32 | vertex, group)
  for (std::size_t face = 0; face < n_faces; ++face) {
    if (!grouped[face] || !planes[group_of[face]].snaps) continue;
    const std::uint64_t operand = face < a.num_faces() ? 0 : 1;
    for (auto v : operand_of(face).corners[local(face)])
      memberships.emplace_back(operand << 32 | v.idx(), group_of[face]);
  }
  std::sort(memberships.begin(), memberships.end());
  memberships.erase(std::unique(memberships.begin(), memberships.end()), memberships.end());

  std::vector<CoplanarSnap> snaps;
  for (std::size_t i = 0; i < memberships.size();) {
    const std::uint64_t key = memberships[i].first;
    // Up to three groups with independent normals: the point is then on all of their planes.
    std::vector<const Group*> chosen;
    for (; i < memberships.size() && memberships[i].first == key; ++i) {
      const Group& g = planes[memberships[i].second];
      if (chosen.size() == 3) continue;
      const double independence = chosen.empty() ? 1
                                  : chosen.size() == 1
                                      ? norm(cross(chosen[0]->normal, g.normal))
                                      : std::fabs(dot(cross(chosen[0]->normal, chosen[1]->normal), g.normal));
      if (independence > 1e-3) chosen.push_back(&g);
    }
    const int operand = static_cast<int>(key >> 32);
    const ExactMesh::Vertex_index v(static_cast<ExactMesh::size_type>(key & 0xffffffffu));
    const ExactPoint& p = operands[operand].mesh->point(v);
    std::optional<ExactPoint> moved;
    if (chosen.size() == 1) {
      moved = chosen[0]->snap_plane.projection(p);
    } else if (chosen.size() == 2) {
      const auto line = CGAL::intersection(chosen[0]->snap_plane, chosen[1]->snap_plane);
      if (line)
        if (const auto* l = boost::get<ExactKernel::Line_3>(&*line)) moved = l->projection(p);
    } else {
      const auto point = CGAL::intersection(chosen[0]->snap_plane, chosen[1]->snap_plane, chosen[2]->snap_plane);
      if (point)
        if (const auto* q = boost::get<ExactPoint>(&*point)) moved = *q;
    }
    if (!moved) continue;
    const Vec shift = sub(approx(*moved), operands[operand].point(v));
    if (!(dot(shift, shift) <= 16 * tolerance * tolerance)) continue;
    CGAL::exact(*moved);  // once, pruning the constructions' DAG
    snaps.push_back({operand, v, *moved});
  }
  return snaps;
}

}  // namespace shapekit::csg
