// Linear octrees as interval lists of finest-level Morton codes (see octree.hpp).
#include "shapekit/octree.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "morton.hpp"
#include "shapekit/error.hpp"

namespace shapekit::octree {

namespace {

using detail::compact_bits_by_3;
using detail::spread_bits_by_3;

struct Interval {
  std::uint64_t begin, end;  // finest codes [begin, end)
};

void check_depth(int depth) {
  if (depth < 0 || depth > kMaxDepth)
    throw InvalidInput("octree depth must lie in [0, " + std::to_string(kMaxDepth) + "], got " + std::to_string(depth));
}

std::uint64_t code_of(std::uint64_t i, std::uint64_t j, std::uint64_t k) {
  return spread_bits_by_3(i) | spread_bits_by_3(j) << 1 | spread_bits_by_3(k) << 2;
}

// The cells as sorted intervals, overlapping and touching ones joined.
std::vector<Interval> intervals(CellsView cells, int depth) {
  check_depth(depth);
  std::vector<Interval> out(cells.n);
  for (std::size_t c = 0; c < cells.n; ++c) {
    const int level = cells.levels[c];
    if (level > depth)
      throw InvalidInput("octree cell " + std::to_string(c) + " has level " + std::to_string(level) + " above depth " +
                         std::to_string(depth));
    if (cells.codes[c] >> (3 * level) != 0)
      throw InvalidInput("octree cell " + std::to_string(c) + " has code " + std::to_string(cells.codes[c]) +
                         " beyond the 8^" + std::to_string(level) + " cells of its level");
    const int shift = 3 * (depth - level);
    out[c] = {cells.codes[c] << shift, (cells.codes[c] + 1) << shift};
  }
  tbb::parallel_sort(out.begin(), out.end(), [](const Interval& a, const Interval& b) { return a.begin < b.begin; });
  std::size_t m = 0;
  for (const Interval& iv : out) {
    if (m && iv.begin <= out[m - 1].end)
      out[m - 1].end = std::max(out[m - 1].end, iv.end);
    else
      out[m++] = iv;
  }
  out.resize(m);
  return out;
}

// Disjoint, non-touching sorted intervals back to cells: at each position the largest cell
// aligned there that fits, which is maximal (its parent is not inside the interval), so the
// cells come out merged; then grouped by level (codes stay ascending within a level).
Cells to_cells(const std::vector<Interval>& list, int depth) {
  std::vector<std::pair<std::uint8_t, std::uint64_t>> found;
  for (const Interval& iv : list) {
    std::uint64_t at = iv.begin;
    while (at < iv.end) {
      int k = 0;  // cell edge 2^k finest cells: 8^k codes
      while (k < depth && at % (std::uint64_t{8} << (3 * k)) == 0 && at + (std::uint64_t{8} << (3 * k)) <= iv.end) ++k;
      found.emplace_back(std::uint8_t(depth - k), at >> (3 * k));
      at += std::uint64_t{1} << (3 * k);
    }
  }
  std::array<std::size_t, kMaxDepth + 2> start{};
  for (const auto& f : found) ++start[f.first + 1];
  for (int l = 0; l <= kMaxDepth; ++l) start[l + 1] += start[l];
  Cells out;
  out.levels.resize(found.size());
  out.codes.resize(found.size());
  for (const auto& f : found) {
    const std::size_t at = start[f.first]++;
    out.levels[at] = f.first;
    out.codes[at] = f.second;
  }
  return out;
}

// Appends [begin, end) to a sorted list, joining it to the last interval when they touch.
void append(std::vector<Interval>& out, std::uint64_t begin, std::uint64_t end) {
  if (begin >= end) return;
  if (!out.empty() && begin <= out.back().end)
    out.back().end = std::max(out.back().end, end);
  else
    out.push_back({begin, end});
}

// finest cell code of a point in the cube, or false outside it.
bool finest_code(const double* p, const double origin[3], double size, int depth, std::uint64_t& code) {
  const double scale = std::ldexp(1.0, depth);
  std::int64_t ijk[3];
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((p[a] - origin[a]) / size * scale);
    if (!(f >= 0 && f < scale)) return false;  // NaN too
    ijk[a] = static_cast<std::int64_t>(f);
  }
  code = code_of(std::uint64_t(ijk[0]), std::uint64_t(ijk[1]), std::uint64_t(ijk[2]));
  return true;
}

}  // namespace

std::vector<std::uint64_t> morton(const std::int64_t* ijk, std::size_t n) {
  std::vector<std::uint64_t> out(n);
  for (std::size_t r = 0; r < n; ++r) {
    const std::int64_t* c = ijk + 3 * r;
    for (int a = 0; a < 3; ++a)
      if (c[a] < 0 || c[a] >= (std::int64_t{1} << kMaxDepth))
        throw InvalidInput("octree cell coordinates must lie in [0, 2^" + std::to_string(kMaxDepth) + "), row " +
                           std::to_string(r) + " has " + std::to_string(c[a]));
    out[r] = code_of(std::uint64_t(c[0]), std::uint64_t(c[1]), std::uint64_t(c[2]));
  }
  return out;
}

std::vector<std::int64_t> demorton(const std::uint64_t* codes, std::size_t n) {
  std::vector<std::int64_t> out(3 * n);
  for (std::size_t r = 0; r < n; ++r)
    for (int a = 0; a < 3; ++a) out[3 * r + a] = std::int64_t(compact_bits_by_3(codes[r] >> a));
  return out;
}

Cells normalized(CellsView cells, int depth) { return to_cells(intervals(cells, depth), depth); }

