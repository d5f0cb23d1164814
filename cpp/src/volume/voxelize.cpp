// Solid voxelization of closed meshes into shapekit::Volume: bool occupancy by the winding
// number along voxel columns, and uint8 coverage from the exact level set.
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "volume/detail.hpp"

namespace shapekit {

using namespace volume::detail;

namespace {

// One surface crossing of a voxel column (i, j) (index space, centres at integers): from
// voxel k = start on, the winding number changes by delta.
struct ColumnEvent {
  std::uint64_t column;  // leaf column (i >> 3, j >> 3), then (i & 7, j & 7): see column_key
  std::int32_t start;
  std::int32_t delta;
  bool operator<(const ColumnEvent& o) const { return column != o.column ? column < o.column : start < o.start; }
};

constexpr int kColumnBits = 21;

std::uint64_t column_key(std::uint64_t u, std::uint64_t v) {
  return ((u >> 3) << (kColumnBits - 3) | (v >> 3)) << 6 | (u & 7) << 3 | (v & 7);
}

// Whether the column point x (2-D) lies in the counter-clockwise triangle's half-plane left of
// edge p -> q, points on the edge decided as if x were moved by (eps, eps^2): the same answer
// from both triangles of an edge, so each column crosses a closed surface an even number of
// times. The edge function is evaluated from the lexicographically smaller end, so the two
// directions give exactly opposite values.
double edge_value(const double* p, const double* q, const double* x) {
  const bool forward = p[0] < q[0] || (p[0] == q[0] && p[1] < q[1]);
  const double* a = forward ? p : q;
  const double* b = forward ? q : p;
  const double e = (b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0]);
  return forward ? e : -e;
}

bool left_of(const double* p, const double* q, const double* x) {
  const double value = edge_value(p, q, x);
  if (value != 0) return value > 0;
  const double dx = q[0] - p[0], dy = q[1] - p[1];
  return dy < 0 || (dy == 0 && dx > 0);
}

// Calls visit(i, j, x) for every column point x = (i, j) (whole index coordinates) in the
// box of the triangle's projection t (index space).
template <class Visit>
void for_column_points(const double (&t)[3][3], Visit&& visit) {
  const std::int64_t i0 = std::int64_t(std::ceil(std::min({t[0][0], t[1][0], t[2][0]})));
  const std::int64_t i1 = std::int64_t(std::floor(std::max({t[0][0], t[1][0], t[2][0]})));
  const std::int64_t j0 = std::int64_t(std::ceil(std::min({t[0][1], t[1][1], t[2][1]})));
  const std::int64_t j1 = std::int64_t(std::floor(std::max({t[0][1], t[1][1], t[2][1]})));
  for (std::int64_t i = i0; i <= i1; ++i)
    for (std::int64_t j = j0; j <= j1; ++j) {
      const double x[2] = {double(i), double(j)};
      visit(i, j, x);
    }
}

// The voxel centres (i, j, k) on a vertical triangle t (index space, its projection a segment):
// on each column point exactly on the segment, the whole heights between the lowest and highest
// point of the triangle over it.
template <class Mark>
void mark_vertical_triangle(const double (&t)[3][3], Mark&& mark) {
  for_column_points(t, [&](std::int64_t i, std::int64_t j, const double* x) {
    double z_lo = HUGE_VAL, z_hi = -HUGE_VAL;
    for (int e = 0; e < 3; ++e) {
      const double* p = t[e];
      const double* q = t[(e + 1) % 3];
      if (edge_value(p, q, x) != 0) continue;  // the column misses this edge's line
      const double dx = q[0] - p[0], dy = q[1] - p[1];
      const double along = std::abs(dx) >= std::abs(dy) ? dx : dy;
      if (along == 0) {  // a vertical edge: where the column is on it, both its ends
        if (p[0] == x[0] && p[1] == x[1]) z_lo = std::min({z_lo, p[2], q[2]}), z_hi = std::max({z_hi, p[2], q[2]});
        continue;
      }
      const double s = std::abs(dx) >= std::abs(dy) ? (x[0] - p[0]) / dx : (x[1] - p[1]) / dy;
      if (s < 0 || s > 1) continue;
      const double z = p[2] + s * (q[2] - p[2]);
      z_lo = std::min(z_lo, z), z_hi = std::max(z_hi, z);
    }
    if (!(z_lo <= z_hi)) return;
    for (std::int64_t k = std::int64_t(std::ceil(z_lo)); k <= std::int64_t(std::floor(z_hi)); ++k)
      mark(i, j, std::int32_t(k));
  });
}

}  // namespace

