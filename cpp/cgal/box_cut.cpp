// Cutting an exact solid along an axis-aligned box and joining it up again (GPL-3.0-or-later,
// as the rest of this area): a CSG tree edit changes its solid only inside a box around the
// edited part, so the boundary outside the box is kept and only the inside is recomputed.
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/helpers.h>
#include <algorithm>
#include <array>
#include <boost/optional.hpp>
#include <cmath>
#include <iterator>
#include <map>
#include <mutex>
#include <string>
#include <tbb/parallel_for.h>
#include <vector>

#include "exact.hpp"
#include "rounding.hpp"
#include "shapekit/error.hpp"

namespace shapekit::csg {

// A point of the cut: where the inside part's faces must meet the outside part.
struct CutPoint {
  ExactPoint point;
  ExactMesh::Vertex_index vertex;
  std::size_t faces;  // of the outside part around it (one fan: it lies inside an edge of the solid)
};

// The outside part made ready for the arrays of its joins (ExactOutside::arrays_of) on the first
// call. Its faces near the box, and those that a bad rounded triangle needs with them
// (cleaning_part), are cleaned again at every call; the others ("far") are cleaned, their
// border to the near faces frozen, and tested once. Each call cleans a mesh of the near faces,
// the join's new faces and the far faces around the near ones (frozen: they stay as cleaned),
// and tests it: a far face away from the near ones cannot meet a face that a call makes.
struct KeptArrays {
  bool prepared = false;       // rounded and, for the first join's tolerance, the rest filled
  std::vector<double> points;  // the outside part's rounded points (3 a vertex)
  std::vector<char> moved;     // whether rounding moved each
  CGAL::Bbox_3 box;            // of `points`
  double diagonal = 0;         // of the first join's rounded points: the cleaning's tolerance follows it
  bool usable = false;         // false where the far faces kept a bad triangle or a self-intersection
  MeshArrays far;              // the far faces, cleaned: the first vertices and faces of each result
  // The fixed part of each call's mesh: the near faces' vertices (outside vertices), then the
  // far vertices of the far faces around them; the near faces, then those far faces.
  std::vector<double> near_points;
  std::vector<char> near_moved, near_frozen;
  std::vector<const ExactPoint*> near_exact;  // null for a far vertex
  std::vector<Index> near_triangles;
  std::size_t n_near_faces = 0;
  std::vector<Index> near_of;  // outside vertex -> its index there (-1: not a near face's)
  std::vector<Index> far_of;   // index there -> far vertex (-1: none)
};

struct ExactOutside::Impl {
  ExactMesh mesh;             // open along the cut (closed where the solid misses the box)
  std::vector<CutPoint> cut;  // its border vertices, by exact position (CGAL::compare_xyz)
  std::array<double, 3> lo{}, hi{};
  mutable std::mutex kept_lock;
  mutable KeptArrays kept;
};

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Vertex = ExactMesh::Vertex_index;

struct Box {
  std::array<double, 3> lo, hi;
};

// Whether coordinate d of p is x, exactly: decided on the point's interval where it excludes x
// (p[d] would build a lazy number a call: most of the join's time), else on its exact value.
bool coordinate_is(const ExactPoint& p, int d, double x) {
  const auto& interval = p.approx()[d];
  if (interval.inf() > x || interval.sup() < x) return false;
  return p.exact()[d] == x;
}

// Whether p lies in one of the box's six planes.
bool on_a_plane(const ExactPoint& p, const Box& box) {
  for (int d = 0; d < 3; ++d)
    if (coordinate_is(p, d, box.lo[d]) || coordinate_is(p, d, box.hi[d])) return true;
  return false;
}

// Whether face f lies in one of the box's planes: all three corners in the same one. No face of
// a cut solid does but the box's own (its vertices are off the planes), so these are the caps.
bool in_a_plane(const ExactMesh& m, ExactMesh::Face_index f, const Box& box) {
  const auto h = m.halfedge(f);
  const ExactPoint &a = m.point(m.source(h)), &b = m.point(m.target(h)), &c = m.point(m.target(m.next(h)));
  for (int d = 0; d < 3; ++d)
    for (const double plane : {box.lo[d], box.hi[d]})
      if (coordinate_is(a, d, plane) && coordinate_is(b, d, plane) && coordinate_is(c, d, plane)) return true;
  return false;
}

// The box as 12 outward triangles; corner i at (x, y, z) = (lo or hi by bits 0, 1, 2 of i).
ExactMesh box_mesh(const Box& box) {
  ExactMesh m;
  std::array<Vertex, 8> corner;
  for (int i = 0; i < 8; ++i)
    corner[i] = m.add_vertex(
        ExactPoint(i & 1 ? box.hi[0] : box.lo[0], i & 2 ? box.hi[1] : box.lo[1], i & 4 ? box.hi[2] : box.lo[2]));
  constexpr int kFaces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  for (const auto& f : kFaces) m.add_face(corner[f[0]], corner[f[1]], corner[f[2]]);
  return m;
}

ExactSolid solid_of_mesh(ExactMesh mesh) {
  std::vector<ExactMesh> shells;
  shells.push_back(std::move(mesh));
  return ExactSolid(solid_of(std::move(shells), Engine::Corefine));
}

bool before(const CutPoint& a, const ExactPoint& b) { return CGAL::compare_xyz(a.point, b) == CGAL::SMALLER; }

// Whether a and b share one lazy point (a copy of a mesh shares its points): the generic
// CGAL::identical compares addresses, so the handles are compared as handles.
bool same_point(const ExactPoint& a, const ExactPoint& b) {
  return static_cast<const CGAL::Handle&>(a).identical(static_cast<const CGAL::Handle&>(b));
}

CGAL::Bbox_3 widened(const CGAL::Bbox_3& b, double by) {
  return CGAL::Bbox_3(b.xmin() - by, b.ymin() - by, b.zmin() - by, b.xmax() + by, b.ymax() + by, b.zmax() + by);
}

// The box of triangle t (3 indices into `points`, 3 coordinates a point).
CGAL::Bbox_3 triangle_box(const std::vector<double>& points, const Index* t) {
  return point_box(&points[3 * t[0]]) + point_box(&points[3 * t[1]]) + point_box(&points[3 * t[2]]);
}

// The outside part's points rounded (once; they were made exact by the cut, so in parallel).
void round_outside(const ExactMesh& out, KeptArrays& kept) {
  const std::size_t n = out.num_vertices();
  kept.points.resize(3 * n);
  kept.moved.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      kept.moved[v] = round_point(out.point(Vertex(v)), &kept.points[3 * v]);
  });
  for (std::size_t v = 0; v < n; ++v) kept.box += point_box(&kept.points[3 * v]);
}

