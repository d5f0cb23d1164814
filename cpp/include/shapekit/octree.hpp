#pragma once
// Linear octrees: the voxel representation's memory saver. A cube (origin, size) is divided
// `depth` times into octants; a solid is the set of its full cells, each kept as its level
// (0: the whole cube) and its Morton code at that level (x, y, z bits interleaved, x lowest).
// A normalized set has no cell inside another and no eight full siblings (they are merged into
// their parent), sorted by (level, code): the unique smallest set of cells for its occupancy.
//
// Every operation works on the cells as intervals of finest-level Morton codes (a cell of
// level l and code c covers [c << 3(depth - l), (c + 1) << 3(depth - l))): sets become sorted,
// disjoint interval lists, Booleans are linear merges of two lists, and an interval list goes
// back to cells by taking at each position the largest aligned cell that fits (which yields
// exactly the merged cells). Point queries are binary searches. All of it is O(n log n) in
// the cells, threaded over points and cells where it pays.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace shapekit::octree {

constexpr int kMaxDepth = 20;  // 3 * 20 = 60 bits of Morton code

struct CellsView {
  const std::uint8_t* levels = nullptr;
  const std::uint64_t* codes = nullptr;
  std::size_t n = 0;
};

struct Cells {
  std::vector<std::uint8_t> levels;
  std::vector<std::uint64_t> codes;
  std::size_t size() const { return codes.size(); }
  CellsView view() const { return {levels.data(), codes.data(), codes.size()}; }
};

// (n,) Morton codes of (n, 3) cell coordinates, each in [0, 2^kMaxDepth); throws InvalidInput
// naming the first row out of range.
std::vector<std::uint64_t> morton(const std::int64_t* ijk, std::size_t n);
// (n, 3) cell coordinates of Morton codes (codes below 2^60).
std::vector<std::int64_t> demorton(const std::uint64_t* codes, std::size_t n);

// Sorted, unique, covered cells dropped, siblings merged. Throws InvalidInput on a level above
// depth or a code beyond its level's 8^level cells.
Cells normalized(CellsView cells, int depth);

// Exact Booleans of two cell sets of the same cube and depth (inputs need not be normalized;
// results are).
Cells unite(CellsView a, CellsView b, int depth);
Cells intersect(CellsView a, CellsView b, int depth);
Cells subtract(CellsView a, CellsView b, int depth);

// Per point (n, 3): 1 if it lies in a cell of the normalized set (cells closed at their low
// faces, open at their high ones), else 0; points outside the cube or not finite are outside.
std::vector<std::uint8_t> contains(CellsView cells, int depth, const double origin[3], double size,
                                   const double* points, std::size_t n);

// The finest cells holding at least one of the (n, 3) points (points outside the cube are
// dropped), merged.
Cells from_points(const double* points, std::size_t n, const double origin[3], double size, int depth);

// One level of a top-down build from a function. sample_points: the centres (n, 3) of the
// cells `codes` at `level`, or with `corners` their eight corners (n * 8, 3; corner b at
// offsets (b >> 2 & 1, b >> 1 & 1, b & 1) cell edges). refine: from the function's values at the
// centres (n) and, unless lipschitz > 0 or level == depth, at the corners (n * 8), the cells that
// are full (all nine values negative; at level == depth, the centre's) and the children of the
// cells to split (some but not all negative). With a Lipschitz bound L > 0 the centre decides:
// a cell is split where |centre value| <= L times its half-diagonal, else it is full or empty by
// the centre's sign (corners are not needed).
std::vector<double> sample_points(const std::uint64_t* codes, std::size_t n, int level, const double origin[3],
                                  double size, bool corners);
struct Refined {
  std::vector<std::uint64_t> full;      // codes at this level
  std::vector<std::uint64_t> children;  // codes at level + 1
};
Refined refine(const std::uint64_t* codes, std::size_t n, int level, int depth, double size, const double* centre,
               const double* corner_values, double lipschitz);

// (2^depth)^3 occupancy of the finest cells, x-major ([i][j][k] at (i * 2^depth + j) * 2^depth + k).
std::vector<std::uint8_t> dense(CellsView cells, int depth);

}  // namespace shapekit::octree
