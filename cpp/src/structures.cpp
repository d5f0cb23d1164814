#include "shapekit/structures.hpp"

#include <OpenMesh/Tools/Utils/StripifierT.hh>
#ifndef OPENMESH_STRIPIFIERT_C  // the header pulls in its implementation when OM_INCLUDE_TEMPLATES is set
#include <OpenMesh/Tools/Utils/StripifierT_impl.hh>
#endif
#include <algorithm>
#include <memory>
#include <queue>
#include <string>
#include <tbb/parallel_for.h>

#include "shapekit/error.hpp"

namespace shapekit {
namespace {

using VH = PolyMesh::VertexHandle;
using HH = PolyMesh::HalfedgeHandle;
using FH = PolyMesh::FaceHandle;

// The half-edge leaving each corner of the stored faces (corner c -> corner c + 1), in the
// faces' CSR layout. Every face's corners are distinct vertices, so each corner has exactly one.
std::vector<Index> corner_halfedges(const HalfEdgeMesh& mesh) {
  const PolyMesh& pm = mesh.polymesh();
  const Csr& faces = mesh.faces();
  std::vector<Index> out(faces.indices.size());
  tbb::parallel_for(std::size_t{0}, faces.n_rows(), [&](std::size_t f) {
    const Index first = faces.offsets[f], last = faces.offsets[f + 1];
    HH h = pm.halfedge_handle(FH(static_cast<int>(f)));
    const VH v0(faces.indices[first]);
    while (pm.from_vertex_handle(h) != v0) h = pm.next_halfedge_handle(h);
    for (Index c = first; c < last; ++c) {
      out[c] = h.idx();
      h = pm.next_halfedge_handle(h);
    }
  });
  return out;
}

// For every half-edge, the corner it leaves (-1 for boundary half-edges).
std::vector<Index> halfedge_corners(const HalfEdgeMesh& mesh, const std::vector<Index>& corner_halfedge) {
  std::vector<Index> out(mesh.n_halfedges(), -1);
  for (std::size_t c = 0; c < corner_halfedge.size(); ++c) out[corner_halfedge[c]] = static_cast<Index>(c);
  return out;
}

bool all_triangles(const Csr& faces) {
  for (std::size_t f = 0; f < faces.n_rows(); ++f)
    if (faces.offsets[f + 1] - faces.offsets[f] != 3) return false;
  return true;
}

// A triangle mesh to run the strip and fan algorithms on: the mesh itself, or for polygon
// meshes a half-edge mesh built from its fan triangulation (whose vertices are the mesh's
// vertices, plus copies should a diagonal coincide with an existing edge).
struct TriangleMesh {
  const HalfEdgeMesh* mesh = nullptr;
  std::unique_ptr<HalfEdgeMesh> owned;

