// Classic marching cubes: the case table from the face rule, dense arrays in blocks, welding.
#include "shapekit/marching_cubes.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <string>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"

namespace shapekit {

namespace marching_cubes_detail {

namespace {

// Whether two cube edges lie on one face (edge e lies on face (axis f, side s) when it runs
// across f and its corner has bit f == s).
bool share_face(int e1, int e2, const CaseTable& table) {
  for (int f = 0; f < 3; ++f) {
    if (table.edge_axis[e1] == f || table.edge_axis[e2] == f) continue;
    if ((table.edge_corner[e1] >> f & 1) == (table.edge_corner[e2] >> f & 1)) return true;
  }
  return false;
}

// Triangles of a loop (in its winding) whose diagonals never join two edges of one cube face:
// such a diagonal could be drawn by the neighbouring cube too, giving an edge of four
// triangles. Interval dynamic programming over the loop (n <= 12, O(n^3)) minimising those
// diagonals (zero for every one of the 256 cases); ties go to the smallest split vertex.
std::vector<std::array<int, 3>> triangulate_loop(const std::vector<int>& loop, const CaseTable& table) {
  const int n = int(loop.size());
  std::vector<std::vector<int>> cost(n, std::vector<int>(n, 0)), split(n, std::vector<int>(n, -1));
  auto bad = [&](int i, int j) { return j - i > 1 && share_face(loop[i], loop[j], table) ? 1 : 0; };
  for (int len = 2; len < n; ++len)
    for (int i = 0; i + len < n; ++i) {
      const int j = i + len;
      cost[i][j] = std::numeric_limits<int>::max();
      for (int k = i + 1; k < j; ++k) {
        const int c = cost[i][k] + cost[k][j] + bad(i, k) + bad(k, j);
        if (c < cost[i][j]) {
          cost[i][j] = c;
          split[i][j] = k;
        }
      }
    }
  std::vector<std::array<int, 3>> out;
  std::function<void(int, int)> emit = [&](int i, int j) {
    if (j - i < 2) return;
    const int k = split[i][j];
    emit(i, k);
    out.push_back({loop[i], loop[k], loop[j]});
    emit(k, j);
  };
  emit(0, n - 1);
  return out;
}

CaseTable build_case_table() {
  CaseTable table{};
  // Edge a * 4 + bu + 2 * bw runs along axis a from the corner with bits bu on axis (a + 1) % 3
  // and bw on axis (a + 2) % 3.
  auto edge_id = [](int c0, int c1) {
    const int axis = (c0 ^ c1) == 1 ? 0 : (c0 ^ c1) == 2 ? 1 : 2;
    const int lower = c0 & c1;
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    return axis * 4 + (lower >> u & 1) + 2 * (lower >> w & 1);
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int b = 0; b < 4; ++b) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      table.edge_axis[axis * 4 + b] = std::uint8_t(axis);
      table.edge_corner[axis * 4 + b] = std::uint8_t((b & 1) << u | (b >> 1) << w);
    }
  // The six faces' corners in counter-clockwise order seen from outside the cube.
  std::array<std::array<int, 4>, 6> faces;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      const int uw[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // counter-clockwise about +axis
      std::array<int, 4> f;
      for (int q = 0; q < 4; ++q) f[q] = side << axis | uw[q][0] << u | uw[q][1] << w;
      if (side == 0) std::reverse(f.begin(), f.end());
      faces[axis * 2 + side] = f;
    }
  for (int config = 0; config < 256; ++config) {
    auto inside = [&](int c) { return (config >> c & 1) != 0; };
    // next[e]: the edge where the surface leaves the face on which it entered through e.
    // Going round a face, crossings alternate entering (outside -> inside corner) and leaving;
    // joining each entry to the following exit cuts the inside corners off one by one.
    std::array<int, 12> next;
    next.fill(-1);
    for (const auto& f : faces) {
      int edges[4], kind[4];  // kind: +1 entry, -1 exit, 0 not crossed
      for (int q = 0; q < 4; ++q) {
        const int a = f[q], b = f[(q + 1) % 4];
        edges[q] = edge_id(a, b);
        kind[q] = inside(a) == inside(b) ? 0 : inside(b) ? 1 : -1;
      }
      for (int q = 0; q < 4; ++q) {
        if (kind[q] != 1) continue;
        for (int s = 1; s < 4; ++s)
          if (kind[(q + s) % 4] == -1) {
            next[edges[q]] = edges[(q + s) % 4];
            break;
          }
      }
    }
    // Each crossed edge enters on one of its two faces and leaves on the other, so next is a
    // permutation of the crossed edges: its cycles are the polygons, fanned into triangles.
    int n = 0;
    std::array<bool, 12> used{};
    for (int start = 0; start < 12; ++start) {
      if (next[start] < 0 || used[start]) continue;
      std::vector<int> loop;
      for (int e = start; !used[e]; e = next[e]) {
        used[e] = true;
        loop.push_back(e);
      }
      for (const auto& tri : triangulate_loop(loop, table)) {
        for (int e : tri) table.triangles[config][n++] = std::int8_t(e);
      }
    }
    table.triangles[config][n] = -1;
  }
  return table;
}

}  // namespace

const CaseTable& case_table() {
  static const CaseTable table = build_case_table();
  return table;
}

IsoSurface merge_blocks(std::vector<Block>& blocks, double voxel_size, const std::array<double, 3>& origin) {
  std::vector<std::size_t> vertex_start(blocks.size() + 1, 0), triangle_start(blocks.size() + 1, 0);
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    vertex_start[b + 1] = vertex_start[b] + blocks[b].keys.size();
    triangle_start[b + 1] = triangle_start[b] + blocks[b].triangles.size();
  }
  const std::size_t n_raw = vertex_start.back();
  // (key, raw vertex) sorted: equal keys are one vertex seen from neighbouring blocks.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n_raw);
  tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t b) {
    for (std::size_t v = 0; v < blocks[b].keys.size(); ++v)
      order[vertex_start[b] + v] = {blocks[b].keys[v], std::uint32_t(vertex_start[b] + v)};
  });
  tbb::parallel_sort(order.begin(), order.end());
  std::vector<Index> welded(n_raw);
  IsoSurface out;
  out.points.reserve(3 * n_raw);
  Index id = -1;
  for (std::size_t r = 0; r < n_raw; ++r) {
    if (r == 0 || order[r].first != order[r - 1].first) {
      ++id;
      std::size_t raw = order[r].second;
      const std::size_t b = std::size_t(std::upper_bound(vertex_start.begin(), vertex_start.end(), raw) -
                                        vertex_start.begin()) - 1;
      const double* p = &blocks[b].points[3 * (raw - vertex_start[b])];
      for (int a = 0; a < 3; ++a) out.points.push_back(origin[a] + voxel_size * p[a]);
    }
    welded[order[r].second] = id;
  }
  out.triangles.resize(triangle_start.back());
  tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t b) {
    const auto& tris = blocks[b].triangles;
    for (std::size_t t = 0; t < tris.size(); ++t)
      out.triangles[triangle_start[b] + t] = welded[vertex_start[b] + tris[t]];
  });
  return out;
}

}  // namespace marching_cubes_detail

