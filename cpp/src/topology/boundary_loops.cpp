// The boundary loops of the topology report, built exactly as the reference builds them
// (python/shapekit/reference/topology.py, "Boundary loops", steps 1-5). An "end" is a boundary
// edge seen from one of its endpoints; the ends at a vertex are stored together, in the slots
// start[v] .. start[v + 1), sorted by (fan, other endpoint). Sequential apart from step 1-2's
// per-vertex pass, but it touches only the boundary: O(B log B) for B boundary edges.
#include <algorithm>
#include <tbb/enumerable_thread_specific.h>
#include <tuple>
#include <utility>
#include <vector>

#include "shapekit/edges.hpp"
#include "topology/stars.hpp"

namespace shapekit::topology::detail {
namespace {

// Emits the boundary ends at every boundary vertex v into slots start[v] .. start[v + 1): the
// other endpoint w, whether v is the tail of the edge's half-edge, and the root slot of the fan of
// v that the edge touches. A fan's root is its smallest slot, which holds its smallest corner, so
// ordering fans by root orders them by smallest corner, as the reference does.
template <class Emit>
void for_boundary_vertices(const Stars& stars, const Index* start, std::size_t n_vertices, Emit&& emit) {
  tbb::enumerable_thread_specific<VertexScratch> scratch_tls;
  parallel_chunks(n_vertices, kGrain, [&](std::size_t v0, std::size_t v1) {
    VertexScratch& s = scratch_tls.local();
    for (std::size_t v = v0; v < v1; ++v) {
      if (start[v + 1] == start[v]) continue;
      analyse_vertex(stars.star.get() + stars.start[v], stars.start[v + 1] - stars.start[v], s);
      Index x = start[v];
      for (Index i = 0; i < s.n_edges; ++i) {
        const Edge& e = s.edges[i];
        if (e.count == 1) emit(static_cast<Index>(v), x++, e.w, e.out, s.find(e.slot));
      }
    }
  });
}

// The boundary loops where every boundary vertex has exactly two boundary edges (always so for
// manifold meshes): each loop is a cycle of the boundary graph, and also a component of it. The
// reference walks it from the tail of its smallest edge, which lies at the loop's smallest vertex,
// and loops come out in that order.
std::vector<Index> cycle_boundary_loops(const Stars& stars, const Index* start, std::size_t n_vertices,
                                        TopologyReport& r) {
  const std::size_t n_ends = static_cast<std::size_t>(start[n_vertices]);
  std::vector<Index> ew(n_ends);
  std::vector<char> tail(n_ends), used(n_ends, 0);
  for_boundary_vertices(stars, start, n_vertices, [&](Index, Index x, Index w, bool is_tail, Index) {
    ew[x] = w;
    tail[x] = is_tail;
  });
  std::vector<Index> roots;
  Csr& loops = r.boundary_loops;
  loops.indices.reserve(n_ends / 2);
  for (std::size_t vi = 0; vi < n_vertices; ++vi) {
    const Index x = start[vi];
    if (x == start[vi + 1] || used[x]) continue;
    // v is unvisited, so it is its loop's smallest vertex and both its neighbours are larger.
    const Index v = static_cast<Index>(vi);
    const Index e = ew[x] < ew[x + 1] ? x : x + 1;
    Index prev = tail[e] ? v : ew[e], cur = tail[e] ? ew[e] : v;
    const Index t = prev;
    roots.push_back(v);
    loops.indices.push_back(t);
    used[start[t]] = 1;
    while (cur != t) {
      loops.indices.push_back(cur);
      const Index y = start[cur];
      used[y] = 1;
      const Index next = ew[y] == prev ? ew[y + 1] : ew[y];
      prev = cur;
      cur = next;
    }
    loops.offsets.push_back(static_cast<Index>(loops.indices.size()));
  }
  r.n_boundary_loops = roots.size();
  return roots;
}

// The ends of all boundary edges, bucketed by vertex, with their pairing.
struct Ends {
  const Index* start;  // n_vertices + 1 bucket starts
  std::size_t n_vertices;
  std::vector<Index> ev, ew;    // the vertex an end is at, and the edge's other endpoint
  std::vector<Index> partner;   // the end it is paired with at ev, or -1 (a terminal end)
  std::vector<Index> opposite;  // the same edge seen from ew
  std::vector<char> is_tail;    // ev is the tail of the edge's half-edge
  std::size_t size() const { return ev.size(); }
  Index degree(Index v) const { return start[v + 1] - start[v]; }
};

// Steps 1 and 2: the ends at each vertex sorted by (fan, other endpoint) and paired 1st-2nd,
// 3rd-4th within each fan; a fan's left-over end is paired the same way with the next fan's.
Ends pair_ends(const Stars& stars, const Index* start, std::size_t n_vertices) {
  const std::size_t n_ends = static_cast<std::size_t>(start[n_vertices]);
  Ends ends{start,
            n_vertices,
            std::vector<Index>(n_ends),
            std::vector<Index>(n_ends),
            std::vector<Index>(n_ends, -1),
            std::vector<Index>(n_ends),
            std::vector<char>(n_ends)};
  std::vector<Index> fan(n_ends);
  for_boundary_vertices(stars, start, n_vertices, [&](Index v, Index x, Index w, bool is_tail, Index root) {
    ends.ev[x] = v;
    ends.ew[x] = w;
    ends.is_tail[x] = is_tail;
    fan[x] = root;
  });
  struct End {
    Index fan, w;
    char tail;
  };
  parallel_chunks(n_vertices, kGrain, [&](std::size_t v0, std::size_t v1) {
    std::vector<End> at_v;
    std::vector<Index> leftover;
    for (std::size_t vi = v0; vi < v1; ++vi) {
      const Index base = start[vi], n = start[vi + 1] - base;
      if (n == 0) continue;
      at_v.clear();
      for (Index x = base; x < base + n; ++x) at_v.push_back({fan[x], ends.ew[x], ends.is_tail[x]});
      std::sort(at_v.begin(), at_v.end(),
                [](const End& a, const End& b) { return a.fan != b.fan ? a.fan < b.fan : a.w < b.w; });
      for (std::size_t i = 0; i < at_v.size(); ++i) {
        ends.ew[base + i] = at_v[i].w;
        ends.is_tail[base + i] = at_v[i].tail;
      }
      const auto pair_up = [&](Index a, Index b) {
        ends.partner[a] = b;
        ends.partner[b] = a;
      };
      leftover.clear();
      for (std::size_t a = 0; a < at_v.size();) {
        std::size_t b = a;
        while (b < at_v.size() && at_v[b].fan == at_v[a].fan) ++b;
        std::size_t i = a;
        for (; i + 1 < b; i += 2) pair_up(base + static_cast<Index>(i), base + static_cast<Index>(i) + 1);
        if (i < b) leftover.push_back(base + static_cast<Index>(i));
        a = b;
      }
      for (std::size_t i = 0; i + 1 < leftover.size(); i += 2) pair_up(leftover[i], leftover[i + 1]);
    }
  });
  parallel_chunks(n_ends, kGrain, [&](std::size_t x0, std::size_t x1) {
    for (std::size_t x = x0; x < x1; ++x) {
      Index y = start[ends.ew[x]];
      while (ends.ew[y] != ends.ev[x]) ++y;
      ends.opposite[x] = y;
    }
  });
  return ends;
}

// The connected components of the boundary-edge graph, numbered in increasing order of their
// smallest vertex (step 5's order): the root of each is its first end, at its smallest vertex.
struct Components {
  std::vector<Index> of_end;       // per end
  std::vector<Index> root_vertex;  // per component, its smallest vertex
};

Components boundary_components(const Ends& ends) {
  UnionFind u(ends.size());
  for (std::size_t v = 0; v < ends.n_vertices; ++v)
    for (Index x = ends.start[v] + 1; x < ends.start[v + 1]; ++x) u.unite(ends.start[v], x);
  for (std::size_t x = 0; x < ends.size(); ++x) u.unite(static_cast<Index>(x), ends.opposite[x]);
  Components c{std::vector<Index>(ends.size()), {}};
  for (std::size_t x = 0; x < ends.size(); ++x) {
    const Index root = u.find(static_cast<Index>(x));
    if (root == static_cast<Index>(x)) {
      c.of_end[x] = static_cast<Index>(c.root_vertex.size());
      c.root_vertex.push_back(ends.ev[x]);
    } else {
      c.of_end[x] = c.of_end[root];
    }
  }
  return c;
}

// Trails as vertex lists in CSR form (a closed one without its closing vertex), with the
// component of each.
struct TrailList {
  std::vector<Index> vertices, offsets{0}, component;
  std::size_t size() const { return component.size(); }
};

struct Trails {
  TrailList open, closed;
};

// Step 3: the open trails from each terminal end in increasing vertex order, then the closed ones
// from each unused boundary edge in increasing (u, v) order, started at its half-edge's tail.
Trails follow_trails(const Ends& ends, const Components& comps) {
  std::vector<char> used(ends.size(), 0);
  const auto walk = [&](Index x0, TrailList& out) {
    out.vertices.push_back(ends.ev[x0]);
    for (Index x = x0;;) {
      const Index y = ends.opposite[x], z = ends.partner[y];
      used[x] = used[y] = 1;
      if (z == x0) break;
      out.vertices.push_back(ends.ev[y]);
      if (z < 0) break;
      x = z;
    }
    out.offsets.push_back(static_cast<Index>(out.vertices.size()));
    out.component.push_back(comps.of_end[x0]);
  };
  Trails t;
  for (std::size_t x0 = 0; x0 < ends.size(); ++x0)  // terminals, at most one per vertex
    if (ends.partner[x0] < 0 && !used[x0]) walk(static_cast<Index>(x0), t.open);
  std::vector<Index> lo_ends;
  for (std::size_t v = 0; v < ends.n_vertices; ++v) {
    lo_ends.clear();
    for (Index x = ends.start[v]; x < ends.start[v + 1]; ++x)
      if (ends.ew[x] > static_cast<Index>(v) && !used[x]) lo_ends.push_back(x);
    std::sort(lo_ends.begin(), lo_ends.end(), [&](Index a, Index b) { return ends.ew[a] < ends.ew[b]; });
    for (Index x : lo_ends)
      if (!used[x]) walk(ends.is_tail[x] ? x : ends.opposite[x], t.closed);
  }
  return t;
}

// Step 4: per component, its open trails concatenated (or its first closed trail), with every
// other closed trail spliced in where it touches the sequence: a scanned vertex x first emits
// each still unused closed trail through x (rotated to start at x; x itself is not rescanned, the
// rest is scanned recursively), then x. Components come in step 5's order.
void splice_trails(const Ends& ends, const Trails& trails, std::size_t n_components, Csr& loops) {
  const TrailList& closed = trails.closed;
  const TrailList& open = trails.open;
  // Closed trails through each vertex of degree > 2: (trail, first position of the vertex); the
  // list of vertex v is through[high_id[start[v]]].
  std::vector<std::vector<std::pair<Index, Index>>> through;
  std::vector<Index> high_id;
  for (std::size_t cid = 0; cid < closed.size(); ++cid) {
    for (Index pos = closed.offsets[cid]; pos < closed.offsets[cid + 1]; ++pos) {
      const Index v = closed.vertices[pos];
      if (ends.degree(v) <= 2) continue;
      if (high_id.empty()) high_id.assign(ends.size(), -1);
      Index& h = high_id[ends.start[v]];
      if (h < 0) {
        h = static_cast<Index>(through.size());
        through.emplace_back();
      }
      auto& list = through[h];
      if (list.empty() || list.back().first != static_cast<Index>(cid))
        list.emplace_back(static_cast<Index>(cid), pos - closed.offsets[cid]);
    }
  }
  std::vector<std::size_t> cursor(through.size(), 0);
  std::vector<char> closed_used(closed.size(), 0);

  // The open trails of each component, in the order found.
  std::vector<Index> comp_open_start(n_components + 1, 0), comp_open(open.size());
  for (Index c : open.component) ++comp_open_start[c + 1];
  for (std::size_t c = 0; c < n_components; ++c) comp_open_start[c + 1] += comp_open_start[c];
  {
    std::vector<Index> fill(comp_open_start.begin(), comp_open_start.end() - 1);
    for (std::size_t t = 0; t < open.size(); ++t) comp_open[fill[open.component[t]]++] = static_cast<Index>(t);
  }
  std::vector<Index> first_closed(n_components, -1);
  for (std::size_t cid = closed.size(); cid-- > 0;) first_closed[closed.component[cid]] = static_cast<Index>(cid);

  struct Frame {
    Index x, cid, pos, k;
  };
  std::vector<Frame> stack;
  const auto scan = [&](Index x0) {
    if (high_id.empty() || ends.degree(x0) <= 2 || high_id[ends.start[x0]] < 0) {
      loops.indices.push_back(x0);
      return;
    }
    stack.push_back({x0, -1, 0, 0});
    while (!stack.empty()) {
      Frame& top = stack.back();
      if (top.cid >= 0) {
        const Index len = closed.offsets[top.cid + 1] - closed.offsets[top.cid];
        if (top.k < len) {
          const Index y = closed.vertices[closed.offsets[top.cid] + (top.pos + top.k) % len];
          ++top.k;
          stack.push_back({y, -1, 0, 0});
          continue;
        }
      }
      Index cid = -1, pos = 0;
      if (ends.degree(top.x) > 2) {
        const Index h = high_id[ends.start[top.x]];
        if (h >= 0) {
          const auto& list = through[h];
          std::size_t& cur = cursor[h];
          while (cur < list.size() && closed_used[list[cur].first]) ++cur;
          if (cur < list.size()) std::tie(cid, pos) = list[cur];
        }
      }
      loops.indices.push_back(top.x);
      if (cid < 0) {
        stack.pop_back();
        continue;
      }
      closed_used[cid] = 1;
      top.cid = cid;
      top.pos = pos;
      top.k = 1;
    }
  };
  loops.indices.reserve(ends.size() / 2);
  loops.offsets.reserve(n_components + 1);
  for (std::size_t comp = 0; comp < n_components; ++comp) {
    if (comp_open_start[comp + 1] > comp_open_start[comp]) {
      for (Index t = comp_open_start[comp]; t < comp_open_start[comp + 1]; ++t) {
        const Index trail = comp_open[t];
        for (Index i = open.offsets[trail]; i < open.offsets[trail + 1]; ++i) scan(open.vertices[i]);
      }
    } else {
      const Index cid = first_closed[comp];
      closed_used[cid] = 1;
      for (Index i = closed.offsets[cid]; i < closed.offsets[cid + 1]; ++i) scan(closed.vertices[i]);
    }
    loops.offsets.push_back(static_cast<Index>(loops.indices.size()));
  }
}

}  // namespace

std::vector<Index> boundary_loops(const Stars& stars, std::vector<Index>& boundary_degree, bool cycles_only,
                                  std::size_t n_vertices, TopologyReport& r) {
  // Ends bucketed by vertex: the degrees become the bucket starts.
  Index* start = boundary_degree.data();
  Index total = 0;
  for (std::size_t v = 0; v < n_vertices; ++v) {
    const Index d = start[v];
    start[v] = total;
    total += d;
  }
  start[n_vertices] = total;
  if (total == 0) return {};
  if (cycles_only) return cycle_boundary_loops(stars, start, n_vertices, r);
  const Ends ends = pair_ends(stars, start, n_vertices);
  Components comps = boundary_components(ends);
  splice_trails(ends, follow_trails(ends, comps), comps.root_vertex.size(), r.boundary_loops);
  r.n_boundary_loops = comps.root_vertex.size();
  return std::move(comps.root_vertex);
}

}  // namespace shapekit::topology::detail
