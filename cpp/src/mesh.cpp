#include "shapekit/mesh.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <new>
#include <numeric>
#include <string>
#include <sys/mman.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>
#include <utility>

#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"

namespace shapekit {
namespace {

using VH = PolyMesh::VertexHandle;
using HH = PolyMesh::HalfedgeHandle;
using FH = PolyMesh::FaceHandle;

// O(k^2) for small polygons, where it beats sorting; O(k log k) for large ones, so that a
// single polygon of a million corners is tested in milliseconds.
bool repeats_a_vertex(FaceListView faces, std::size_t f) {
  const Index* first = faces.indices + faces.offsets[f];
  const Index* last = faces.indices + faces.offsets[f + 1];
  if (last - first > 32) {
    std::vector<Index> sorted(first, last);
    std::sort(sorted.begin(), sorted.end());
    return std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
  }
  for (const Index* a = first; a != last; ++a)
    for (const Index* b = a + 1; b != last; ++b)
      if (*a == *b) return true;
  return false;
}

std::string list_faces(const std::vector<Index>& faces) {
  std::string text;
  const std::size_t shown = std::min<std::size_t>(faces.size(), 10);
  for (std::size_t i = 0; i < shown; ++i) text += (i ? ", " : "") + std::to_string(faces[i]);
  if (faces.size() > shown) text += ", ... (" + std::to_string(faces.size()) + " in all)";
  return text;
}

// Builds a CSR table from a per-row callback that appends the row's entries.
template <class RowFn>
Csr build_csr(std::size_t n_rows, RowFn&& row) {
  Csr out;
  out.offsets.reserve(n_rows + 1);
  for (std::size_t r = 0; r < n_rows; ++r) {
    row(r, out.indices);
    out.offsets.push_back(static_cast<Index>(out.indices.size()));
  }
  return out;
}

// One vertex per fan: corners at a stored vertex join one fan when their faces share an edge the
// half-edge structure can hold (exactly two faces, wound opposite ways along it). A vertex's
// first fan keeps its index, every further fan gets a copy, and every corner of a detached
// face gets a private copy. Fills corner_vertex and the copies' sources; O(C) for C corners.
void assign_fan_vertices(FaceListView faces, std::size_t n_vertices, const EdgeIncidence& incidence,
                         const std::vector<char>& detached, std::vector<Index>& corner_vertex,
                         std::vector<Index>& source_vertex) {
  const std::size_t n_corners = faces.n_corners();
  UnionFind fans(n_corners);
  for (std::size_t e = 0; e < incidence.n_edges(); ++e) {
    if (incidence.face_count(e) != 2) continue;
    const Index* corner = incidence.corners.indices.data() + incidence.corners.offsets[e];
    const Index c1 = corner[0], c2 = corner[1];
    const Index f1 = incidence.corner_face[c1], f2 = incidence.corner_face[c2];
    if (faces.indices[c1] == faces.indices[c2] || detached[f1] || detached[f2]) continue;
    fans.unite(c1, faces.next_corner(f2, c2));
    fans.unite(faces.next_corner(f1, c1), c2);
  }
  corner_vertex.resize(n_corners);
  source_vertex.clear();
  std::vector<Index> fan_vertex(n_corners, -1);
  std::vector<char> vertex_taken(n_vertices, 0);
  Index next_vertex = static_cast<Index>(n_vertices);
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
      const Index v = faces.indices[c];
      Index fan = detached[f] ? -1 : fans.find(c);
      if (fan >= 0 && fan_vertex[fan] >= 0) {
        corner_vertex[c] = fan_vertex[fan];
        continue;
      }
      Index assigned = v;
      if (fan < 0 || vertex_taken[v]) {
        assigned = next_vertex++;
        source_vertex.push_back(v);
      }
      vertex_taken[v] = 1;
      if (fan >= 0) fan_vertex[fan] = assigned;
      corner_vertex[c] = assigned;
    }
  }
}