IsoSurface contour_blocks(const BlockSampler& sample, std::vector<std::array<std::int64_t, 3>> seeds,
                          const std::array<std::int64_t, 3>& n_blocks, const std::array<std::int64_t, 3>& first_cell,
                          float isovalue, double voxel_size, const std::array<double, 3>& origin) {
  using namespace marching_cubes_detail;
  constexpr int kBlock = kContourBlock, kCorners = kBlock + 1;
  const std::array<std::uint64_t, 3> key_dims{std::uint64_t(n_blocks[0] * kBlock + 1),
                                              std::uint64_t(n_blocks[1] * kBlock + 1),
                                              std::uint64_t(n_blocks[2] * kBlock + 1)};
  auto block_id = [&](const std::array<std::int64_t, 3>& b) {
    return std::uint64_t((b[0] * n_blocks[1] + b[1]) * n_blocks[2] + b[2]);
  };
  std::vector<std::uint8_t> visited(std::size_t(n_blocks[0] * n_blocks[1] * n_blocks[2]), 0);
  std::vector<std::array<std::int64_t, 3>> wave;
  for (const auto& b : seeds) {
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && b[a] >= 0 && b[a] < n_blocks[a];
    if (inside && !visited[block_id(b)]) {
      visited[block_id(b)] = 1;
      wave.push_back(b);
    }
  }
  std::vector<Block> meshed;
  struct Result {
    Block block;
    std::uint8_t crossed_faces = 0;  // bit 2a: the face at the low end of axis a, 2a + 1: high end
  };
  while (!wave.empty()) {
    std::sort(wave.begin(), wave.end());  // neighbours in z follow each other
    std::vector<Result> results(wave.size());
    tbb::parallel_for(std::size_t(0), wave.size(), [&](std::size_t w) {
      interruption_point();
      const auto& b = wave[w];
      std::array<float, kCorners * kCorners * kCorners> values;
      sample(b, values.data());
      auto value = [&](int i, int j, int k) { return values[(i * kCorners + j) * kCorners + k]; };
      Result& result = results[w];
      for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
          bool below = false, above = false;
          for (int u = 0; u < kCorners; ++u)
            for (int v = 0; v < kCorners; ++v) {
              int c[3];
              c[axis] = side * kBlock;
              c[(axis + 1) % 3] = u;
              c[(axis + 2) % 3] = v;
              (value(c[0], c[1], c[2]) < isovalue ? below : above) = true;
            }
          if (below && above) result.crossed_faces |= std::uint8_t(1 << (2 * axis + side));
        }
      const std::array<std::int64_t, 3> first{first_cell[0] + b[0] * kBlock, first_cell[1] + b[1] * kBlock,
                                              first_cell[2] + b[2] * kBlock};
      mesh_block([&](std::int64_t i, std::int64_t j, std::int64_t k) {
                   return value(int(i - first[0]), int(j - first[1]), int(k - first[2]));
                 },
                 [](std::int64_t, std::int64_t, std::int64_t) { return true; }, first, {kBlock, kBlock, kBlock},
                 isovalue, first_cell, key_dims, result.block);
    });
    std::vector<std::array<std::int64_t, 3>> next;
    for (std::size_t w = 0; w < wave.size(); ++w) {
      for (int face = 0; face < 6; ++face) {
        if (!(results[w].crossed_faces >> face & 1)) continue;
        auto c = wave[w];
        c[face / 2] += face % 2 ? 1 : -1;
        if (c[face / 2] < 0 || c[face / 2] >= n_blocks[face / 2]) continue;
        if (!visited[block_id(c)]) {
          visited[block_id(c)] = 1;
          next.push_back(c);
        }
      }
      if (!results[w].block.triangles.empty()) meshed.push_back(std::move(results[w].block));
    }
    wave = std::move(next);
  }
  return merge_blocks(meshed, voxel_size, origin);
}

