#pragma once
// Classic marching cubes (Lorensen and Cline 1987) on sampled scalar fields.
//
// The case table is built once from a face rule rather than typed in: on every cube face the
// crossed edges are joined so that corners below the isovalue ("inside") are cut off one by
// one (on an ambiguous face, whose two inside corners are diagonal, they stay separate). The
// rule depends only on the face's own four corners, so the two cubes sharing a face always
// cut it the same way: a closed level surface gives a watertight, edge- and vertex-manifold
// mesh (every edge in two triangles, every vertex's triangles one disk). The loops are
// triangulated (never with a diagonal joining two edges of one face, which the neighbouring
// cube might draw too) into triangles wound counter-clockwise seen from the side above the isovalue
// (outward, for a signed distance). One vertex per crossed grid edge, shared by every cube
// around it, placed by linear interpolation.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {

// Triangles out of marching cubes: points (3 doubles each, world units) and (3 indices each).
struct IsoSurface {
  std::vector<double> points;
  std::vector<Index> triangles;
};

// Marching cubes of a dense x-major float array (numpy C order, shape dims = (nx, ny, nz)):
// sample [i][j][k] sits at origin + voxel_size * (i, j, k). Threaded over blocks of cells.
// Throws InvalidInput for a non-finite sample (naming its index) or a bad voxel size.
// O(nx ny nz) plus O(V log V) to weld the vertices of neighbouring blocks.
IsoSurface marching_cubes(const float* values, const std::array<std::int64_t, 3>& dims, double isovalue,
                          double voxel_size, const std::array<double, 3>& origin);

namespace marching_cubes_detail {

// Triangles of one cube configuration (bit c set when corner c is inside, corner c at
// offset (c & 1, c >> 1 & 1, c >> 2 & 1)) as edge ids, three per triangle. Edge e runs along
// axis e / 4 from corner edge_corner(e).
struct CaseTable {
  std::array<std::array<std::int8_t, 36>, 256> triangles;  // -1 terminated
  std::array<std::uint8_t, 12> edge_axis;
  std::array<std::uint8_t, 12> edge_corner;
};
const CaseTable& case_table();

// Vertices and triangles of a block of cells, vertices keyed by their global grid edge.
struct Block {
  std::vector<std::uint64_t> keys;
  std::vector<double> points;            // index space
  std::vector<std::uint32_t> triangles;  // into this block's vertices
};

// The cells whose lowest corner lies in [lo, lo + n) (global index space) and for which
// keep(i, j, k) holds. corner(i, j, k) returns the sample at a global corner; it is read once
// per corner of the block. Edge keys are ((x - key_min.x) * key_dims.y + ...) * 3 + axis for
// the edge's lower corner.
template <class Corner, class Keep>
void mesh_block(Corner&& corner, Keep&& keep, const std::array<std::int64_t, 3>& lo, const std::array<int, 3>& n,
                float isovalue, const std::array<std::int64_t, 3>& key_min,
                const std::array<std::uint64_t, 3>& key_dims, Block& out) {
  const CaseTable& table = case_table();
  const int cx = n[0] + 1, cy = n[1] + 1, cz = n[2] + 1;
  std::vector<float> v(std::size_t(cx) * cy * cz);
  for (int i = 0; i < cx; ++i)
    for (int j = 0; j < cy; ++j)
      for (int k = 0; k < cz; ++k) v[(std::size_t(i) * cy + j) * cz + k] = corner(lo[0] + i, lo[1] + j, lo[2] + k);
  std::vector<std::int32_t> local(v.size() * 3, -1);  // block vertex of each (corner, axis) edge
  auto at = [&](int i, int j, int k) { return v[(std::size_t(i) * cy + j) * cz + k]; };
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k) {
        int config = 0;
        for (int c = 0; c < 8; ++c)
          if (at(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2 & 1)) < isovalue) config |= 1 << c;
        if (config == 0 || config == 255 || !keep(lo[0] + i, lo[1] + j, lo[2] + k)) continue;
        for (const std::int8_t* e = table.triangles[config].data(); *e >= 0; ++e) {
          const int c = table.edge_corner[*e], axis = table.edge_axis[*e];
          const int pi = i + (c & 1), pj = j + (c >> 1 & 1), pk = k + (c >> 2 & 1);
          std::int32_t& id = local[((std::size_t(pi) * cy + pj) * cz + pk) * 3 + axis];
          if (id < 0) {
            id = std::int32_t(out.keys.size());
            const float v0 = at(pi, pj, pk);
            const float v1 = at(pi + (axis == 0), pj + (axis == 1), pk + (axis == 2));
            const double t = (double(isovalue) - v0) / (double(v1) - v0);
            const std::int64_t g[3] = {lo[0] + pi, lo[1] + pj, lo[2] + pk};
            double p[3] = {double(g[0]), double(g[1]), double(g[2])};
            p[axis] += t;
            out.points.insert(out.points.end(), {p[0], p[1], p[2]});
            out.keys.push_back(
                ((std::uint64_t(g[0] - key_min[0]) * key_dims[1] + std::uint64_t(g[1] - key_min[1])) * key_dims[2] +
                 std::uint64_t(g[2] - key_min[2])) *
                    3 +
                std::uint64_t(axis));
          }
          out.triangles.push_back(std::uint32_t(id));
        }
      }
}

// Welds the blocks' vertices by key (a vertex on a block face appears in both blocks) and maps
// index-space points to world points origin + voxel_size * p. O(V log V), threaded sort.
IsoSurface merge_blocks(std::vector<Block>& blocks, double voxel_size, const std::array<double, 3>& origin);

}  // namespace marching_cubes_detail

// Marching cubes of a function sampled on demand, only where its surface passes. The grid's
// cells are grouped in blocks of kContourBlock^3; block b covers the cells whose lowest corner
// is first_cell + kContourBlock * b (global index space, world point origin + voxel_size * index).
// sample(b, values) fills the (kContourBlock + 1)^3 corner samples of block b, x-major; it is
// called from many threads. The seed blocks are meshed first, then, wave after wave, every
// unvisited block across a face of a meshed block on which the samples straddle the isovalue.
// A crossed grid edge lies on the faces of all the blocks around it, so every cell around it is
// meshed and the surface is closed unless it leaves the n_blocks grid.
// O(B (kContourBlock + 1)^3 samples) for B blocks visited, plus the welding of merge_blocks.
constexpr int kContourBlock = 8;
using BlockSampler = std::function<void(const std::array<std::int64_t, 3>& block, float* values)>;
IsoSurface contour_blocks(const BlockSampler& sample, std::vector<std::array<std::int64_t, 3>> seeds,
                          const std::array<std::int64_t, 3>& n_blocks, const std::array<std::int64_t, 3>& first_cell,
                          float isovalue, double voxel_size, const std::array<double, 3>& origin);

}  // namespace shapekit