// Marks the faces on edges that no half-edge structure can hold: more than two faces, or two
// faces running the same way along the edge. Returns whether any face was marked.
bool detach_faces_on_bad_edges(FaceListView faces, const EdgeIncidence& incidence, std::vector<char>& detached) {
  bool any = false;
  for (std::size_t e = 0; e < incidence.n_edges(); ++e) {
    const Index count = incidence.face_count(e);
    const Index* corner = incidence.corners.indices.data() + incidence.corners.offsets[e];
    if (count <= 1 || (count == 2 && faces.indices[corner[0]] != faces.indices[corner[1]])) continue;
    for (Index i = 0; i < count; ++i) {
      char& flag = detached[incidence.corner_face[corner[i]]];
      any |= !flag;
      flag = 1;
    }
  }
  return any;
}

// Allocator of the direct builder's per-corner scratch arrays, which are written in full before
// being read: elements are left uninitialized (no zero fill), and large arrays ask for
// transparent huge pages, since faulting in fresh 4 KiB pages is otherwise a large share of the
// build.
template <class T>
struct ScratchAllocator {
  using value_type = T;
  static constexpr std::size_t huge_page = std::size_t{2} << 20;
  ScratchAllocator() = default;
  template <class U>
  ScratchAllocator(const ScratchAllocator<U>&) {}
  static bool is_large(std::size_t n) { return n * sizeof(T) >= 4 * huge_page; }
  T* allocate(std::size_t n) {
    if (!is_large(n)) return static_cast<T*>(::operator new(n * sizeof(T)));
    const std::size_t bytes = (n * sizeof(T) + huge_page - 1) / huge_page * huge_page;
    void* p = std::aligned_alloc(huge_page, bytes);
    if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    madvise(p, bytes, MADV_HUGEPAGE);  // a hint: without it the pages are simply small
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) {
    if (is_large(n))
      std::free(p);
    else
      ::operator delete(p);
  }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const ScratchAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const ScratchAllocator<U>&) const {
    return false;
  }
};
template <class T>
using Scratch = std::vector<T, ScratchAllocator<T>>;

}  // namespace

HalfEdgeMesh::HalfEdgeMesh(const double* points, std::size_t n_vertices, FaceListView faces, NonManifoldPolicy policy,
                           BuildPath path, InputCheck check)
    : n_stored_vertices_(n_vertices) {
  if (check == InputCheck::Validate) validate_mesh({points, n_vertices, faces});
  faces_.offsets.assign(faces.offsets, faces.offsets + faces.n_faces + 1);
  if (faces.n_faces == 0) faces_.offsets.assign(1, 0);
  if (path == BuildPath::Auto && build_manifold(points, faces)) {
    built_directly_ = true;
    faces_.indices.assign(faces.indices, faces.indices + faces.n_corners());
    return;
  }
  const std::size_t n_corners = faces.n_corners();

  std::vector<char> detached(faces.n_faces, 0);
  for (std::size_t f = 0; f < faces.n_faces; ++f) detached[f] = repeats_a_vertex(faces, f);

  const EdgeIncidence stored = edge_incidence(faces, n_vertices);
  for (std::size_t e = 0; e < stored.n_edges(); ++e) {
    const Index count = stored.face_count(e);
    const Index* corner = stored.corners.indices.data() + stored.corners.offsets[e];
    if (count > 2 || (count == 2 && faces.indices[corner[0]] == faces.indices[corner[1]])) {
      split_.cut_edges.push_back(stored.vertices[2 * e]);
      split_.cut_edges.push_back(stored.vertices[2 * e + 1]);
    }
  }

  // Split into fans, then check the split mesh's own edges: where faces stay joined around
  // both ends of a bad edge (a Moebius seam, say), the split alone cannot separate them, so
  // those faces are detached and the split redone. Each round detaches more, so it ends.
  std::vector<Index> corner_vertex;
  EdgeIncidence split_incidence;
  const EdgeIncidence* incidence = &stored;
  for (;;) {
    assign_fan_vertices(faces, n_vertices, stored, detached, corner_vertex, split_.source_vertex);
    const FaceListView split_faces(faces.offsets, corner_vertex.data(), faces.n_faces);
    if (!split_.source_vertex.empty()) {
      split_incidence = edge_incidence(split_faces, n_vertices + split_.source_vertex.size());
      incidence = &split_incidence;
    }
    if (!detach_faces_on_bad_edges(split_faces, *incidence, detached)) break;
  }
  for (std::size_t f = 0; f < faces.n_faces; ++f)
    if (detached[f]) split_.detached_faces.push_back(static_cast<Index>(f));

  if (policy == NonManifoldPolicy::Raise && !split_.empty()) {
    std::vector<Index> involved = split_.detached_faces;
    for (std::size_t c = 0; c < n_corners; ++c)
      if (corner_vertex[c] >= static_cast<Index>(n_vertices)) involved.push_back(stored.corner_face[c]);
    for (std::size_t e = 0; e < stored.n_edges(); ++e) {
      const Index count = stored.face_count(e);
      const Index* corner = stored.corners.indices.data() + stored.corners.offsets[e];
      if (count > 2 || (count == 2 && faces.indices[corner[0]] == faces.indices[corner[1]]))
        for (Index i = 0; i < count; ++i) involved.push_back(stored.corner_face[corner[i]]);
    }
    std::sort(involved.begin(), involved.end());
    involved.erase(std::unique(involved.begin(), involved.end()), involved.end());
    throw NonManifoldError(
        "the mesh is not a manifold the half-edge structure can hold: " + std::to_string(split_.cut_edges.size() / 2) +
            " edges not shared by exactly two "
            "oppositely wound faces, " +
            std::to_string(split_.source_vertex.size()) +
            " vertex copies needed; faces involved: " + list_faces(involved),
        involved);
  }
  build_connectivity(points, faces, corner_vertex, *incidence);
  faces_.indices = std::move(corner_vertex);
}

