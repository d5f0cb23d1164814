// Meshes out of shapekit::Volume: OpenVDB's volume to mesh (quads and triangles) and classic
// marching cubes over the sparse tree's leaves, welded across them.
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/marching_cubes.hpp"
#include "volume/detail.hpp"

namespace shapekit {

using namespace volume::detail;

VolumeMesh Volume::to_mesh(double isovalue, double adaptivity) const {
  if (!std::isfinite(isovalue)) throw InvalidInput("isovalue must be finite");
  if (!(adaptivity >= 0 && adaptivity <= 1)) throw InvalidInput("adaptivity must be in [0, 1]");
  std::vector<openvdb::Vec3s> pts;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  const FloatGrid& grid = impl_->floats("volume to mesh");
  openvdb::tools::volumeToMesh(grid, pts, tris, quads, isovalue, adaptivity);
  VolumeMesh out;
  out.points.resize(3 * pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (int a = 0; a < 3; ++a) out.points[3 * i + a] = pts[i][a];
  // For a level set OpenVDB winds its polygons clockwise seen from the side with values above
  // the isovalue; for other float grids it inverts that. shapekit meshes are counter-clockwise
  // seen from the side above the isovalue (outside, for a level set), whatever the grid class.
  const bool reverse = grid.getGridClass() == openvdb::GRID_LEVEL_SET;
  out.faces.offsets.reserve(tris.size() + quads.size() + 1);
  out.faces.indices.reserve(3 * tris.size() + 4 * quads.size());
  for (const auto& q : quads) {
    if (reverse)
      out.faces.indices.insert(out.faces.indices.end(), {Index(q[3]), Index(q[2]), Index(q[1]), Index(q[0])});
    else
      out.faces.indices.insert(out.faces.indices.end(), {Index(q[0]), Index(q[1]), Index(q[2]), Index(q[3])});
    out.faces.offsets.push_back(Index(out.faces.indices.size()));
  }
  for (const auto& t : tris) {
    if (reverse)
      out.faces.indices.insert(out.faces.indices.end(), {Index(t[2]), Index(t[1]), Index(t[0])});
    else
      out.faces.indices.insert(out.faces.indices.end(), {Index(t[0]), Index(t[1]), Index(t[2])});
    out.faces.offsets.push_back(Index(out.faces.indices.size()));
  }
  return out;
}

IsoSurface Volume::marching_cubes(double isovalue) const {
  using namespace marching_cubes_detail;
  using LeafType = FloatGrid::TreeType::LeafNodeType;
  const FloatGrid& grid = impl_->floats("marching cubes");
  if (!std::isfinite(isovalue)) throw InvalidInput("isovalue must be finite");
  std::vector<const LeafType*> leaves;
  grid.tree().getNodes(leaves);
  if (leaves.empty()) return {};
  CoordBBox box;
  grid.tree().evalLeafBoundingBox(box);
  const std::array<std::int64_t, 3> key_min{box.min().x() - 1, box.min().y() - 1, box.min().z() - 1};
  const std::array<std::uint64_t, 3> key_dims{std::uint64_t(box.dim().x() + 3), std::uint64_t(box.dim().y() + 3),
                                              std::uint64_t(box.dim().z() + 3)};
  const float iso = float(isovalue);
  const double voxel = voxel_size();
  const std::array<double, 3> world = origin();
  const CaseTable& table = case_table();
  static constexpr int kDim = LeafType::DIM, kW = kDim + 2;  // the window: samples o - 1 .. o + kDim
  static_assert(kW <= 16, "a window row must fit in 16 bits");
  // Leaf L meshes the cells whose lowest corner c is in [o - 1, o + kDim) (so cells reaching
  // into a missing neighbour are not lost), keeping c when L is the first existing leaf among
  // those holding c + d, d in {0, 1}^3: each cell touching a leaf is meshed exactly once. The
  // window's samples come from the leaf's own buffer and its 26 neighbours' (a missing neighbour
  // is a tile or the background, one value over its whole region) and become one bit per
  // sample below the isovalue, rows along z, so the cells with corners on both sides are found
  // a row at a time. Each thread appends its leaves' vertices (world units, keyed by grid edge)
  // and triangles (leaf-local vertex ids) to its own arena; the merge welds equal keys.
  struct Arena {
    std::vector<std::uint64_t> keys;
    std::vector<double> points;
    std::vector<std::uint32_t> triangles;
    std::array<std::int32_t, kW * kW * kW * 3> id;      // leaf-local vertex of (corner, axis)
    std::array<std::uint32_t, kW * kW * kW * 3> stamp;  // id is valid when stamp == leaf + 1
    Arena() { stamp.fill(0); }
  };
  struct Span {
    Arena* arena = nullptr;
    std::size_t vertex = 0, n_vertices = 0, n_interior = 0, triangle = 0, n_triangles = 0;
  };
  constexpr std::uint64_t kUnshared = ~std::uint64_t(0);  // the key of a vertex only one leaf has
  tbb::enumerable_thread_specific<Arena> arenas;
  std::vector<Span> spans(leaves.size());
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
        interruption_point();
        FloatGrid::ConstAccessor acc = grid.getConstAccessor();
        Arena& arena = arenas.local();
        for (std::size_t l = r.begin(); l != r.end(); ++l) {
          const Coord o = leaves[l]->origin();
          const float* data[27];
          float constant[27];
          for (int n = 0; n < 27; ++n) {
            const Coord c = o.offsetBy(kDim * (n % 3 - 1), kDim * (n / 3 % 3 - 1), kDim * (n / 9 - 1));
            const LeafType* leaf = n == 13 ? leaves[l] : acc.probeConstLeaf(c);
            data[n] = leaf ? leaf->buffer().data() : nullptr;
            constant[n] = leaf ? 0.0f : acc.getValue(c);
          }
          // Window sample (i, j, k) is grid sample o - 1 + (i, j, k); region 0 below the leaf, 1 in it, 2 above.
          auto region = [](int w) { return w == 0 ? 0 : w == kW - 1 ? 2 : 1; };
          auto local = [](int w) { return (w + kDim - 1) % kDim; };  // the coordinate within its leaf
          float v[kW][kW][kW];
          std::uint16_t bits[kW][kW];
          for (int i = 0; i < kW; ++i)
            for (int j = 0; j < kW; ++j) {
              const int n0 = region(i) + 3 * region(j);
              const int base = local(i) << 2 * LeafType::LOG2DIM | local(j) << LeafType::LOG2DIM;
              float* row = v[i][j];
              for (int rk = 0; rk < 3; ++rk) {
                const int k0 = rk == 0 ? 0 : rk == 1 ? 1 : kW - 1, k1 = rk == 1 ? kW - 1 : k0 + 1;
                const float* d = data[n0 + 9 * rk];
                if (d)
                  for (int k = k0; k < k1; ++k) row[k] = d[base + local(k)];
                else
                  for (int k = k0; k < k1; ++k) row[k] = constant[n0 + 9 * rk];
              }
              unsigned word = 0;
              for (int k = 0; k < kW; ++k) word |= unsigned(row[k] < iso) << k;
              bits[i][j] = std::uint16_t(word);
            }
          auto keep = [&](int i, int j, int k) {
            for (int d = 0; d < 8; ++d) {
              const int n = region(i + (d & 1)) + 3 * region(j + (d >> 1 & 1)) + 9 * region(k + (d >> 2 & 1));
              if (data[n]) return n == 13;  // the first existing leaf: this one?
            }
            return false;
          };
          Span& span = spans[l];
          span.arena = &arena;
          span.vertex = arena.keys.size();
          span.triangle = arena.triangles.size();
          const std::uint32_t stamp = std::uint32_t(l) + 1;
          std::uint32_t n_vertices = 0, n_interior = 0;
          constexpr unsigned kCells = (1u << (kW - 1)) - 1;
          for (int i = 0; i + 1 < kW; ++i)
            for (int j = 0; j + 1 < kW; ++j) {
              const unsigned r00 = bits[i][j], r10 = bits[i + 1][j], r01 = bits[i][j + 1], r11 = bits[i + 1][j + 1];
              const unsigned any = r00 | r10 | r01 | r11, all = r00 & r10 & r01 & r11;
              unsigned cells = (any | any >> 1) & ~(all & all >> 1) & kCells;
              // Cells on the window's low faces belong to the first existing leaf around them.
              const unsigned border = i == 0 || j == 0 ? kCells : 1u;
              for (unsigned b = cells & border; b; b &= b - 1) {
                const int k = __builtin_ctz(b);
                if (!keep(i, j, k)) cells &= ~(1u << k);
              }
              for (; cells; cells &= cells - 1) {
                const int k = __builtin_ctz(cells);
                const int config = int(r00 >> k & 1) | int(r10 >> k & 1) << 1 | int(r01 >> k & 1) << 2 |
                                   int(r11 >> k & 1) << 3 | int(r00 >> (k + 1) & 1) << 4 |
                                   int(r10 >> (k + 1) & 1) << 5 | int(r01 >> (k + 1) & 1) << 6 |
                                   int(r11 >> (k + 1) & 1) << 7;
                for (const std::int8_t* e = table.triangles[std::size_t(config)].data(); *e >= 0; ++e) {
                  const int c = table.edge_corner[std::size_t(*e)], axis = table.edge_axis[std::size_t(*e)];
                  const int pi = i + (c & 1), pj = j + (c >> 1 & 1), pk = k + (c >> 2 & 1);
                  const std::size_t slot = std::size_t(((pi * kW + pj) * kW + pk) * 3 + axis);
                  if (arena.stamp[slot] != stamp) {
                    arena.stamp[slot] = stamp;
                    arena.id[slot] = std::int32_t(n_vertices++);
                    const float v0 = v[pi][pj][pk];
                    const float v1 = v[pi + (axis == 0)][pj + (axis == 1)][pk + (axis == 2)];
                    const double t = (double(iso) - v0) / (double(v1) - v0);
                    const std::int64_t g[3] = {o.x() - 1 + pi, o.y() - 1 + pj, o.z() - 1 + pk};
                    double p[3] = {double(g[0]), double(g[1]), double(g[2])};
                    p[axis] += t;
                    for (int a = 0; a < 3; ++a) arena.points.push_back(world[std::size_t(a)] + voxel * p[a]);
                    // The four cells around an edge whose corner is at 2..kDim across it and 1..kDim
                    // along it are this leaf's own: only this leaf has its vertex.
                    const int q[3] = {pi, pj, pk}, u = (axis + 1) % 3, w = (axis + 2) % 3;
                    const bool own = q[axis] >= 1 && q[u] >= 2 && q[w] >= 2 && q[u] <= kDim && q[w] <= kDim;
                    n_interior += own;
                    arena.keys.push_back(
                        own ? kUnshared
                            : ((std::uint64_t(g[0] - key_min[0]) * key_dims[1] + std::uint64_t(g[1] - key_min[1])) *
                                   key_dims[2] +
                               std::uint64_t(g[2] - key_min[2])) *
                                      3 +
                                  std::uint64_t(axis));
                  }
                  arena.triangles.push_back(std::uint32_t(arena.id[slot]));
                }
              }
            }
          span.n_vertices = n_vertices;
          span.n_interior = n_interior;
          span.n_triangles = arena.triangles.size() - span.triangle;
        }
      });
  // Welding: the vertices on a leaf's faces as (key, raw vertex) sorted, equal keys being one
  // vertex seen from neighbouring leaves; they come first, then each leaf's own vertices.
  const std::size_t n_leaves = leaves.size();
  std::vector<std::size_t> vertex_start(n_leaves + 1, 0), shared_start(n_leaves + 1, 0), own_start(n_leaves + 1, 0),
      triangle_start(n_leaves + 1, 0);
  for (std::size_t l = 0; l < n_leaves; ++l) {
    vertex_start[l + 1] = vertex_start[l] + spans[l].n_vertices;
    own_start[l + 1] = own_start[l] + spans[l].n_interior;
    shared_start[l + 1] = shared_start[l] + spans[l].n_vertices - spans[l].n_interior;
    triangle_start[l + 1] = triangle_start[l] + spans[l].n_triangles;
  }
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(shared_start.back());
  tbb::parallel_for(std::size_t(0), n_leaves, [&](std::size_t l) {
    const Span& s = spans[l];
    const std::uint64_t* keys = s.arena->keys.data() + s.vertex;
    std::size_t at = shared_start[l];
    for (std::size_t v = 0; v < s.n_vertices; ++v)
      if (keys[v] != kUnshared) order[at++] = {keys[v], std::uint32_t(vertex_start[l] + v)};
  });
  tbb::parallel_sort(order.begin(), order.end());
  std::vector<Index> welded(vertex_start.back());
  std::vector<std::uint32_t> first;  // the raw vertex of each welded shared one
  first.reserve(order.size() / 2 + 1);
  for (std::size_t r = 0; r < order.size(); ++r) {
    if (r == 0 || order[r].first != order[r - 1].first) first.push_back(order[r].second);
    welded[order[r].second] = Index(first.size()) - 1;
  }
  interruption_point();
  const std::size_t n_shared = first.size();
  IsoSurface out;
  out.points.resize(3 * (n_shared + own_start.back()));
  out.triangles.resize(triangle_start.back());
  tbb::parallel_for(std::size_t(0), n_leaves, [&](std::size_t l) {
    const Span& s = spans[l];
    const std::uint64_t* keys = s.arena->keys.data() + s.vertex;
    const double* points = s.arena->points.data() + 3 * s.vertex;
    Index* ids = welded.data() + vertex_start[l];
    std::size_t next = n_shared + own_start[l];
    for (std::size_t v = 0; v < s.n_vertices; ++v) {
      if (keys[v] == kUnshared)
        ids[v] = Index(next++);
      else if (first[std::size_t(ids[v])] != vertex_start[l] + v)
        continue;  // another leaf's copy writes the point
      std::copy(points + 3 * v, points + 3 * v + 3, out.points.data() + 3 * std::size_t(ids[v]));
    }
    const std::uint32_t* tris = s.arena->triangles.data() + s.triangle;
    Index* to = out.triangles.data() + triangle_start[l];
    for (std::size_t t = 0; t < s.n_triangles; ++t) to[t] = ids[tris[t]];
  });
  return out;
}

}  // namespace shapekit