// Solid voxelization by column crossings: every triangle adds, to each voxel column whose
// centre line (x = i, y = j in index space) passes through its projection, the crossing's
// height rounded to the voxel where it takes effect (entering where the normal points down,
// leaving where it points up; a centre on the surface counts inside); each column's sorted
// crossings give the runs with winding number > 0. Leaves of 8^3 are built per leaf column
// in parallel, full ones stored as tiles (then pruned into larger tiles). O(F + columns x
// crossings log + inside voxels / 64), no distance queries.
Volume Volume::mesh_to_occupancy(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size) {
  init_openvdb();
  check_voxel_size(voxel_size);
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  if (faces.n_faces == 0) throw InvalidInput("the mesh has no faces: there is no surface to convert");
  const IndexBox box = index_box(points, n_vertices, voxel_size, 2.0, "mesh to occupancy");
  // Column indices from a corner aligned to the 8^3 leaves.
  const std::int64_t ilo = ((std::int64_t(std::floor(box.lo[0])) - 1) >> 3) * 8;
  const std::int64_t jlo = ((std::int64_t(std::floor(box.lo[1])) - 1) >> 3) * 8;
  for (int a = 0; a < 2; ++a)
    if (box.hi[a] - box.lo[a] > double(1 << kColumnBits) - 8)
      throw InvalidInput(std::string("mesh to occupancy: the mesh spans more than 2^21 voxels along ") + "xy"[a] +
                         "; use a larger voxel size");
  const double scale = 1.0 / voxel_size;
  tbb::enumerable_thread_specific<std::vector<ColumnEvent>> local;
  // Progress: the faces' crossings to 0.5, the sort to 0.6, the leaf columns to 1.
  std::optional<ProgressStage> stage(std::in_place, 0.0, 0.5);
  ProgressCounter faces_done(faces.n_faces);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.n_faces, 2048), [&](const auto& r) {
    interruption_point();
    faces_done.add(r.size());
    auto& events = local.local();
    auto at = [&](Index v, double* out) {
      for (int a = 0; a < 3; ++a) out[a] = points[3 * std::size_t(v) + std::size_t(a)] * scale;
    };
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const Index* c = faces.indices + faces.offsets[f];
      double t[3][3];
      at(c[0], t[0]);
      for (Index n = 1; n + 1 < faces.size(f); ++n) {
        at(c[n], t[1]);
        at(c[n + 1], t[2]);
        const double e1[3] = {t[1][0] - t[0][0], t[1][1] - t[0][1], t[1][2] - t[0][2]};
        const double e2[3] = {t[2][0] - t[0][0], t[2][1] - t[0][1], t[2][2] - t[0][2]};
        const double nx = e1[1] * e2[2] - e1[2] * e2[1], ny = e1[2] * e2[0] - e1[0] * e2[2],
                     nz = e1[0] * e2[1] - e1[1] * e2[0];
        if (!(nz != 0)) {  // vertical: no column crosses it, but its own centres are inside
          mark_vertical_triangle(t, [&](std::int64_t i, std::int64_t j, std::int32_t k) {
            events.push_back({column_key(std::uint64_t(i - ilo), std::uint64_t(j - jlo)), k, 0});
          });
          continue;
        }
        const double* p0 = t[0];
        const double* p1 = nz > 0 ? t[1] : t[2];
        const double* p2 = nz > 0 ? t[2] : t[1];
        const bool enter = nz < 0;
        for_column_points(t, [&](std::int64_t i, std::int64_t j, const double* x) {
          const bool crossed = left_of(p0, p1, x) && left_of(p1, p2, x) && left_of(p2, p0, x);
          if (!crossed && !(edge_value(p0, p1, x) >= 0 && edge_value(p1, p2, x) >= 0 && edge_value(p2, p0, x) >= 0))
            return;
          const double z = t[0][2] - (nx * (x[0] - t[0][0]) + ny * (x[1] - t[0][1])) / nz;
          const std::uint64_t key = column_key(std::uint64_t(i - ilo), std::uint64_t(j - jlo));
          // A centre on the triangle (its closed projection, at a whole height) is inside
          // even where the column's crossing went to the neighbouring triangle.
          if (z == std::floor(z) && std::abs(z) < 2147483647.0) events.push_back({key, std::int32_t(z), 0});
          if (!crossed) return;
          // Entering at z: the voxels k >= z are past it; leaving: the voxels k > z.
          const std::int32_t start = enter ? std::int32_t(std::ceil(z)) : std::int32_t(std::floor(z)) + 1;
          events.push_back({key, start, enter ? 1 : -1});
        });
      }
    }
  });
  std::vector<ColumnEvent> events;
  {
    std::size_t total = 0;
    for (auto& l : local) total += l.size();
    events.reserve(total);
    for (auto& l : local) events.insert(events.end(), l.begin(), l.end());
  }
  interruption_point();
  stage.reset();
  stage.emplace(0.5, 0.6);
  tbb::parallel_sort(events.begin(), events.end());
  stage.reset();
  interruption_point();
  // Groups of events by leaf column.
  std::vector<std::size_t> group_start;
  for (std::size_t e = 0; e < events.size(); ++e)
    if (e == 0 || (events[e].column >> 6) != (events[e - 1].column >> 6)) group_start.push_back(e);
  group_start.push_back(events.size());
  using Leaf = BoolGrid::TreeType::LeafNodeType;
  struct Built {
    std::vector<Leaf*> leaves;
    std::vector<Coord> tiles;  // leaf-sized regions wholly inside
  };
  std::vector<Built> built(group_start.size() - 1);
  // A cancelled build frees the leaves made so far (they belong to no grid yet).
  struct FreeLeaves {
    std::vector<Built>& built;
    bool owned = true;
    ~FreeLeaves() {
      if (owned)
        for (auto& b : built)
          for (Leaf* leaf : b.leaves) delete leaf;
    }
  } free_leaves{built};
  stage.emplace(0.6, 1.0);
  ProgressCounter columns_done(built.size());
  tbb::parallel_for(std::size_t(0), built.size(), [&](std::size_t g) {
    interruption_point();
    columns_done.add();
    const std::size_t first = group_start[g], last = group_start[g + 1];
    const std::uint64_t leaf_column = events[first].column >> 6;
    const std::int64_t ci = std::int64_t(leaf_column >> (kColumnBits - 3)) * 8 + ilo;
    const std::int64_t cj = std::int64_t(leaf_column & ((std::uint64_t(1) << (kColumnBits - 3)) - 1)) * 8 + jlo;
    // Inside runs [k0, k1) of each column, then the leaves they touch, keyed by leaf z.
    std::vector<std::pair<std::int64_t, Leaf*>> leaves;  // (z >> 3, leaf), in creation order
    auto leaf_at = [&](std::int64_t kz) -> Leaf* {
      for (auto it = leaves.rbegin(); it != leaves.rend(); ++it)
        if (it->first == kz) return it->second;
      Leaf* leaf = new Leaf(Coord(int(ci), int(cj), int(kz * 8)), false, false);
      leaves.push_back({kz, leaf});
      return leaf;
    };
    // Floor division by 8 for negative k too.
    auto block = [](std::int64_t k) { return k >= 0 ? k / 8 : -((-k + 7) / 8); };
    std::size_t e = first;
    while (e < last) {
      const std::uint64_t column = events[e].column;
      const int du = int(column >> 3 & 7), dv = int(column & 7);
      int winding = 0;
      std::int64_t run_start = 0;
      for (; e < last && events[e].column == column;) {
        const std::int32_t k = events[e].start;
        const int before = winding;
        for (; e < last && events[e].column == column && events[e].start == k; ++e) {
          winding += events[e].delta;
          if (events[e].delta == 0) {  // a centre on the surface
            const std::int64_t kz = block(k);
            leaf_at(kz)->setValueOn(openvdb::Index(du << 6 | dv << 3 | int(k - kz * 8)), true);
          }
        }
        if (before <= 0 && winding > 0) run_start = k;
        if (before > 0 && winding <= 0) {
          for (std::int64_t kk = run_start; kk < k;) {
            const std::int64_t kz = block(kk), end = std::min<std::int64_t>(k, kz * 8 + 8);
            Leaf* leaf = leaf_at(kz);
            for (; kk < end; ++kk) leaf->setValueOn(openvdb::Index(du << 6 | dv << 3 | int(kk - kz * 8)), true);
          }
        }
      }
    }
    for (auto& [kz, leaf] : leaves) {
      if (leaf->onVoxelCount() == Leaf::SIZE) {
        built[g].tiles.push_back(leaf->origin());
        delete leaf;
      } else {
        built[g].leaves.push_back(leaf);
      }
    }
  });
  auto mask = BoolGrid::create(false);
  mask->setTransform(make_transform(voxel_size, {0, 0, 0}));
  free_leaves.owned = false;  // from here on the tree owns them
  for (auto& b : built) {
    for (Leaf* leaf : b.leaves) mask->tree().addLeaf(leaf);
    for (const Coord& c : b.tiles) mask->tree().addTile(1, c, true, true);
  }
  openvdb::tools::prune(mask->tree());
  auto impl = std::make_unique<Impl>();
  impl->mask = mask;
  return Volume(std::move(impl));
}