// The direct builder, for input the half-edge structure holds as given: no face repeats a
// vertex, every edge has one face or two wound opposite ways, every vertex's faces form one fan.
// It pairs half-edges with a counting sort and writes OpenMesh's arrays in place, in parallel,
// yielding exactly what the general builder does (edges ordered by (lo, hi), half-edge 2e along
// the edge's first corner, a boundary vertex's outgoing half-edge its boundary one, an interior
// vertex's the one leaving its last corner). Returns false, the mesh left empty, for input that
// needs a split, which the general builder then handles. O(V + C) for C corners; each parallel
// pass polls for Ctrl-C once per chunk.
bool HalfEdgeMesh::build_manifold(const double* points, FaceListView faces) {
  using Range = tbb::blocked_range<std::size_t>;
  using Key = std::uint64_t;
  const std::size_t n_vertices = n_stored_vertices_, n_faces = faces.n_faces, n_corners = faces.n_corners();
  const Index* vertex_of = faces.indices;
  const auto bucket_of = [&](std::size_t f, Index c) {
    return std::min(vertex_of[c], vertex_of[faces.next_corner(f, c)]);
  };

  // Bucket every corner's half-edge by its smaller vertex: a counting sort over a few chunks of
  // faces, each counting and then scattering into its own slots of every bucket (no atomics:
  // they would serialize the random accesses). A bucket entry is the key (larger vertex, corner,
  // whether the half-edge leaves the smaller vertex): sorted below, the keys order the edges by
  // (lo, hi) and each edge's corners ascending, whatever order the chunks left them in.
  // One corner of each vertex is noted on the way (any one: the fan walk does not depend on it).
  std::atomic<bool> repeats{false};
  std::vector<std::atomic<Index>> some_corner(n_vertices);
  tbb::parallel_for(Range(0, n_vertices), [&](const Range& range) {
    interruption_point();
    for (std::size_t v = range.begin(); v != range.end(); ++v) some_corner[v].store(-1, std::memory_order_relaxed);
  });
  const std::size_t n_chunks = std::clamp<std::size_t>(tbb::this_task_arena::max_concurrency(), 1, 8);
  const auto chunk_faces = [&](std::size_t chunk) {
    return Range(n_faces * chunk / n_chunks, n_faces * (chunk + 1) / n_chunks);
  };
  std::vector<Index> slot(n_chunks * n_vertices, 0);  // chunk p counts bucket v in slot[p * V + v]
  tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t chunk) {
    interruption_point();
    Index* count = slot.data() + chunk * n_vertices;
    const Range range = chunk_faces(chunk);
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      if (repeats_a_vertex(faces, f)) repeats.store(true, std::memory_order_relaxed);
      for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
        ++count[bucket_of(f, c)];
        some_corner[vertex_of[c]].store(c, std::memory_order_relaxed);
      }
    }
  });
  if (repeats) return false;
  report_progress(0.25);  // of the build: the buckets, sorted edges, half-edges, fans, the rest
  std::vector<Index> bucket_start(n_vertices + 1, 0);
  for (std::size_t v = 0, position = 0; v < n_vertices; ++v) {  // each chunk's slot becomes its first position
    bucket_start[v] = static_cast<Index>(position);
    for (std::size_t chunk = 0; chunk < n_chunks; ++chunk)
      position += std::exchange(slot[chunk * n_vertices + v], static_cast<Index>(position));
    bucket_start[v + 1] = static_cast<Index>(position);
  }
  Scratch<Key> keys(n_corners);
  tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t chunk) {
    interruption_point();
    Index* fill = slot.data() + chunk * n_vertices;
    const Range range = chunk_faces(chunk);
    for (std::size_t f = range.begin(); f != range.end(); ++f)
      for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
        const Index u = vertex_of[c], v = vertex_of[faces.next_corner(f, c)];
        keys[fill[std::min(u, v)]++] = Key(std::max(u, v)) << 32 | Key(c) << 1 | (u < v);
      }
  });
  const auto larger = [](Key key) { return static_cast<Index>(key >> 32); };
  const auto corner = [](Key key) { return static_cast<Index>((key & 0xffffffffu) >> 1); };
  const auto leaves_smaller = [](Key key) { return (key & 1) != 0; };

  // Sort each bucket (about a valence's worth of keys: insertion sort unless large); runs of
  // one larger vertex are the edges. Count them per bucket, and give up on a run of three or
  // more corners or of two running the same way. O(C) for bounded valence.
  std::vector<Index> edge_start(n_vertices + 1, 0);
  std::atomic<bool> bad_edge{false};
  tbb::parallel_for(Range(0, n_vertices), [&](const Range& range) {
    interruption_point();
    for (std::size_t lo = range.begin(); lo != range.end(); ++lo) {
      Key* first = keys.data() + bucket_start[lo];
      Key* last = keys.data() + bucket_start[lo + 1];
      if (last - first > 32) {
        std::sort(first, last);
      } else {
        for (Key* i = first + 1; i < last; ++i)
          for (Key* j = i; j > first && j[0] < j[-1]; --j) std::swap(j[0], j[-1]);
      }
      Index n_edges = 0;
      for (const Key* run = first; run != last; ++n_edges) {
        const Key* end = run + 1;
        while (end != last && larger(*end) == larger(*run)) ++end;
        if (end - run > 2 || (end - run == 2 && leaves_smaller(run[0]) == leaves_smaller(run[1])))
          bad_edge.store(true, std::memory_order_relaxed);
        run = end;
      }
      edge_start[lo + 1] = n_edges;
    }
  });
  if (bad_edge) return false;
  report_progress(0.5);
  std::partial_sum(edge_start.begin(), edge_start.end(), edge_start.begin());
  const auto n_edges = static_cast<std::size_t>(edge_start.back());

  // Half-edge 2e follows the first corner of edge e, 2e + 1 the second (or is on the boundary);
  // their end vertices go straight into OpenMesh.
  mesh_.resize(n_vertices, n_edges, n_faces);
  Scratch<Index> corner_halfedge(n_corners), halfedge_corner(2 * n_edges, -1);
  tbb::parallel_for(Range(0, n_vertices), [&](const Range& range) {
    interruption_point();
    for (std::size_t lo = range.begin(); lo != range.end(); ++lo) {
      Index h = 2 * edge_start[lo];
      const Key* last = keys.data() + bucket_start[lo + 1];
      for (const Key* run = keys.data() + bucket_start[lo]; run != last; h += 2) {
        const VH low(static_cast<int>(lo)), high(larger(*run));
        mesh_.set_vertex_handle(HH(h), leaves_smaller(*run) ? high : low);
        mesh_.set_vertex_handle(HH(h + 1), leaves_smaller(*run) ? low : high);
        for (Index side = 0; side < 2 && run != last && (side == 0 || larger(*run) == larger(run[-1])); ++side, ++run) {
          corner_halfedge[corner(*run)] = h + side;
          halfedge_corner[h + side] = corner(*run);
        }
      }
    }
  });
  const auto opposite_corner = [&](Index c) { return halfedge_corner[corner_halfedge[c] ^ 1]; };
  // A corner's face by binary search, O(log F): needed only at the boundary.
  const auto face_of = [&](Index c) {
    return static_cast<std::size_t>(std::upper_bound(faces.offsets, faces.offsets + n_faces + 1, c) - faces.offsets -
                                    1);
  };

  // Walk each vertex's fan from one of its corners, one way across incoming edges until back at
  // the start or at the boundary, then (from a boundary) the other way. The walks visit distinct
  // corners (each step is injective), so every vertex has a single fan exactly when they visit
  // all corners. O(C), plus O(log F) per corner at the boundary. The step is tabulated for all
  // corners first (independent reads, which the memory system overlaps); the walks then chase
  // one array.
  Scratch<Index> across_incoming(n_corners);  // the corner at the same vertex across c's incoming edge
  tbb::parallel_for(Range(0, n_faces), [&](const Range& range) {
    interruption_point();
    for (std::size_t f = range.begin(); f != range.end(); ++f)
      for (Index c = faces.offsets[f], previous = faces.offsets[f + 1] - 1; c < faces.offsets[f + 1]; previous = c++)
        across_incoming[c] = opposite_corner(previous);
  });
  report_progress(0.7);
  std::vector<Index> outgoing(n_vertices, -1);
  const std::size_t visited = tbb::parallel_reduce(
      Range(0, n_vertices), std::size_t{0},
      [&](const Range& range, std::size_t seen) {
        for (std::size_t v = range.begin(); v != range.end(); ++v) {
          const Index start = some_corner[v].load(std::memory_order_relaxed);
          if (start < 0) continue;  // isolated
          Index c = start, last = start, d;
          for (++seen; (d = across_incoming[c]) >= 0 && d != start; ++seen) last = std::max(last, c = d);
          if (d < 0) {
            const std::size_t f = face_of(c);
            const Index previous = c == faces.offsets[f] ? faces.offsets[f + 1] - 1 : c - 1;
            outgoing[v] = corner_halfedge[previous] ^ 1;  // the twin of the boundary edge coming in
            for (c = start; (d = opposite_corner(c)) >= 0; ++seen) c = faces.next_corner(face_of(d), d);
          } else {
            outgoing[v] = corner_halfedge[last];  // as the general builder, which sets it face by face
          }
        }
        return seen;
      },
      std::plus<>());
  if (visited != n_corners) {
    mesh_ = PolyMesh();
    return false;
  }

  report_progress(0.85);
  // The rest of OpenMesh's arrays: every element is written by one thread only.
  if (n_vertices) std::copy(points, points + 3 * n_vertices, this->points());
  tbb::parallel_for(Range(0, n_vertices), [&](const Range& range) {
    interruption_point();
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      if (outgoing[v] >= 0) mesh_.set_halfedge_handle(VH(static_cast<int>(v)), HH(outgoing[v]));
  });
  tbb::parallel_for(Range(0, n_edges), [&](const Range& range) {
    interruption_point();
    for (std::size_t e = range.begin(); e != range.end(); ++e) {
      const HH boundary(static_cast<int>(2 * e + 1));
      if (halfedge_corner[boundary.idx()] < 0)
        mesh_.set_next_halfedge_handle(boundary, HH(outgoing[mesh_.to_vertex_handle(boundary).idx()]));
    }
  });
  tbb::parallel_for(Range(0, n_faces), [&](const Range& range) {
    interruption_point();
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const FH fh(static_cast<int>(f));
      mesh_.set_halfedge_handle(fh, HH(corner_halfedge[faces.offsets[f]]));
      for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
        mesh_.set_face_handle(HH(corner_halfedge[c]), fh);
        mesh_.set_next_halfedge_handle(HH(corner_halfedge[c]), HH(corner_halfedge[faces.next_corner(f, c)]));
      }
    }
  });
  return true;
}

