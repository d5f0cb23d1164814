// Queries of shapekit::Volume: trilinear samples, values at voxel indices and the first zero
// crossing of rays with a level set.
#include <openvdb/tools/RayIntersector.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "shapekit/error.hpp"
#include "volume/detail.hpp"

namespace shapekit {

using namespace volume::detail;

namespace {

// Trilinear interpolation of the grid at a world point, in double for every voxel type. Outside
// OpenVDB's int32 coordinates the value is the background (the grid holds nothing there).
template <class Grid, class Accessor>
double trilinear(const Grid& grid, Accessor& acc, const openvdb::Vec3d& world) {
  const openvdb::Vec3d g = grid.worldToIndex(world);
  for (int a = 0; a < 3; ++a)
    if (!(std::abs(g[a]) < kIndexLimit)) return double(grid.background());
  const openvdb::Vec3d f(g[0] - std::floor(g[0]), g[1] - std::floor(g[1]), g[2] - std::floor(g[2]));
  const Coord c0(int(std::floor(g[0])), int(std::floor(g[1])), int(std::floor(g[2])));
  double value = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const int dx = corner & 1, dy = corner >> 1 & 1, dz = corner >> 2 & 1;
    const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
    if (w != 0) value += w * double(acc.getValue(c0.offsetBy(dx, dy, dz)));
  }
  return value;
}

}  // namespace

void Volume::intersect_rays(const double* origins, const double* directions, std::size_t n, double* t, double* points,
                            double* normals) const {
  require_level_set(impl_->floats("ray intersection"), "ray intersection");
  for (std::size_t i = 0; i < n; ++i) {
    const double* o = origins + 3 * i;
    const double* d = directions + 3 * i;
    if (!std::isfinite(o[0] + o[1] + o[2] + d[0] + d[1] + d[2]))
      throw InvalidInput("ray " + std::to_string(i) + " has a non-finite origin or direction");
    if (d[0] == 0 && d[1] == 0 && d[2] == 0) throw InvalidInput("ray " + std::to_string(i) + " has a zero direction");
  }
  using Intersector = openvdb::tools::LevelSetRayIntersector<FloatGrid>;
  using RayT = Intersector::RayType;
  const FloatGrid& grid = *impl_->grid;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto miss = [&](std::size_t i) {
    t[i] = inf;
    for (int a = 0; a < 3; ++a) points[3 * i + a] = normals[3 * i + a] = nan;
  };
  CoordBBox active;
  if (!grid.tree().evalLeafBoundingBox(active)) {
    for (std::size_t i = 0; i < n; ++i) miss(i);
    return;
  }
  // The world box of the stored voxels, a voxel wider each side. A ray is clipped to it before
  // OpenVDB's DDA sees it: from a far origin (1e15 at voxel size 0.1) that DDA would step in
  // int32 index coordinates that overflow, never reaching the grid.
  const double h = voxel_size();
  openvdb::Vec3d box_lo = grid.indexToWorld(active.min().asVec3d() - openvdb::Vec3d(1.0));
  openvdb::Vec3d box_hi = grid.indexToWorld(active.max().asVec3d() + openvdb::Vec3d(1.0));
  const Intersector prototype(grid);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    Intersector intersector(prototype);  // each thread its own accessors
    auto acc = grid.getConstAccessor();
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      openvdb::Vec3d o(origins[3 * i], origins[3 * i + 1], origins[3 * i + 2]);
      openvdb::Vec3d d(directions[3 * i], directions[3 * i + 1], directions[3 * i + 2]);
      // Unit direction without overflow or underflow: scale by the largest component first.
      const double largest = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
      const openvdb::Vec3d scaled = d / largest;
      const double len = largest * scaled.length();
      d = scaled / scaled.length();
      double enter = 0, leave = inf;
      for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
          if (o[a] < box_lo[a] || o[a] > box_hi[a]) enter = inf;
          continue;
        }
        double t0 = (box_lo[a] - o[a]) / d[a], t1 = (box_hi[a] - o[a]) / d[a];
        if (t0 > t1) std::swap(t0, t1);
        enter = std::max(enter, t0);
        leave = std::min(leave, t1);
      }
      if (!(enter <= leave)) {
        miss(i);
        continue;
      }
      // fma: the clipped origin is the exact ray point, rounded once.
      const openvdb::Vec3d start(std::fma(enter, d[0], o[0]), std::fma(enter, d[1], o[1]), std::fma(enter, d[2], o[2]));
      RayT ray(start, d, openvdb::math::Delta<double>::value(), leave - enter);
      openvdb::Vec3d hit, normal;
      double wt = 0;
      if (!intersector.intersectsWS(ray, hit, normal, wt)) {
        miss(i);
        continue;
      }
      t[i] = (enter + wt) / len;
      // The normal as Volume.normals gives it: the central-difference gradient of the trilinear
      // field with a one-voxel step (OpenVDB's is the gradient at the nearest voxel, a few
      // degrees off between voxel centres).
      openvdb::Vec3d g;
      for (int a = 0; a < 3; ++a) {
        openvdb::Vec3d step(0.0);
        step[a] = h;
        g[a] = trilinear(grid, acc, hit + step) - trilinear(grid, acc, hit - step);
      }
      const double g_len = g.length();
      if (g_len > 0) g /= g_len;
      for (int a = 0; a < 3; ++a) {
        points[3 * i + a] = hit[a];
        normals[3 * i + a] = g_len > 0 ? g[a] : nan;
      }
    }
  });
}

void Volume::sample(const double* points, std::size_t n, double* out) const {
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(points[i]))
      throw InvalidInput("sample point " + std::to_string(i / 3) + " has a non-finite coordinate");
  // Trilinear in index space, written out so that bool and uint8 grids interpolate in double
  // too (OpenVDB's BoxSampler interpolates in the grid's value type).
  impl_->visit([&](const auto& grid) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
      auto acc = grid.getConstAccessor();
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        out[i] = trilinear(grid, acc, openvdb::Vec3d(points[3 * i], points[3 * i + 1], points[3 * i + 2]));
    });
    return 0;
  });
}

void Volume::values_at(const std::int32_t* ijk, std::size_t n, float* out) const {
  impl_->visit([&](const auto& grid) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      auto acc = grid.getConstAccessor();
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        out[i] = float(acc.getValue(Coord(ijk[3 * i], ijk[3 * i + 1], ijk[3 * i + 2])));
    });
    return 0;
  });
}

}  // namespace shapekit