  explicit TriangleMesh(const HalfEdgeMesh& source) {
    if (all_triangles(source.faces())) {
      mesh = &source;
      return;
    }
    const Triangulation t = fan_triangulation(source.faces());
    std::vector<Index> offsets(t.face_of_triangle.size() + 1);
    for (std::size_t i = 0; i < offsets.size(); ++i) offsets[i] = static_cast<Index>(3 * i);
    owned = std::make_unique<HalfEdgeMesh>(source.points(), source.n_vertices(),
                                           FaceListView(offsets.data(), t.triangles.data(), t.face_of_triangle.size()));
    mesh = owned.get();
  }
  // The source mesh's vertex for a vertex of the triangle mesh.
  Index vertex(Index v) const { return owned ? owned->stored_vertex(v) : v; }
};

}  // namespace

Triangulation fan_triangulation(const Csr& faces) {
  Triangulation out;
  std::size_t n = 0;
  for (std::size_t f = 0; f < faces.n_rows(); ++f) n += faces.offsets[f + 1] - faces.offsets[f] - 2;
  out.triangles.reserve(3 * n);
  out.face_of_triangle.reserve(n);
  for (std::size_t f = 0; f < faces.n_rows(); ++f) {
    const Index first = faces.offsets[f], last = faces.offsets[f + 1];
    for (Index c = first + 1; c + 1 < last; ++c) {
      out.triangles.insert(out.triangles.end(), {faces.indices[first], faces.indices[c], faces.indices[c + 1]});
      out.face_of_triangle.push_back(static_cast<Index>(f));
    }
  }
  return out;
}

TriangleSoup triangle_soup(const HalfEdgeMesh& mesh) {
  TriangleSoup out;
  const Csr& faces = mesh.faces();
  const double* xyz = mesh.points();
  std::vector<Index> corners;
  if (all_triangles(faces)) {
    corners = faces.indices;
  } else {
    Triangulation t = fan_triangulation(faces);
    corners = std::move(t.triangles);
    out.face_of_triangle = std::move(t.face_of_triangle);
  }
  out.corners.resize(3 * corners.size());
  tbb::parallel_for(std::size_t{0}, corners.size(), [&](std::size_t c) {
    const double* p = xyz + 3 * static_cast<std::size_t>(corners[c]);
    std::copy(p, p + 3, out.corners.begin() + 3 * c);
  });
  return out;
}

std::vector<Index> face_neighbors(const HalfEdgeMesh& mesh) {
  const PolyMesh& pm = mesh.polymesh();
  const Csr& faces = mesh.faces();
  const std::vector<Index> corner_halfedge = corner_halfedges(mesh);
  std::vector<Index> out(corner_halfedge.size());
  tbb::parallel_for(std::size_t{0}, faces.n_rows(), [&](std::size_t f) {
    const Index first = faces.offsets[f], last = faces.offsets[f + 1];
    for (Index c = first; c < last; ++c) {
      // The side opposite corner c (of a triangle) is the one leaving the next corner.
      const Index side = c + 1 < last ? c + 1 : first;
      out[c] = pm.face_handle(pm.opposite_halfedge_handle(HH(corner_halfedge[side]))).idx();
    }
  });
  return out;
}

std::vector<Index> vertex_first_faces(const HalfEdgeMesh& mesh) {
  const Csr& faces = mesh.faces();
  std::vector<Index> out(mesh.n_vertices(), -1);
  // Faces in decreasing order, so that the smallest face at each vertex is written last.
  for (std::size_t f = faces.n_rows(); f-- > 0;)
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) out[faces.indices[c]] = static_cast<Index>(f);
  return out;
}

WingedEdge winged_edge(const HalfEdgeMesh& mesh) {
  const PolyMesh& pm = mesh.polymesh();
  WingedEdge out;
  const std::size_t n_edges = mesh.n_edges();
  out.edges.resize(WingedEdge::Width * n_edges);
  tbb::parallel_for(std::size_t{0}, n_edges, [&](std::size_t e) {
    Index* row = out.edges.data() + WingedEdge::Width * e;
    const HH left(static_cast<int>(2 * e)), right(static_cast<int>(2 * e + 1));
    row[WingedEdge::Start] = pm.from_vertex_handle(left).idx();
    row[WingedEdge::End] = pm.to_vertex_handle(left).idx();
    const FH fl = pm.face_handle(left), fr = pm.face_handle(right);
    row[WingedEdge::FaceLeft] = fl.idx();
    row[WingedEdge::FaceRight] = fr.idx();
    row[WingedEdge::LeftPrev] = fl.is_valid() ? pm.prev_halfedge_handle(left).idx() / 2 : -1;
    row[WingedEdge::LeftNext] = fl.is_valid() ? pm.next_halfedge_handle(left).idx() / 2 : -1;
    row[WingedEdge::RightPrev] = fr.is_valid() ? pm.prev_halfedge_handle(right).idx() / 2 : -1;
    row[WingedEdge::RightNext] = fr.is_valid() ? pm.next_halfedge_handle(right).idx() / 2 : -1;
  });
  out.vertex_edge.resize(mesh.n_vertices());
  for (std::size_t v = 0; v < out.vertex_edge.size(); ++v) {
    const HH h = pm.halfedge_handle(VH(static_cast<int>(v)));
    out.vertex_edge[v] = h.is_valid() ? h.idx() / 2 : -1;
  }
  const std::vector<Index> corner_halfedge = corner_halfedges(mesh);
  const Csr& faces = mesh.faces();
  out.face_edge.resize(faces.n_rows());
  for (std::size_t f = 0; f < faces.n_rows(); ++f) out.face_edge[f] = corner_halfedge[faces.offsets[f]] / 2;
  return out;
}