// Fills the rest of `kept` for joins whose rounded points have this bounding-box diagonal
// (see KeptArrays). O(n log n) for the outside part's n faces.
void prepare(const ExactMesh& out, const Box& cut_box, KeptArrays& kept, double diagonal) {
  kept.prepared = true;
  kept.diagonal = diagonal;
  const double tolerance = kSliverTolerance * diagonal;
  const std::size_t n = out.num_vertices();
  std::vector<Index> triangles;
  triangles.reserve(3 * out.number_of_faces());
  for (const auto f : out.faces())
    for (const Vertex v : CGAL::vertices_around_face(out.halfedge(f), out)) triangles.push_back(Index(v));
  // Near: the faces that meet the box by the tolerance and float32's rounding (what the faces a
  // join adds may touch once rounded), grown as the cleaning needs.
  const CGAL::Bbox_3 cut(cut_box.lo[0], cut_box.lo[1], cut_box.lo[2], cut_box.hi[0], cut_box.hi[1], cut_box.hi[2]);
  double largest = 0;
  for (int d = 0; d < 3; ++d)
    largest = std::max({largest, std::abs((kept.box + cut).min(d)), std::abs((kept.box + cut).max(d))});
  const double reach = tolerance + 0x1p-22 * largest;
  std::vector<char> seed(out.number_of_faces());
  const CGAL::Bbox_3 near_cut = widened(cut, reach);
  for (std::size_t f = 0; f < seed.size(); ++f)
    seed[f] = CGAL::do_overlap(triangle_box(kept.points, &triangles[3 * f]), near_cut);
  std::vector<char> near;
  try {
    near = cleaning_part(kept.points, triangles, tolerance, std::move(seed));
  } catch (const InvalidInput&) {
    return;  // not an oriented 2-manifold as rounded: each join is rounded and cleaned in full
  }
  std::vector<char> in_near(n, 0), in_far(n, 0);
  for (std::size_t f = 0; f < near.size(); ++f)
    for (int c = 0; c < 3; ++c) (near[f] ? in_near : in_far)[triangles[3 * f + c]] = 1;
  auto shared = [&](Index v) { return in_near[v] && in_far[v]; };
  // The far faces, their border to the near ones frozen, cleaned from canonical order.
  std::vector<Index> far_index(n, -1), far_vertex, far_triangles;
  std::vector<double> far_points;
  std::vector<char> far_moved, far_frozen;
  for (std::size_t f = 0; f < near.size(); ++f) {
    if (near[f]) continue;
    for (int c = 0; c < 3; ++c) {
      const Index v = triangles[3 * f + c];
      if (far_index[v] < 0) {
        far_index[v] = Index(far_vertex.size());
        far_vertex.push_back(v);
        far_points.insert(far_points.end(), &kept.points[3 * v], &kept.points[3 * v] + 3);
      }
      far_triangles.push_back(far_index[v]);
    }
  }
  const std::vector<Index> old = canonical_order(far_points, far_triangles, [&](Index a, Index b) {
    return CGAL::compare_xyz(out.point(Vertex(far_vertex[a])), out.point(Vertex(far_vertex[b]))) == CGAL::SMALLER;
  });
  for (const Index o : old) far_moved.push_back(kept.moved[far_vertex[o]]), far_frozen.push_back(shared(far_vertex[o]));
  CleanPart far_part{far_frozen, {}, {}};
  kept.far.clean = clean_rounded(far_points, far_triangles, tolerance, /*verify=*/true, far_moved, &far_part);
  // Where the far faces keep a bad triangle or a self-intersection, or could not be cleaned, the
  // whole join's cleaning may do better: each join is then rounded and cleaned in full.
  if (!far_part.cleaned || kept.far.clean.remaining > 0 || kept.far.clean.intersecting) return;
  std::vector<Index> far_of_outside(n, -1);
  for (std::size_t i = 0; i < far_part.vertex_origin.size(); ++i) {
    const Index v = far_vertex[old[far_part.vertex_origin[i]]];
    if (shared(v)) far_of_outside[v] = Index(i);
  }
  // The fixed part of each call's mesh: the near faces, then the far faces that meet their box.
  kept.near_of.assign(n, -1);
  CGAL::Bbox_3 near_box = cut;
  for (std::size_t f = 0; f < near.size(); ++f) {
    if (!near[f]) continue;
    for (int c = 0; c < 3; ++c) {
      const Index v = triangles[3 * f + c];
      if (kept.near_of[v] < 0) {
        kept.near_of[v] = Index(kept.near_moved.size());
        kept.near_points.insert(kept.near_points.end(), &kept.points[3 * v], &kept.points[3 * v] + 3);
        kept.near_moved.push_back(kept.moved[v]);
        kept.near_frozen.push_back(shared(v));
        kept.near_exact.push_back(&out.point(Vertex(v)));
        kept.far_of.push_back(far_of_outside[v]);
        near_box += point_box(&kept.points[3 * v]);
      }
      kept.near_triangles.push_back(kept.near_of[v]);
    }
  }
  kept.n_near_faces = kept.near_triangles.size() / 3;
  near_box = widened(near_box, reach);
  const std::vector<double>& fp = far_points;
  std::vector<Index> near_of_far(fp.size() / 3, -1);
  for (std::size_t v = 0; v < n; ++v)
    if (far_of_outside[v] >= 0) near_of_far[far_of_outside[v]] = kept.near_of[v];
  for (std::size_t t = 0; t + 2 < far_triangles.size(); t += 3) {
    if (!CGAL::do_overlap(triangle_box(fp, &far_triangles[t]), near_box)) continue;
    for (int c = 0; c < 3; ++c) {
      const Index v = far_triangles[t + c];
      if (near_of_far[v] < 0) {
        near_of_far[v] = Index(kept.near_moved.size());
        kept.near_points.insert(kept.near_points.end(), &fp[3 * v], &fp[3 * v] + 3);
        kept.near_moved.push_back(1);  // tested as float64 wherever it is
        kept.near_frozen.push_back(1);
        kept.near_exact.push_back(nullptr);
        kept.far_of.push_back(v);
      }
      kept.near_triangles.push_back(near_of_far[v]);
    }
  }
  kept.far.points = std::move(far_points);
  for (std::size_t t = 0; t + 2 < far_triangles.size(); t += 3)
    append_face(kept.far.faces, std::array<Index, 3>{far_triangles[t], far_triangles[t + 1], far_triangles[t + 2]});
  kept.usable = true;
}

}  // namespace