// Builds OpenMesh's connectivity in one pass from the split faces and their edges, instead of
// face by face through add_face, which searches each vertex's fan for every new face
// (3-10x slower). Preconditions, from the split: every edge has one face, or two faces wound
// opposite ways, and every vertex's faces form a single fan.
void HalfEdgeMesh::build_connectivity(const double* points, FaceListView faces, const std::vector<Index>& corner_vertex,
                                      const EdgeIncidence& incidence) {
  const std::size_t n_total = n_stored_vertices_ + split_.source_vertex.size();
  mesh_.reserve(n_total, incidence.n_edges(), faces.n_faces);
  for (std::size_t v = 0; v < n_total; ++v) {
    const double* p = points + 3 * static_cast<std::size_t>(stored_vertex(static_cast<Index>(v)));
    mesh_.add_vertex(OpenMesh::Vec3d(p[0], p[1], p[2]));
  }
  // Half-edge 2e runs along edge e in the direction of its first corner; 2e + 1 belongs to the
  // second corner's face, or is a boundary half-edge.
  std::vector<HH> corner_halfedge(faces.n_corners());
  std::vector<HH> boundary;
  for (std::size_t e = 0; e < incidence.n_edges(); ++e) {
    const Index* corner = incidence.corners.indices.data() + incidence.corners.offsets[e];
    const Index c1 = corner[0], f1 = incidence.corner_face[c1];
    const HH h = mesh_.new_edge(VH(corner_vertex[c1]), VH(corner_vertex[faces.next_corner(f1, c1)]));
    corner_halfedge[c1] = h;
    if (incidence.face_count(e) == 2)
      corner_halfedge[corner[1]] = mesh_.opposite_halfedge_handle(h);
    else
      boundary.push_back(mesh_.opposite_halfedge_handle(h));
  }
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const FH fh = mesh_.new_face();
    mesh_.set_halfedge_handle(fh, corner_halfedge[faces.offsets[f]]);
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
      mesh_.set_face_handle(corner_halfedge[c], fh);
      mesh_.set_next_halfedge_handle(corner_halfedge[c], corner_halfedge[faces.next_corner(f, c)]);
      mesh_.set_halfedge_handle(VH(corner_vertex[c]), corner_halfedge[c]);
    }
  }
  // A boundary vertex's outgoing half-edge must be its (single) boundary one; boundary
  // half-edges then chain to the boundary half-edge leaving their end vertex.
  for (HH b : boundary) mesh_.set_halfedge_handle(mesh_.from_vertex_handle(b), b);
  for (HH b : boundary) mesh_.set_next_halfedge_handle(b, mesh_.halfedge_handle(mesh_.to_vertex_handle(b)));
}

