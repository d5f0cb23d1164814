// Classic marching cubes: the case table from the face rule, dense arrays in blocks, welding.
#include "shapekit/marching_cubes.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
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
    if (r % 65536 == 0) interruption_point();
    if (r == 0 || order[r].first != order[r - 1].first) {
      ++id;
      std::size_t raw = order[r].second;
      const std::size_t b =
          std::size_t(std::upper_bound(vertex_start.begin(), vertex_start.end(), raw) - vertex_start.begin()) - 1;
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
      mesh_block([&](std::int64_t i, std::int64_t j,
                     std::int64_t k) { return value(int(i - first[0]), int(j - first[1]), int(k - first[2])); },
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

namespace {

// The dense field as bits: row (i, j) holds bit k set when sample (i, j, k) is below the
// isovalue, in words of 64 along z. Cells and crossed edges are then found a word at a time
// (most of a dense field is far from the surface), and only those are visited.
struct BitField {
  std::int64_t nx, ny, nz, words;
  std::vector<std::uint64_t> bits;
  const std::uint64_t* row(std::int64_t i, std::int64_t j) const {
    return bits.data() + (std::size_t(i) * std::size_t(ny) + std::size_t(j)) * std::size_t(words);
  }
  // Word w of the row shifted down by one sample (bit k holds sample k + 1).
  static std::uint64_t next(const std::uint64_t* r, std::int64_t w, std::int64_t words) {
    return r[w] >> 1 | (w + 1 < words ? r[w + 1] << 63 : 0);
  }
  // The bits of word w that stand for samples k < limit.
  std::uint64_t valid(std::int64_t w, std::int64_t limit) const {
    const std::int64_t left = limit - 64 * w;
    return left >= 64 ? ~std::uint64_t(0) : left <= 0 ? 0 : (std::uint64_t(1) << left) - 1;
  }
};

inline int bit(const std::uint64_t* r, std::int64_t k) { return int(r[k >> 6] >> (k & 63) & 1); }

// Crossed edges of corner layer i, word w of row j: along x (to layer i + 1), y and z.
struct EdgeWords {
  std::uint64_t x, y, z;
};
inline EdgeWords edge_words(const BitField& f, std::int64_t i, std::int64_t j, std::int64_t w) {
  const std::uint64_t* r = f.row(i, j);
  EdgeWords e{0, 0, 0};
  if (i + 1 < f.nx) e.x = (r[w] ^ f.row(i + 1, j)[w]) & f.valid(w, f.nz);
  if (j + 1 < f.ny) e.y = (r[w] ^ f.row(i, j + 1)[w]) & f.valid(w, f.nz);
  e.z = (r[w] ^ BitField::next(r, w, f.words)) & f.valid(w, f.nz - 1);
  return e;
}

// Cells of cell row (i, j) with corners on both sides, word w.
inline std::uint64_t active_cells(const std::uint64_t* r00, const std::uint64_t* r10, const std::uint64_t* r01,
                                  const std::uint64_t* r11, std::int64_t w, const BitField& f) {
  const std::uint64_t any = r00[w] | r10[w] | r01[w] | r11[w];
  const std::uint64_t all = r00[w] & r10[w] & r01[w] & r11[w];
  const std::uint64_t any1 = BitField::next(r00, w, f.words) | BitField::next(r10, w, f.words) |
                             BitField::next(r01, w, f.words) | BitField::next(r11, w, f.words);
  const std::uint64_t all1 = BitField::next(r00, w, f.words) & BitField::next(r10, w, f.words) &
                             BitField::next(r01, w, f.words) & BitField::next(r11, w, f.words);
  return (any | any1) & ~(all & all1) & f.valid(w, f.nz - 1);
}

inline int cell_config(const std::uint64_t* r00, const std::uint64_t* r10, const std::uint64_t* r01,
                       const std::uint64_t* r11, std::int64_t k) {
  return bit(r00, k) | bit(r10, k) << 1 | bit(r01, k) << 2 | bit(r11, k) << 3 | bit(r00, k + 1) << 4 |
         bit(r10, k + 1) << 5 | bit(r01, k + 1) << 6 | bit(r11, k + 1) << 7;
}

// Numbers the crossed edges of corner layer i from `next` on, in the order (j, k, axis), writing
// each id into map (3 per corner) and, when `points` is given, the vertex (world units).
void number_layer(const BitField& f, const float* values, std::int64_t i, Index next, std::int32_t* map, double* points,
                  float iso, double voxel_size, const std::array<double, 3>& origin) {
  const std::size_t ny = std::size_t(f.ny), nz = std::size_t(f.nz);
  const float* a = values + std::size_t(i) * ny * nz;
  for (std::int64_t j = 0; j < f.ny; ++j)
    for (std::int64_t w = 0; w < f.words; ++w) {
      const EdgeWords e = edge_words(f, i, j, w);
      for (std::uint64_t any = e.x | e.y | e.z; any; any &= any - 1) {
        const int b = __builtin_ctzll(any);
        const std::int64_t k = 64 * w + b;
        const std::size_t at = std::size_t(j) * nz + std::size_t(k);
        const std::size_t step[3] = {ny * nz, nz, 1};
        const std::uint64_t crossed[3] = {e.x, e.y, e.z};
        for (int axis = 0; axis < 3; ++axis) {
          if (!(crossed[axis] >> b & 1)) continue;
          map[3 * at + std::size_t(axis)] = next;
          if (points) {
            const float v0 = a[at], v1 = a[at + step[axis]];
            const double t = (double(iso) - v0) / (double(v1) - v0);
            double p[3] = {double(i), double(j), double(k)};
            p[axis] += t;
            double* out = points + 3 * std::size_t(next);
            for (int c = 0; c < 3; ++c) out[c] = origin[c] + voxel_size * p[c];
          }
          ++next;
        }
      }
    }
}

}  // namespace

IsoSurface marching_cubes(const float* values, const std::array<std::int64_t, 3>& dims, double isovalue,
                          double voxel_size, const std::array<double, 3>& origin) {
  using namespace marching_cubes_detail;
  if (!std::isfinite(voxel_size) || voxel_size <= 0)
    throw InvalidInput("voxel_size must be finite and > 0, got " + std::to_string(voxel_size));
  if (!std::isfinite(isovalue)) throw InvalidInput("isovalue must be finite");
  for (double o : origin)
    if (!std::isfinite(o)) throw InvalidInput("the origin must be finite");
  for (std::int64_t d : dims)
    if (d < 0) throw InvalidInput("dense dimensions must be >= 0");
  if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2) {
    validate_dense(values, dims);
    return {};
  }
  const CaseTable& table = case_table();
  std::array<std::uint8_t, 256> n_corners{};  // 3 x the triangles of each configuration
  for (int c = 0; c < 256; ++c)
    while (table.triangles[std::size_t(c)][n_corners[std::size_t(c)]] >= 0) ++n_corners[std::size_t(c)];
  const float iso = float(isovalue);
  const std::int64_t nx = dims[0], ny = dims[1], nz = dims[2];
  BitField f{nx, ny, nz, (nz + 63) / 64, {}};
  f.bits.assign(std::size_t(nx) * std::size_t(ny) * std::size_t(f.words), 0);
  // The bits, with the finiteness check.
  std::atomic<bool> finite{true};
  // Progress: the x layers of the bits, then the chunks of pass 2 weighted 8 layers each.
  ProgressCounter layers_done(2 * std::size_t(nx));
  tbb::parallel_for(std::int64_t(0), nx, [&](std::int64_t i) {
    layers_done.add();
    interruption_point();
    bool ok = true;
    for (std::int64_t j = 0; j < ny; ++j) {
      const float* v = values + (std::size_t(i) * std::size_t(ny) + std::size_t(j)) * std::size_t(nz);
      std::uint64_t* r = f.bits.data() + (std::size_t(i) * std::size_t(ny) + std::size_t(j)) * std::size_t(f.words);
      for (std::int64_t w = 0; w < f.words; ++w) {
        const std::int64_t k0 = 64 * w, n = std::min<std::int64_t>(64, nz - k0);
        std::uint64_t word = 0;
        for (std::int64_t b = 0; b < n; ++b) {
          ok &= std::isfinite(v[k0 + b]);
          word |= std::uint64_t(v[k0 + b] < iso) << b;
        }
        r[w] = word;
      }
    }
    if (!ok) finite = false;
  });
  if (!finite) validate_dense(values, dims);  // throws, naming the first non-finite sample
  // Pass 1, per x layer: the crossed edges owned by corner layer i, the triangle corners of cell layer i.
  std::vector<Index> edges(std::size_t(nx) + 1, 0);
  std::vector<std::size_t> corners(std::size_t(nx), 0);
  tbb::parallel_for(std::int64_t(0), nx, [&](std::int64_t i) {
    Index n_edges = 0;
    std::size_t n = 0;
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t w = 0; w < f.words; ++w) {
        const EdgeWords e = edge_words(f, i, j, w);
        n_edges += Index(__builtin_popcountll(e.x) + __builtin_popcountll(e.y) + __builtin_popcountll(e.z));
        if (i + 1 >= nx || j + 1 >= ny) continue;
        const std::uint64_t *r00 = f.row(i, j), *r10 = f.row(i + 1, j), *r01 = f.row(i, j + 1),
                            *r11 = f.row(i + 1, j + 1);
        for (std::uint64_t cells = active_cells(r00, r10, r01, r11, w, f); cells; cells &= cells - 1)
          n += n_corners[std::size_t(cell_config(r00, r10, r01, r11, 64 * w + __builtin_ctzll(cells)))];
      }
    edges[std::size_t(i) + 1] = n_edges;
    corners[std::size_t(i)] = n;
  });
  for (std::size_t i = 0; i < std::size_t(nx); ++i) edges[i + 1] += edges[i];
  std::vector<std::size_t> corner_start(std::size_t(nx) + 1, 0);
  for (std::size_t i = 0; i < std::size_t(nx); ++i) corner_start[i + 1] = corner_start[i] + corners[i];
  IsoSurface out;
  out.points.resize(3 * std::size_t(edges.back()));
  out.triangles.resize(corner_start.back());
  // Pass 2, chunks of cell layers: each numbers its corner layers (writing the vertices of
  // those it owns) and emits its cells' triangles from the maps of the two layers around.
  constexpr std::int64_t kChunk = 8;
  const std::int64_t cell_layers = nx - 1;
  const std::size_t layer_size = std::size_t(ny) * std::size_t(nz);
  tbb::parallel_for(std::int64_t(0), (cell_layers + kChunk - 1) / kChunk, [&](std::int64_t c) {
    interruption_point();
    const std::int64_t first = c * kChunk, last = std::min(cell_layers, first + kChunk);
    layers_done.add(std::size_t(last - first));
    // Only the entries of crossed edges are written and read: no initialisation needed.
    std::unique_ptr<std::int32_t[]> lower(new std::int32_t[3 * layer_size]), upper(new std::int32_t[3 * layer_size]);
    number_layer(f, values, first, edges[std::size_t(first)], lower.get(), out.points.data(), iso, voxel_size, origin);
    for (std::int64_t i = first; i < last; ++i) {
      // Corner layer i + 1 is written by this chunk unless it starts the next one.
      const bool owns = i + 1 < last || i + 1 == cell_layers;
      number_layer(f, values, i + 1, edges[std::size_t(i) + 1], upper.get(), owns ? out.points.data() : nullptr, iso,
                   voxel_size, origin);
      Index* tri = out.triangles.data() + corner_start[std::size_t(i)];
      const std::int32_t* maps[2] = {lower.get(), upper.get()};
      for (std::int64_t j = 0; j + 1 < ny; ++j) {
        const std::uint64_t *r00 = f.row(i, j), *r10 = f.row(i + 1, j), *r01 = f.row(i, j + 1),
                            *r11 = f.row(i + 1, j + 1);
        for (std::int64_t w = 0; w < f.words; ++w)
          for (std::uint64_t cells = active_cells(r00, r10, r01, r11, w, f); cells; cells &= cells - 1) {
            const std::int64_t k = 64 * w + __builtin_ctzll(cells);
            const int config = cell_config(r00, r10, r01, r11, k);
            const std::size_t at = std::size_t(j) * std::size_t(nz) + std::size_t(k);
            for (const std::int8_t* e = table.triangles[std::size_t(config)].data(); *e >= 0; ++e) {
              const int corner = table.edge_corner[std::size_t(*e)], axis = table.edge_axis[std::size_t(*e)];
              const std::size_t where =
                  at + std::size_t(corner >> 1 & 1) * std::size_t(nz) + std::size_t(corner >> 2 & 1);
              *tri++ = maps[corner & 1][3 * where + std::size_t(axis)];
            }
          }
      }
      std::swap(lower, upper);
    }
  });
  return out;
}

}  // namespace shapekit