IsoSurface marching_cubes(const float* values, const std::array<std::int64_t, 3>& dims, double isovalue,
                          double voxel_size, const std::array<double, 3>& origin) {
  using namespace marching_cubes_detail;
  if (!std::isfinite(voxel_size) || voxel_size <= 0)
    throw InvalidInput("voxel_size must be finite and > 0, got " + std::to_string(voxel_size));
  if (!std::isfinite(isovalue)) throw InvalidInput("isovalue must be finite");
  for (double o : origin)
    if (!std::isfinite(o)) throw InvalidInput("the origin must be finite");
  validate_dense(values, dims);
  if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2) return {};
  // Blocks of 16 x 16 x (all of z) cells: z runs contiguously in memory.
  constexpr int kBlock = 16;
  const std::int64_t cells[3] = {dims[0] - 1, dims[1] - 1, dims[2] - 1};
  const std::int64_t bx = (cells[0] + kBlock - 1) / kBlock, by = (cells[1] + kBlock - 1) / kBlock;
  std::vector<Block> blocks(std::size_t(bx * by));
  const std::array<std::uint64_t, 3> key_dims{std::uint64_t(dims[0]), std::uint64_t(dims[1]), std::uint64_t(dims[2])};
  const float iso = float(isovalue);
  tbb::parallel_for(std::int64_t(0), bx * by, [&](std::int64_t b) {
    const std::array<std::int64_t, 3> lo{(b / by) * kBlock, (b % by) * kBlock, 0};
    const std::array<int, 3> size{int(std::min<std::int64_t>(kBlock, cells[0] - lo[0])),
                                  int(std::min<std::int64_t>(kBlock, cells[1] - lo[1])), int(cells[2])};
    auto corner = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
      return values[(std::size_t(i) * std::size_t(dims[1]) + std::size_t(j)) * std::size_t(dims[2]) + std::size_t(k)];
    };
    mesh_block(corner, [](std::int64_t, std::int64_t, std::int64_t) { return true; }, lo, size, iso, {0, 0, 0}, key_dims, blocks[std::size_t(b)]);
  });
  return merge_blocks(blocks, voxel_size, origin);
}

}  // namespace shapekit