Index HalfEdgeMesh::stored_vertex(Index v) const {
  const auto n = static_cast<Index>(n_stored_vertices_);
  return v < n ? v : split_.source_vertex[v - n];
}

Csr HalfEdgeMesh::stored_faces() const {
  Csr out = faces_;
  for (Index& v : out.indices) v = stored_vertex(v);
  return out;
}

HalfEdgeMesh::HalfedgeArrays HalfEdgeMesh::halfedge_arrays() const {
  const std::size_t n = mesh_.n_halfedges();
  HalfedgeArrays out;
  out.to_vertex.resize(n);
  out.from_vertex.resize(n);
  out.next.resize(n);
  out.prev.resize(n);
  out.face.resize(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t h) {
    const HH hh(static_cast<int>(h));
    out.to_vertex[h] = mesh_.to_vertex_handle(hh).idx();
    out.from_vertex[h] = mesh_.from_vertex_handle(hh).idx();
    out.next[h] = mesh_.next_halfedge_handle(hh).idx();
    out.prev[h] = mesh_.prev_halfedge_handle(hh).idx();
    out.face[h] = mesh_.face_handle(hh).idx();
  });
  return out;
}

std::vector<Index> HalfEdgeMesh::edge_vertices() const {
  std::vector<Index> out(2 * mesh_.n_edges());
  for (std::size_t e = 0; e < mesh_.n_edges(); ++e) {
    const HH h(static_cast<int>(2 * e));
    out[2 * e] = mesh_.from_vertex_handle(h).idx();
    out[2 * e + 1] = mesh_.to_vertex_handle(h).idx();
  }
  return out;
}