Cells unite(CellsView a, CellsView b, int depth) {
  std::vector<Interval> x = intervals(a, depth), y = intervals(b, depth), out;
  out.reserve(x.size() + y.size());
  std::size_t i = 0, j = 0;
  while (i < x.size() || j < y.size()) {
    const Interval& next = (j == y.size() || (i < x.size() && x[i].begin <= y[j].begin)) ? x[i++] : y[j++];
    append(out, next.begin, next.end);
  }
  return to_cells(out, depth);
}

Cells intersect(CellsView a, CellsView b, int depth) {
  std::vector<Interval> x = intervals(a, depth), y = intervals(b, depth), out;
  std::size_t i = 0, j = 0;
  while (i < x.size() && j < y.size()) {
    append(out, std::max(x[i].begin, y[j].begin), std::min(x[i].end, y[j].end));
    if (x[i].end < y[j].end)
      ++i;
    else
      ++j;
  }
  return to_cells(out, depth);
}

Cells subtract(CellsView a, CellsView b, int depth) {
  std::vector<Interval> x = intervals(a, depth), y = intervals(b, depth), out;
  std::size_t j = 0;
  for (const Interval& iv : x) {
    std::uint64_t at = iv.begin;
    while (j < y.size() && y[j].end <= at) ++j;
    for (std::size_t k = j; k < y.size() && y[k].begin < iv.end; ++k) {
      append(out, at, y[k].begin);
      at = std::max(at, y[k].end);
    }
    append(out, at, iv.end);
  }
  return to_cells(out, depth);
}

std::vector<std::uint8_t> contains(CellsView cells, int depth, const double origin[3], double size,
                                   const double* points, std::size_t n) {
  const std::vector<Interval> list = intervals(cells, depth);
  std::vector<std::uint8_t> out(n, 0);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t r) {
    std::uint64_t code;
    if (!finest_code(points + 3 * r, origin, size, depth, code)) return;
    auto it = std::upper_bound(list.begin(), list.end(), code,
                               [](std::uint64_t c, const Interval& iv) { return c < iv.begin; });
    out[r] = it != list.begin() && code < std::prev(it)->end;
  });
  return out;
}

Cells from_points(const double* points, std::size_t n, const double origin[3], double size, int depth) {
  check_depth(depth);
  std::vector<std::uint64_t> codes(n);
  std::vector<std::uint8_t> inside(n);
  tbb::parallel_for(std::size_t(0), n,
                    [&](std::size_t r) { inside[r] = finest_code(points + 3 * r, origin, size, depth, codes[r]); });
  std::size_t m = 0;
  for (std::size_t r = 0; r < n; ++r)
    if (inside[r]) codes[m++] = codes[r];
  codes.resize(m);
  const std::vector<std::uint8_t> levels(m, std::uint8_t(depth));
  return normalized({levels.data(), codes.data(), m}, depth);
}

std::vector<double> sample_points(const std::uint64_t* codes, std::size_t n, int level, const double origin[3],
                                  double size, bool corners) {
  check_depth(level);
  const double h = size / std::ldexp(1.0, level);
  const std::size_t per = corners ? 8 : 1;
  std::vector<double> out(3 * per * n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t c) {
    double low[3];
    for (int a = 0; a < 3; ++a) low[a] = origin[a] + double(compact_bits_by_3(codes[c] >> a)) * h;
    double* o = &out[3 * per * c];
    if (!corners) {
      for (int a = 0; a < 3; ++a) o[a] = low[a] + h / 2;
      return;
    }
    for (int b = 0; b < 8; ++b)
      for (int a = 0; a < 3; ++a) o[3 * b + a] = (b >> (2 - a) & 1) ? low[a] + h : low[a];
  });
  return out;
}

Refined refine(const std::uint64_t* codes, std::size_t n, int level, int depth, double size, const double* centre,
               const double* corner_values, double lipschitz) {
  check_depth(depth);
  if (level < 0 || level > depth) throw InvalidInput("octree refine: level must lie in [0, depth]");
  const bool last = level == depth, bounded = lipschitz > 0;
  if (!last && !bounded && corner_values == nullptr)
    throw InvalidInput("octree refine: corner values are needed without a Lipschitz bound");
  const double reach = bounded ? lipschitz * size / std::ldexp(1.0, level) * std::sqrt(3.0) / 2 : 0.0;
  Refined out;
  for (std::size_t c = 0; c < n; ++c) {
    bool full, split;
    if (last) {
      full = centre[c] < 0, split = false;
    } else if (bounded) {
      split = std::abs(centre[c]) <= reach;
      full = !split && centre[c] < 0;
    } else {
      int negative = centre[c] < 0;
      for (int b = 0; b < 8; ++b) negative += corner_values[8 * c + std::size_t(b)] < 0;
      full = negative == 9, split = negative > 0 && negative < 9;
    }
    if (full) out.full.push_back(codes[c]);
    if (split)
      for (std::uint64_t b = 0; b < 8; ++b) out.children.push_back(codes[c] << 3 | b);
  }
  return out;
}

std::vector<std::uint8_t> dense(CellsView cells, int depth) {
  const std::vector<Interval> list = intervals(cells, depth);
  const std::size_t side = std::size_t{1} << depth;
  std::vector<std::uint8_t> out(side * side * side, 0);
  tbb::parallel_for(std::size_t(0), list.size(), [&](std::size_t r) {
    for (std::uint64_t code = list[r].begin; code < list[r].end; ++code) {
      const std::size_t i = compact_bits_by_3(code), j = compact_bits_by_3(code >> 1), k = compact_bits_by_3(code >> 2);
      out[(i * side + j) * side + k] = 1;
    }
  });
  return out;
}

}  // namespace shapekit::octree