namespace {
// InvalidInput naming the first face without `corners` corners.
void require_face_size(const Csr& faces, Index corners, const std::string& needs, const std::string& hint) {
  for (std::size_t f = 0; f < faces.n_rows(); ++f) {
    const Index size = faces.offsets[f + 1] - faces.offsets[f];
    if (size != corners)
      throw InvalidInput(needs + ", but face " + std::to_string(f) + " has " + std::to_string(size) + " corners" +
                         hint);
  }
}

// The primal quarter-edge of half-edge h: edge h / 2, r = 0 for 2e and 2 for 2e + 1.
Index quarter(HH h) { return 4 * (h.idx() / 2) + 2 * (h.idx() % 2); }
Index rot3(Index q) { return 4 * (q / 4) + (q % 4 + 3) % 4; }
}  // namespace

QuadEdge quad_edge(const HalfEdgeMesh& mesh) {
  const PolyMesh& pm = mesh.polymesh();
  const std::size_t n_edges = mesh.n_edges();
  QuadEdge out;
  out.onext.resize(4 * n_edges);
  out.data.resize(4 * n_edges);
  tbb::parallel_for(std::size_t{0}, n_edges, [&](std::size_t e) {
    for (int side = 0; side < 2; ++side) {
      const HH h(static_cast<int>(2 * e + side)), twin = pm.opposite_halfedge_handle(h);
      const Index q = static_cast<Index>(4 * e + 2 * side);
      // Counter-clockwise around the origin: OpenMesh's ccw rotation, opposite(prev(h)); the
      // boundary loops are linked like faces, so this holds at boundary vertices too.
      out.onext[q] = quarter(pm.opposite_halfedge_handle(pm.prev_halfedge_handle(h)));
      out.data[q] = pm.from_vertex_handle(h).idx();
      // rot(q) leaves the face on q's right (twin's face). Guibas-Stolfi: rot(q).onext =
      // rot^3(q.oprev), and q.oprev (clockwise around the origin) is next(opposite(h)).
      out.onext[q + 1] = rot3(quarter(pm.next_halfedge_handle(twin)));
      out.data[q + 1] = pm.face_handle(twin).idx();
    }
  });
  out.vertex_edge.resize(mesh.n_vertices());
  for (std::size_t v = 0; v < out.vertex_edge.size(); ++v) {
    const HH h = pm.halfedge_handle(VH(static_cast<int>(v)));
    out.vertex_edge[v] = h.is_valid() ? quarter(h) : -1;
  }
  const std::vector<Index> corner_halfedge = corner_halfedges(mesh);
  const Csr& faces = mesh.faces();
  out.face_edge.resize(faces.n_rows());
  for (std::size_t f = 0; f < faces.n_rows(); ++f) out.face_edge[f] = quarter(HH(corner_halfedge[faces.offsets[f]]));
  return out;
}

Csr quad_strips(const HalfEdgeMesh& mesh) {
  const Csr& faces = mesh.faces();
  require_face_size(faces, 4, "quad strips need a quad mesh", "");
  const PolyMesh& pm = mesh.polymesh();
  const std::vector<Index> corner_halfedge = corner_halfedges(mesh);
  std::vector<char> used(faces.n_rows(), 0);
  const auto open = [&](HH h) {
    const FH f = pm.face_handle(h);
    return f.is_valid() && !used[f.idx()];
  };
  Csr out;
  std::vector<HH> strip;  // per quad of the strip, its entry side (shared with the previous quad)
  for (std::size_t seed = 0; seed < faces.n_rows(); ++seed) {
    if (used[seed]) continue;
    used[seed] = 1;
    // Backwards: across the seed's entry side, the previous quad leaves through the twin, so
    // its own entry side is two steps further round it.
    std::vector<HH> before;
    HH entry(corner_halfedge[faces.offsets[seed]]);
    for (HH h = pm.opposite_halfedge_handle(entry); open(h); h = pm.opposite_halfedge_handle(entry)) {
      used[pm.face_handle(h).idx()] = 1;
      entry = pm.next_halfedge_handle(pm.next_halfedge_handle(h));
      before.push_back(entry);
    }
    strip.assign(before.rbegin(), before.rend());
    strip.push_back(HH(corner_halfedge[faces.offsets[seed]]));
    // Forwards: out through the side opposite the entry, into the next quad by the twin.
    for (HH h = pm.opposite_halfedge_handle(pm.next_halfedge_handle(pm.next_halfedge_handle(strip.back()))); open(h);
         h = pm.opposite_halfedge_handle(pm.next_halfedge_handle(pm.next_halfedge_handle(strip.back())))) {
      used[pm.face_handle(h).idx()] = 1;
      strip.push_back(h);
    }
    out.indices.push_back(pm.from_vertex_handle(strip.front()).idx());
    out.indices.push_back(pm.to_vertex_handle(strip.front()).idx());
    for (const HH h : strip) {  // each quad's exit rung, from its fourth corner to its third
      const HH exit = pm.next_halfedge_handle(pm.next_halfedge_handle(h));
      out.indices.push_back(pm.to_vertex_handle(exit).idx());
      out.indices.push_back(pm.from_vertex_handle(exit).idx());
    }
    out.offsets.push_back(static_cast<Index>(out.indices.size()));
  }
  return out;
}