std::vector<Index> HalfEdgeMesh::edge_faces() const {
  std::vector<Index> out(2 * mesh_.n_edges());
  for (std::size_t h = 0; h < mesh_.n_halfedges(); ++h) out[h] = mesh_.face_handle(HH(static_cast<int>(h))).idx();
  return out;
}

Csr HalfEdgeMesh::face_edges() const {
  return build_csr(mesh_.n_faces(), [&](std::size_t f, std::vector<Index>& row) {
    // Start at the half-edge leaving the face's first stored corner so that entry k is the
    // edge from corner k to corner k + 1.
    HH start = mesh_.halfedge_handle(FH(static_cast<int>(f)));
    const VH first(faces_.indices[faces_.offsets[f]]);
    while (mesh_.from_vertex_handle(start) != first) start = mesh_.next_halfedge_handle(start);
    HH h = start;
    do {
      row.push_back(h.idx() / 2);
      h = mesh_.next_halfedge_handle(h);
    } while (h != start);
  });
}

std::vector<Index> HalfEdgeMesh::vertex_outgoing_halfedge() const {
  std::vector<Index> out(mesh_.n_vertices());
  for (std::size_t v = 0; v < out.size(); ++v) out[v] = mesh_.halfedge_handle(VH(static_cast<int>(v))).idx();
  return out;
}

