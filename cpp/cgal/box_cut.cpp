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
#include <string>
#include <vector>

#include "exact.hpp"
#include "shapekit/error.hpp"

namespace shapekit::csg {

// A point of the cut: where the inside part's faces must meet the outside part.
struct CutPoint {
  ExactPoint point;
  ExactMesh::Vertex_index vertex;
  std::size_t faces;  // of the outside part around it (one fan: it lies inside an edge of the solid)
};

struct ExactOutside::Impl {
  ExactMesh mesh;             // open along the cut (closed where the solid misses the box)
  std::vector<CutPoint> cut;  // its border vertices, by exact position (CGAL::compare_xyz)
  std::array<double, 3> lo{}, hi{};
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

std::size_t ExactOutside::n_faces() const { return impl_->mesh.number_of_faces(); }

}  // namespace shapekit::csg