CornerTable corner_table(const HalfEdgeMesh& mesh) {
  const Csr& faces = mesh.faces();
  require_face_size(faces, 3, "the corner table needs a triangle mesh", " (triangulate the mesh first)");
  const PolyMesh& pm = mesh.polymesh();
  CornerTable out;
  out.V = faces.indices;
  const std::vector<Index> corner_halfedge = corner_halfedges(mesh);
  const std::vector<Index> halfedge_corner = halfedge_corners(mesh, corner_halfedge);
  out.O.resize(out.V.size());
  tbb::parallel_for(std::size_t{0}, out.V.size(), [&](std::size_t c) {
    const Index next = static_cast<Index>(3 * (c / 3) + (c + 1) % 3);
    // The edge facing c runs next(c) -> prev(c); across it, the twin leaves the corner at prev(c),
    // and the corner after that one's next is the opposite corner.
    const Index twin_corner = halfedge_corner[pm.opposite_halfedge_handle(HH(corner_halfedge[next])).idx()];
    out.O[c] = twin_corner < 0 ? -1 : 3 * (twin_corner / 3) + (twin_corner + 2) % 3;
  });
  return out;
}

Csr triangle_strips(const HalfEdgeMesh& mesh) {
  const TriangleMesh tri(mesh);
  // The stripifier adds (and removes) properties and requests face status: run it on a copy so
  // that the caller's mesh is never written to.
  PolyMesh work = tri.mesh->polymesh();
  OpenMesh::StripifierT<PolyMesh> stripifier(work);
  stripifier.stripify();
  Csr out;
  out.offsets.reserve(stripifier.n_strips() + 1);
  for (auto s = stripifier.begin(); s != stripifier.end(); ++s) {
    for (const auto v : *s) out.indices.push_back(tri.vertex(static_cast<Index>(v)));
    out.offsets.push_back(static_cast<Index>(out.indices.size()));
  }
  return out;
}