Csr HalfEdgeMesh::vertex_vertices() const {
  return build_csr(mesh_.n_vertices(), [&](std::size_t v, std::vector<Index>& row) {
    // OpenMesh's counter-clockwise circulators step from the vertex's halfedge before checking
    // it, so an isolated vertex (no halfedge) would read halfedge -1: skip those.
    const VH vh(static_cast<int>(v));
    if (mesh_.is_isolated(vh)) return;
    for (VH w : mesh_.vv_ccw_range(vh)) row.push_back(w.idx());
  });
}

Csr HalfEdgeMesh::vertex_faces() const {
  return build_csr(mesh_.n_vertices(), [&](std::size_t v, std::vector<Index>& row) {
    const VH vh(static_cast<int>(v));
    if (mesh_.is_isolated(vh)) return;  // as in vertex_vertices
    for (FH f : mesh_.vf_ccw_range(vh)) row.push_back(f.idx());
  });
}

Csr HalfEdgeMesh::face_faces() const {
  const Csr edges = face_edges();
  return build_csr(mesh_.n_faces(), [&](std::size_t f, std::vector<Index>& row) {
    for (Index c = edges.offsets[f]; c < edges.offsets[f + 1]; ++c) {
      const Index e = edges.indices[c];
      for (int side = 0; side < 2; ++side) {
        const FH g = mesh_.face_handle(HH(2 * e + side));
        if (g.is_valid() && g.idx() != static_cast<Index>(f)) row.push_back(g.idx());
      }
    }
  });
}

// BFS from every vertex, layer by layer; O(V * ring size). Threads share nothing but the
// read-only mesh: each keeps its own visit stamps.
Csr HalfEdgeMesh::vertex_ring(int rings) const {
  if (rings < 1) throw InvalidInput("rings must be at least 1, got " + std::to_string(rings));
  const Csr one_ring = vertex_vertices();
  const std::size_t n = mesh_.n_vertices();
  std::vector<std::vector<Index>> per_vertex(n);
  tbb::enumerable_thread_specific<std::vector<std::size_t>> stamps([n] { return std::vector<std::size_t>(n, 0); });
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t v) {
    auto& stamp = stamps.local();
    const std::size_t mark = v + 1;  // unique per source vertex, so stamps never need clearing
    auto& ring = per_vertex[v];
    stamp[v] = mark;
    std::size_t layer_begin = 0;
    ring.push_back(static_cast<Index>(v));
    for (int layer = 0; layer < rings; ++layer) {
      const std::size_t layer_end = ring.size();
      for (std::size_t i = layer_begin; i < layer_end; ++i)
        for (Index k = one_ring.offsets[ring[i]]; k < one_ring.offsets[ring[i] + 1]; ++k) {
          const Index w = one_ring.indices[k];
          if (stamp[w] != mark) {
            stamp[w] = mark;
            ring.push_back(w);
          }
        }
      layer_begin = layer_end;
    }
    ring.erase(ring.begin());  // the vertex itself is not part of its ring
  });
  return build_csr(n, [&](std::size_t v, std::vector<Index>& row) {
    row.insert(row.end(), per_vertex[v].begin(), per_vertex[v].end());
  });
}

std::vector<Index> HalfEdgeMesh::valence() const {
  std::vector<Index> out(mesh_.n_vertices());
  for (std::size_t v = 0; v < out.size(); ++v) out[v] = static_cast<Index>(mesh_.valence(VH(static_cast<int>(v))));
  return out;
}

void HalfEdgeMesh::set_points(const double* points) {
  if (mesh_.n_vertices() && points != this->points())
    std::copy(points, points + 3 * mesh_.n_vertices(), this->points());
}

}  // namespace shapekit