std::pair<ExactSolid, ExactOutside> ExactSolid::cut(const double* lo, const double* hi) const {
  const Box box{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
  for (int d = 0; d < 3; ++d)
    if (!(std::isfinite(lo[d]) && std::isfinite(hi[d]) && lo[d] < hi[d]))
      throw InvalidInput("cut: the box must have finite corners with lo < hi on every axis");
  auto kept = std::make_shared<ExactOutside::Impl>();
  kept->lo = box.lo;
  kept->hi = box.hi;
  if (is_empty()) return {ExactSolid(), ExactOutside(std::move(kept))};
  if (impl_->shells.size() != 1 || !impl_->soup_triangles.empty())
    throw InvalidInput("cut: the solid is not held as one closed 2-manifold mesh");
  const ExactMesh& shell = impl_->shells[0];
  for (const Vertex v : shell.vertices())
    if (on_a_plane(shell.point(v), box))
      throw InvalidInput("cut: a plane of the box passes through vertex " + std::to_string(std::size_t(v)) +
                         " of the solid");
  ExactMesh solid = shell, cutter = box_mesh(box), inside, outside;
  std::array<boost::optional<ExactMesh*>, 4> wanted;  // union, intersection, solid − box, box − solid
  wanted[1] = &inside;
  wanted[2] = &outside;
  const std::array<bool, 4> built = PMP::corefine_and_compute_boolean_operations(solid, cutter, wanted);
  if (!built[1] || !built[2])
    throw InvalidInput("cut: corefinement refused the cut (a result would not be 2-manifold)");
  // solid − box is closed by the box's faces where the solid covers them; without those caps
  // it is the boundary outside the box, open along the cut.
  std::vector<ExactMesh::Face_index> caps;
  for (const auto f : outside.faces())
    if (in_a_plane(outside, f, box)) caps.push_back(f);
  for (const auto f : caps) CGAL::Euler::remove_face(outside.halfedge(f), outside);
  outside.collect_garbage();
  // The cut's points are constructions: computed exactly once here, so that the Booleans and
  // the join that follow decide on tight intervals (as corefine's for_chaining).
  for (ExactMesh* m : {&inside, &outside})
    for (const Vertex v : m->vertices()) CGAL::exact(m->point(v));
  kept->mesh = std::move(outside);
  const ExactMesh& out = kept->mesh;
  for (const auto h : out.halfedges()) {
    if (!out.is_border(h)) continue;
    std::size_t faces = 0;
    for (const auto f : CGAL::faces_around_target(h, out)) faces += f != ExactMesh::null_face();
    kept->cut.push_back({out.point(out.target(h)), out.target(h), faces});
  }
  std::sort(kept->cut.begin(), kept->cut.end(),
            [](const CutPoint& a, const CutPoint& b) { return before(a, b.point); });
  return {solid_of_mesh(std::move(inside)), ExactOutside(std::move(kept))};
}

ExactSolid ExactOutside::rejoined(const ExactSolid& inside) const {
  const ExactSolid::Impl& in = inside.impl();
  if (in.shells.size() > 1 || !in.soup_triangles.empty())
    throw InvalidInput("rejoin: the inside part is not one closed 2-manifold mesh");
  const Box box{impl_->lo, impl_->hi};
  ExactMesh joined = impl_->mesh;
  std::map<Vertex, std::size_t> faces_at;  // of the cut's points and the added vertices, once joined
  for (const CutPoint& c : impl_->cut) faces_at[c.vertex] = c.faces;
  if (!in.shells.empty()) {
    const ExactMesh& m = in.shells[0];
    std::vector<Vertex> to(m.num_vertices(), ExactMesh::null_vertex());  // num_vertices counts removed ones too
    for (const auto f : m.faces()) {
      if (in_a_plane(m, f, box)) continue;  // a cap: the outside part covers it
      std::array<Vertex, 3> corners;
      int k = 0;
      for (const Vertex v : CGAL::vertices_around_face(m.halfedge(f), m)) {
        Vertex& t = to[std::size_t(v)];
        if (t == ExactMesh::null_vertex()) {
          const ExactPoint& p = m.point(v);
          if (on_a_plane(p, box)) {
            const auto found = std::lower_bound(impl_->cut.begin(), impl_->cut.end(), p, before);
            if (found == impl_->cut.end() || CGAL::compare_xyz(found->point, p) != CGAL::EQUAL)
              throw InvalidInput("rejoin: the inside part meets the box's faces off the cut");
            t = found->vertex;
          } else {
            t = joined.add_vertex(p);
          }
        }
        corners[k++] = t;
      }
      if (joined.add_face(corners[0], corners[1], corners[2]) == ExactMesh::null_face())
        throw InvalidInput("rejoin: the inside part's faces do not fit the outside part's along the cut");
      for (const Vertex c : corners) ++faces_at[c];
    }
  }
  // Every halfedge the join made or closed ends at a cut point or an added vertex, so the mesh
  // is closed and 2-manifold where each of those has one fan holding all its faces (add_face
  // lets fans meet at a point) and no border halfedge; the outside part's other vertices are as
  // they were. O((s + m) log(s + m)) for s cut points and m added faces.
  bool closed = true;
  for (const auto& [v, faces] : faces_at) {
    std::size_t fan = 0;
    for (const auto f : CGAL::faces_around_target(joined.halfedge(v), joined)) {
      closed = closed && f != ExactMesh::null_face();
      ++fan;
    }
    closed = closed && fan == faces;
  }
  if (!closed) throw InvalidInput("rejoin: the inside part does not close the cut into one 2-manifold mesh");
  return solid_of_mesh(std::move(joined));
}

MeshArrays ExactOutside::arrays_of(const ExactSolid& joined) const {
  const ExactMesh& out = impl_->mesh;
  if (out.number_of_faces() == 0) return joined.to_arrays(true);  // all of the solid is in the box
  const ExactSolid::Impl& j = joined.impl();
  const std::size_t n_out = out.num_vertices(), faces_out = out.num_faces();
  bool is_join = j.shells.size() == 1 && j.soup_triangles.empty() && j.shells[0].num_vertices() >= n_out &&
                 j.shells[0].num_faces() >= faces_out;
  for (std::size_t v = 0; is_join && v < n_out; ++v)
    is_join = same_point(j.shells[0].point(Vertex(v)), out.point(Vertex(v)));
  if (!is_join) throw InvalidInput("arrays_of: the solid is not a join of this outside part");
  const ExactMesh& m = j.shells[0];
  // The join's vertices after the outside part's are those it added (see rejoined).
  const std::size_t n_added = m.num_vertices() - n_out;
  std::vector<double> added(3 * n_added);
  std::vector<char> added_moved(n_added);
  for (std::size_t a = 0; a < n_added; ++a) added_moved[a] = round_point(m.point(Vertex(n_out + a)), &added[3 * a]);
  const KeptArrays& kept = impl_->kept;
  {
    const std::lock_guard<std::mutex> lock(impl_->kept_lock);
    if (!kept.prepared) round_outside(out, impl_->kept);
    CGAL::Bbox_3 box = kept.box;
    for (std::size_t a = 0; a < n_added; ++a) box += point_box(&added[3 * a]);
    const double diagonal = diagonal_of(box);
    if (!kept.prepared) prepare(out, Box{impl_->lo, impl_->hi}, impl_->kept, diagonal);
    if (!kept.usable || diagonal != kept.diagonal) return joined.to_arrays(true);
  }
  // This call's mesh: the kept near part, the added vertices and the faces the join added.
  const Index first_added = Index(kept.near_moved.size());
  std::vector<double> points = kept.near_points;
  points.insert(points.end(), added.begin(), added.end());
  std::vector<char> moved = kept.near_moved, frozen = kept.near_frozen;
  moved.insert(moved.end(), added_moved.begin(), added_moved.end());
  frozen.resize(frozen.size() + n_added, 0);
  std::vector<Index> triangles = kept.near_triangles;
  for (const auto f : m.faces()) {
    if (std::size_t(f) < faces_out) continue;
    for (const Vertex v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      const Index local =
          std::size_t(v) < n_out ? kept.near_of[std::size_t(v)] : first_added + Index(std::size_t(v) - n_out);
      if (local < 0) return joined.to_arrays(true);  // a face added at a far vertex: clean it all
      triangles.push_back(local);
    }
  }
  auto exact = [&](Index v) {
    return v < first_added ? kept.near_exact[v] : &m.point(Vertex(n_out + (v - first_added)));
  };
  std::vector<Index> face_order;
  const std::vector<Index> old = canonical_order(
      points, triangles,
      [&](Index a, Index b) {
        const ExactPoint *p = exact(a), *q = exact(b);
        return p && q ? CGAL::compare_xyz(*p, *q) == CGAL::SMALLER : p && !q;
      },
      &face_order);
  CleanPart part;
  std::vector<char> moved_now;
  for (const Index o : old) moved_now.push_back(moved[o]), part.frozen.push_back(frozen[o]);
  const CleanReport near = clean_rounded(points, triangles, kSliverTolerance * kept.diagonal, true, moved_now, &part);
  // A bad triangle left or a self-intersection: the whole join's cleaning may do better.
  if (!part.cleaned || near.remaining > 0 || near.intersecting) return joined.to_arrays(true);
  // The kept far faces, then this call's faces but the far ones it held (frozen: as kept).
  MeshArrays result;
  result.points = kept.far.points;
  result.faces = kept.far.faces;
  std::vector<Index> index(part.vertex_origin.size());
  for (std::size_t i = 0; i < index.size(); ++i) {
    const Index local = old[part.vertex_origin[i]];
    const Index far = local < first_added ? kept.far_of[local] : -1;
    if (far >= 0) {
      index[i] = far;
    } else {
      index[i] = Index(result.points.size() / 3);
      result.points.insert(result.points.end(), &points[3 * i], &points[3 * i] + 3);
    }
  }
  const std::size_t fixed_faces = kept.near_triangles.size() / 3;
  for (std::size_t t = 0; t < part.face_origin.size(); ++t) {
    const Index f = face_order[part.face_origin[t]];
    if (std::size_t(f) >= kept.n_near_faces && std::size_t(f) < fixed_faces) continue;
    append_face(result.faces, std::array<Index, 3>{triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]},
                [&](Index v) { return index[v]; });
  }
  canonical_order(result);
  result.clean.collapses = kept.far.clean.collapses + near.collapses;
  result.clean.flips = kept.far.clean.flips + near.flips;
  return result;
}

std::size_t ExactOutside::n_faces() const { return impl_->mesh.number_of_faces(); }

}  // namespace shapekit::csg