Volume Volume::mesh_to_coverage(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                                int supersample) {
  if (supersample < 1 || supersample > 16)
    throw InvalidInput("supersample must be in 1..16 sub-points per axis, got " + std::to_string(supersample));
  const FloatGrid::Ptr phi = exact_level_set_grid(points, n_vertices, faces, voxel_size, 3.0);
  const BoolGrid::Ptr inside = openvdb::tools::sdfInteriorMask(*phi, 0.0f);
  auto coverage = UInt8Grid::create(0);
  coverage->setTransform(phi->transform().copy());
  // Active: every inside voxel or tile, and the band's outside voxels (some are partly inside).
  coverage->tree().topologyUnion(inside->tree());
  coverage->tree().topologyUnion(phi->tree());
  for (auto it = coverage->tree().beginValueOn(); it; ++it)
    if (!it.isVoxelValue()) it.setValue(255);  // inside tiles
  const float h = float(kHalfDiagonal * voxel_size);
  const int s = supersample;
  const double full = double(s) * s * s;
  openvdb::tree::LeafManager<UInt8Grid::TreeType> leaves(coverage->tree());
  // Per voxel O(1) when |phi| >= h, else s^3 trilinear samples (8 lookups each).
  leaves.foreach ([&](UInt8Grid::TreeType::LeafNodeType& leaf, std::size_t) {
    FloatGrid::ConstAccessor acc = phi->getConstAccessor();
    for (auto v = leaf.beginValueOn(); v; ++v) {
      const Coord c = v.getCoord();
      const float centre = acc.getValue(c);
      if (centre <= -h) {
        v.setValue(255);
        continue;
      }
      if (centre >= h) {
        v.setValue(0);
        v.setValueOff();
        continue;
      }
      // phi at the 27 lattice points around the voxel, then trilinear at the sub-points.
      float p[3][3][3];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          for (int d = 0; d < 3; ++d) p[a][b][d] = acc.getValue(c.offsetBy(a - 1, b - 1, d - 1));
      int count = 0;
      for (int a = 0; a < s; ++a)
        for (int b = 0; b < s; ++b)
          for (int d = 0; d < s; ++d) {
            const double o[3] = {(a + 0.5) / s - 0.5, (b + 0.5) / s - 0.5, (d + 0.5) / s - 0.5};
            int base[3];
            double f[3];
            for (int x = 0; x < 3; ++x) {
              base[x] = o[x] < 0 ? 0 : 1;
              f[x] = o[x] < 0 ? o[x] + 1 : o[x];
            }
            double value = 0;
            for (int corner = 0; corner < 8; ++corner) {
              const int dx = corner & 1, dy = corner >> 1 & 1, dz = corner >> 2 & 1;
              value += (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]) *
                       p[base[0] + dx][base[1] + dy][base[2] + dz];
            }
            count += value < 0;
          }
      const std::uint8_t q = std::uint8_t(std::lround(255.0 * count / full));
      v.setValue(q);
      if (q == 0) v.setValueOff();
    }
  });
  openvdb::tools::prune(coverage->tree());
  auto impl = std::make_unique<Impl>();
  impl->bytes = coverage;
  return Volume(std::move(impl));
}

}  // namespace shapekit