Csr triangle_fans(const HalfEdgeMesh& mesh) {
  const TriangleMesh tri(mesh);
  const PolyMesh& pm = tri.mesh->polymesh();
  const std::size_t n_vertices = pm.n_vertices();
  std::vector<char> used(pm.n_faces(), 0);
  std::vector<Index> uncovered(n_vertices, 0);
  const Csr& faces = tri.mesh->faces();
  for (Index v : faces.indices) ++uncovered[v];

  // Max-heap on (uncovered triangles, -vertex) with lazy deletion of stale entries.
  std::priority_queue<std::pair<Index, Index>> queue;
  for (std::size_t v = 0; v < n_vertices; ++v)
    if (uncovered[v]) queue.emplace(uncovered[v], -static_cast<Index>(v));

  Csr out;
  std::vector<HH> ring;
  const auto cover = [&](FH f) {
    used[f.idx()] = 1;
    for (Index c = faces.offsets[f.idx()]; c < faces.offsets[f.idx() + 1]; ++c) {
      const Index w = faces.indices[c];
      if (--uncovered[w] > 0) queue.emplace(uncovered[w], -w);
    }
  };
  const auto open = [&](HH h) { return pm.face_handle(h).is_valid() && !used[pm.face_handle(h).idx()]; };
  while (!queue.empty()) {
    const auto [count, negative] = queue.top();
    queue.pop();
    const Index v = -negative;
    if (count != uncovered[v] || count == 0) continue;
    // The outgoing half-edges of v, counter-clockwise: slot i is the triangle left of ring[i].
    ring.clear();
    const HH start = pm.halfedge_handle(VH(v));
    HH h = start;
    do {
      ring.push_back(h);
      h = pm.ccw_rotated_halfedge_handle(h);
    } while (h != start && ring.size() <= 2 * pm.n_halfedges());
    const std::size_t k = ring.size();
    // Begin each fan at a slot whose clockwise predecessor is closed (covered or boundary); with
    // every slot open the fan is the full ring, closed back onto its first rim vertex.
    std::size_t first = 0;
    bool full = true;
    for (std::size_t i = 0; i < k; ++i)
      if (!open(ring[i])) {
        first = (i + 1) % k;
        full = false;
        break;
      }
    std::size_t i = 0;
    while (i < k) {
      const std::size_t slot = (first + i) % k;
      if (!open(ring[slot])) {
        ++i;
        continue;
      }
      out.indices.push_back(tri.vertex(v));
      out.indices.push_back(tri.vertex(pm.to_vertex_handle(ring[slot]).idx()));
      HH last = ring[slot];
      while (i < k && open(ring[(first + i) % k])) {
        last = ring[(first + i) % k];
        cover(pm.face_handle(last));
        out.indices.push_back(tri.vertex(pm.to_vertex_handle(pm.next_halfedge_handle(last)).idx()));
        ++i;
      }
      out.offsets.push_back(static_cast<Index>(out.indices.size()));
      if (full) break;
    }
  }
  return out;
}

KernelStorage kernel_storage(const HalfEdgeMesh& mesh) {
  const PolyMesh& pm = mesh.polymesh();
  KernelStorage out;
  out.vertex_item = sizeof(PolyMesh::Vertex);
  out.halfedge_item = sizeof(PolyMesh::Halfedge);
  out.edge_item = sizeof(PolyMesh::Edge);
  out.face_item = sizeof(PolyMesh::Face);
  out.connectivity_bytes =
      out.vertex_item * pm.n_vertices() + out.edge_item * pm.n_edges() + out.face_item * pm.n_faces();
  // Properties report their own size, except the unnamed per-element traits data every
  // AttribKernelT adds (empty structs for our traits, yet one byte per element in a std::vector),
  // whose I/O size is unknown: those are counted as n_elements * sizeof(the data type).
  const auto add = [&](auto begin, auto end, const char* kind, const char* data_name, std::size_t data_size) {
    for (auto p = begin; p != end; ++p) {
      if (!*p) continue;
      const OpenMesh::BaseProperty& prop = **p;
      std::string name = std::string(kind) + prop.name();
      std::size_t bytes = prop.size_of();
      if (prop.element_size() == OpenMesh::BaseProperty::UnknownSize && prop.name() == data_name) {
        bytes = prop.n_elements() * data_size;
        name = std::string(kind) + "traits data";
      } else if (bytes >= std::size_t(-1) / 2) {
        bytes = 0;
        name += " (size unknown)";
      }
      out.properties.emplace_back(name, bytes);
    }
  };
  add(pm.vprops_begin(), pm.vprops_end(), "vertex:", "<vprop>", sizeof(PolyMesh::VertexData));
  add(pm.hprops_begin(), pm.hprops_end(), "halfedge:", "<hprop>", sizeof(PolyMesh::HalfedgeData));
  add(pm.eprops_begin(), pm.eprops_end(), "edge:", "<eprop>", sizeof(PolyMesh::EdgeData));
  add(pm.fprops_begin(), pm.fprops_end(), "face:", "<fprop>", sizeof(PolyMesh::FaceData));
  add(pm.mprops_begin(), pm.mprops_end(), "mesh:", "<mprop>", 0);
  out.total_bytes = out.connectivity_bytes;
  for (const auto& p : out.properties) out.total_bytes += p.second;
  return out;
}

}  // namespace shapekit
