#pragma once
// The internals shared by the volume sources: the OpenVDB grid types, Volume::Impl (the one
// grid a Volume holds) and the checks and helpers more than one source uses. Not installed;
// only the sources of cpp/src/volume/ include OpenVDB.
//   grid.cpp            construction, conversion, properties and dense-array interchange
//   level_sets.cpp      level sets from meshes (OpenVDB's and the exact one), points and spheres
//   voxelize.cpp        solid voxelization: occupancy by column crossings, coverage
//   surface_voxels.cpp  surface voxelization by the separating-axis test (no OpenVDB)
//   filters.cpp         level-set CSG, offset, smoothing, renormalization and morphing
//   queries.cpp         sampling, values at indices and ray intersection
//   files.cpp           .vdb reading and writing
//   meshing.cpp         volume to mesh and sparse marching cubes
#include <openvdb/math/Transform.h>
#include <openvdb/openvdb.h>
#include <openvdb/util/NullInterrupter.h>

#include <array>
#include <cstddef>
#include <limits>
#include <string>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/types.hpp"
#include "shapekit/volume.hpp"

namespace shapekit {

namespace volume::detail {

using openvdb::BoolGrid;
using openvdb::Coord;
using openvdb::CoordBBox;
using openvdb::FloatGrid;
// OpenVDB has no standard 8-bit grid; this one (the standard 5-4-3 tree of uint8) is
// registered for .vdb I/O under its type name "Tree_uint8_5_4_3".
using UInt8Grid = openvdb::Grid<openvdb::tree::Tree4<std::uint8_t, 5, 4, 3>::Type>;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// OpenVDB's voxel coordinates are int32; leave room for the band and the top nodes' alignment.
constexpr double kIndexLimit = 2147483647.0 - 65536.0;
// Level-set voxels with |phi| below half a voxel diagonal may be partly inside; the rest are
// wholly inside (phi <= -h) or outside.
constexpr double kHalfDiagonal = 0.8660254037844386;

void require_level_set(const FloatGrid& grid, const char* what);
// OpenVDB's initialisation and the registration of UInt8Grid, once per process.
void init_openvdb();
void check_voxel_size(double voxel_size);
openvdb::math::Transform::Ptr make_transform(double voxel_size, const std::array<double, 3>& origin);
const char* type_name(VoxelType t);

// Throws naming the operation when the index box lo..hi (index units), grown by `band` voxels,
// leaves OpenVDB's int32 coordinates (which would wrap around silently).
void check_index_range(const double* lo, const double* hi, double band, const char* what);

// The mesh's box in index units (points / voxel_size).
struct IndexBox {
  double lo[3] = {kInfinity, kInfinity, kInfinity}, hi[3] = {-kInfinity, -kInfinity, -kInfinity};
};

// The index box of the points, checked to fit OpenVDB's coordinates with `band` voxels around.
IndexBox index_box(const double* points, std::size_t n, double voxel_size, double band, const char* what);

// OpenVDB's tools ask their interrupter now and then and return early when it says so; the
// caller then throws Interrupted (interruption_point) rather than keep the partial grid.
// The percentages some tools pass (meshToVolume) are reported as progress.
struct VdbInterrupter : openvdb::util::NullInterrupter {
  bool wasInterrupted(int percent = -1) override {
    if (percent >= 0) report_progress(percent / 100.0);
    return stop_requested();
  }
};

// The exact signed distance band of a closed mesh (level_sets.cpp): every band voxel a
// closest-point distance, the inside tiles flood-filled.
FloatGrid::Ptr exact_level_set_grid(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                                    double half_width);

}  // namespace volume::detail

// Exactly one of the three grids is set.
struct Volume::Impl {
  volume::detail::FloatGrid::Ptr grid;
  volume::detail::BoolGrid::Ptr mask;
  volume::detail::UInt8Grid::Ptr bytes;

  VoxelType type() const { return grid ? VoxelType::Float : mask ? VoxelType::Bool : VoxelType::UInt8; }
  template <class Fn>
  decltype(auto) visit(Fn&& fn) const {
    if (grid) return fn(*grid);
    if (mask) return fn(*mask);
    return fn(*bytes);
  }
  openvdb::GridBase& base() const {
    return grid   ? static_cast<openvdb::GridBase&>(*grid)
           : mask ? static_cast<openvdb::GridBase&>(*mask)
                  : static_cast<openvdb::GridBase&>(*bytes);
  }
  volume::detail::FloatGrid& floats(const std::string& what) const {
    if (!grid)
      throw InvalidInput(what + " needs a float volume; this one holds " + volume::detail::type_name(type()) +
                         " voxels (convert it with astype('float'))");
    return *grid;
  }
  void set(openvdb::GridBase::Ptr g) {
    grid = openvdb::gridPtrCast<volume::detail::FloatGrid>(g);
    mask = openvdb::gridPtrCast<volume::detail::BoolGrid>(g);
    bytes = openvdb::gridPtrCast<volume::detail::UInt8Grid>(g);
  }
};

}  // namespace shapekit
