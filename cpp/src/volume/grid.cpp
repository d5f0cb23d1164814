// shapekit::Volume's grid: construction, conversion between voxel types, properties, and
// dense arrays and voxel lists in and out; the helpers volume/detail.hpp declares.
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <type_traits>

#include "io/detail.hpp"
#include "shapekit/error.hpp"
#include "volume/detail.hpp"

namespace shapekit {

using namespace volume::detail;

namespace volume::detail {

void require_level_set(const FloatGrid& grid, const char* what) {
  if (grid.getGridClass() != openvdb::GRID_LEVEL_SET)
    throw InvalidInput(std::string(what) + " needs a level set (grid_class 'level_set')");
}

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] {
    openvdb::initialize();
    if (!UInt8Grid::isRegistered()) UInt8Grid::registerGrid();
  });
}

void check_voxel_size(double voxel_size) {
  if (!std::isfinite(voxel_size) || voxel_size <= 0)
    throw InvalidInput("voxel_size must be finite and > 0, got " + std::to_string(voxel_size));
  // OpenVDB's scale maps refuse a scale whose cube is below 3e-15 ("Non-zero scale values
  // required"): the same test, with a message that says what to do.
  const double smallest = 3.0 * openvdb::math::Tolerance<double>::value();
  if (voxel_size * voxel_size * voxel_size < smallest)
    throw InvalidInput("voxel_size " + io::detail::format_double(voxel_size) + " is below " +
                       io::detail::format_double(std::cbrt(smallest)) +
                       ", the smallest OpenVDB's transforms take; scale the input up instead");
}

openvdb::math::Transform::Ptr make_transform(double voxel_size, const std::array<double, 3>& origin) {
  check_voxel_size(voxel_size);
  for (double o : origin)
    if (!std::isfinite(o)) throw InvalidInput("the volume origin must be finite");
  auto xform = openvdb::math::Transform::createLinearTransform(voxel_size);
  xform->postTranslate(openvdb::Vec3d(origin[0], origin[1], origin[2]));
  return xform;
}

const char* type_name(VoxelType t) { return t == VoxelType::Float ? "float" : t == VoxelType::Bool ? "bool" : "uint8"; }

void check_index_range(const double* lo, const double* hi, double band, const char* what) {
  for (int a = 0; a < 3; ++a) {
    const double worst = std::max(std::abs(lo[a] - band), std::abs(hi[a] + band));
    if (worst > kIndexLimit)
      throw InvalidInput(std::string(what) + ": voxel index " + io::detail::format_double(worst) + " along " +
                         "xyz"[a] + " is beyond +-" + io::detail::format_double(kIndexLimit) +
                         ", the range of OpenVDB's 32-bit coordinates; use a larger voxel size or move the input "
                         "nearer the origin");
  }
}

IndexBox index_box(const double* points, std::size_t n, double voxel_size, double band, const char* what) {
  IndexBox box;
  for (std::size_t v = 0; v < n; ++v)
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::min(box.lo[a], points[3 * v + a] / voxel_size);
      box.hi[a] = std::max(box.hi[a], points[3 * v + a] / voxel_size);
    }
  check_index_range(box.lo, box.hi, band + 2, what);
  return box;
}

}  // namespace volume::detail

Volume::Volume(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Volume::~Volume() = default;
Volume::Volume(Volume&&) noexcept = default;
Volume& Volume::operator=(Volume&&) noexcept = default;

Volume::Volume(double voxel_size, const std::array<double, 3>& origin, double background, VolumeClass cls,
               VoxelType type)
    : impl_(std::make_unique<Impl>()) {
  init_openvdb();
  if (std::isnan(background)) throw InvalidInput("the background value must not be NaN");
  if (type == VoxelType::Bool && background != 0 && background != 1)
    throw InvalidInput("a bool volume's background must be 0 or 1, got " + std::to_string(background));
  if (type == VoxelType::UInt8 && !(background >= 0 && background <= 255 && background == std::floor(background)))
    throw InvalidInput("a uint8 volume's background must be an integer in 0..255, got " + std::to_string(background));
  if (type != VoxelType::Float && cls == VolumeClass::LevelSet)
    throw InvalidInput(std::string("a level set holds float distances, not ") + type_name(type) + " voxels");
  if (type == VoxelType::Float) impl_->grid = FloatGrid::create(float(background));
  if (type == VoxelType::Bool) impl_->mask = BoolGrid::create(background != 0);
  if (type == VoxelType::UInt8) impl_->bytes = UInt8Grid::create(std::uint8_t(background));
  openvdb::GridBase& g = impl_->base();
  g.setTransform(make_transform(voxel_size, origin));
  g.setGridClass(cls == VolumeClass::LevelSet    ? openvdb::GRID_LEVEL_SET
                 : cls == VolumeClass::FogVolume ? openvdb::GRID_FOG_VOLUME
                                                 : openvdb::GRID_UNKNOWN);
}

Volume Volume::copy() const {
  auto impl = std::make_unique<Impl>();
  impl->set(impl_->base().deepCopyGrid());
  return Volume(std::move(impl));
}

VoxelType Volume::voxel_type() const { return impl_->type(); }

Volume Volume::converted(VoxelType type) const {
  auto impl = std::make_unique<Impl>();
  const openvdb::GridBase& from = impl_->base();
  // Same tree topology, values mapped leaf by leaf (threaded); tiles keep their states.
  auto convert = [&](auto& source, auto target) {
    using Target = typename decltype(target)::element_type;
    using Out = typename Target::ValueType;
    auto map = [](auto v) -> Out {
      if constexpr (std::is_same_v<Out, bool>)
        return v != 0;
      else if constexpr (std::is_same_v<Out, std::uint8_t>)
        return std::uint8_t(std::clamp(std::round(double(v)), 0.0, 255.0));
      else
        return Out(v);
    };
    target = Target::create(map(source.background()));
    target->tree().topologyUnion(source.tree());
    for (auto it = source.tree().cbeginValueAll(); it; ++it)
      if (!it.isVoxelValue()) target->tree().addTile(it.getLevel(), it.getCoord(), map(*it), it.isValueOn());
    openvdb::tree::LeafManager<typename Target::TreeType> leaves(target->tree());
    const auto& src = source.tree();
    leaves.foreach ([&](typename Target::TreeType::LeafNodeType& leaf, std::size_t) {
      const auto* in = src.probeConstLeaf(leaf.origin());
      for (openvdb::Index i = 0; i < leaf.SIZE; ++i)
        leaf.setValueOnly(i, map(in ? in->getValue(i) : src.getValue(leaf.offsetToGlobalCoord(i))));
    });
    target->setTransform(from.transform().copy());
    target->setGridClass(type == VoxelType::Float ? from.getGridClass() : openvdb::GRID_UNKNOWN);
    return target;
  };
  impl_->visit([&](auto& source) {
    if (type == VoxelType::Float) impl->grid = convert(source, FloatGrid::Ptr());
    if (type == VoxelType::Bool) impl->mask = convert(source, BoolGrid::Ptr());
    if (type == VoxelType::UInt8) impl->bytes = convert(source, UInt8Grid::Ptr());
    return 0;
  });
  if (type != VoxelType::Float && impl_->type() == VoxelType::Float && from.getGridClass() == openvdb::GRID_LEVEL_SET) {
    // A level set's sign, not its distance, is what bool and uint8 can hold: keep the metadata plain.
    impl->base().setGridClass(openvdb::GRID_UNKNOWN);
  }
  return Volume(std::move(impl));
}

double Volume::voxel_size() const { return impl_->base().voxelSize()[0]; }

std::array<double, 3> Volume::origin() const {
  const openvdb::Vec3d o = impl_->base().indexToWorld(openvdb::Vec3d(0, 0, 0));
  return {o[0], o[1], o[2]};
}

double Volume::background() const {
  return impl_->visit([](const auto& grid) { return double(grid.background()); });
}

VolumeClass Volume::volume_class() const {
  switch (impl_->base().getGridClass()) {
    case openvdb::GRID_LEVEL_SET: return VolumeClass::LevelSet;
    case openvdb::GRID_FOG_VOLUME: return VolumeClass::FogVolume;
    default: return VolumeClass::Unknown;
  }
}

std::size_t Volume::active_voxel_count() const { return std::size_t(impl_->base().activeVoxelCount()); }
std::size_t Volume::leaf_count() const {
  return impl_->visit([](const auto& grid) { return std::size_t(grid.tree().leafCount()); });
}

bool Volume::index_bbox(std::array<std::int64_t, 6>& out) const {
  CoordBBox box;
  if (!impl_->base().baseTree().evalActiveVoxelBoundingBox(box)) return false;
  for (int a = 0; a < 3; ++a) {
    out[a] = box.min()[a];
    out[3 + a] = box.max()[a];
  }
  return true;
}

std::size_t Volume::memory_bytes() const { return std::size_t(impl_->base().memUsage()); }

std::size_t Volume::dense_bytes() const {
  std::array<std::int64_t, 6> b;
  if (!index_bbox(b)) return 0;
  const std::size_t element = impl_->type() == VoxelType::Float ? sizeof(float) : 1;
  return std::size_t(b[3] - b[0] + 1) * std::size_t(b[4] - b[1] + 1) * std::size_t(b[5] - b[2] + 1) * element;
}

std::vector<float> Volume::to_dense(const std::array<std::int64_t, 3>& index_min,
                                    const std::array<std::int64_t, 3>& dims) const {
  for (int a = 0; a < 3; ++a)
    if (dims[a] <= 0) return {};
  std::vector<float> data(std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]));
  const Coord lo(static_cast<int>(index_min[0]), static_cast<int>(index_min[1]), static_cast<int>(index_min[2]));
  const Coord hi = lo + Coord(int(dims[0] - 1), int(dims[1] - 1), int(dims[2] - 1));
  openvdb::tools::Dense<float, openvdb::tools::LayoutZYX> dense(CoordBBox(lo, hi), data.data());
  openvdb::tools::copyToDense(impl_->floats("to_dense"), dense);
  return data;
}

std::vector<std::uint8_t> Volume::to_dense_bytes(const std::array<std::int64_t, 3>& index_min,
                                                 const std::array<std::int64_t, 3>& dims) const {
  if (impl_->type() == VoxelType::Float) throw InvalidInput("a float volume gives float arrays");
  for (int a = 0; a < 3; ++a)
    if (dims[a] <= 0) return {};
  std::vector<std::uint8_t> data(std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]));
  impl_->visit([&](const auto& grid) {
    tbb::parallel_for(std::int64_t(0), dims[0], [&](std::int64_t i) {
      auto acc = grid.getConstAccessor();
      std::uint8_t* row = data.data() + std::size_t(i) * std::size_t(dims[1] * dims[2]);
      for (std::int64_t j = 0; j < dims[1]; ++j)
        for (std::int64_t k = 0; k < dims[2]; ++k)
          *row++ =
              std::uint8_t(acc.getValue(Coord(int(index_min[0] + i), int(index_min[1] + j), int(index_min[2] + k))));
    });
    return 0;
  });
  return data;
}

void Volume::active_voxels(std::vector<std::int32_t>& ijk, std::vector<float>& values) const {
  const std::size_t n = active_voxel_count();
  ijk.clear();
  values.clear();
  ijk.reserve(3 * n);
  values.reserve(n);
  impl_->visit([&](const auto& grid) {
    for (auto it = grid.cbeginValueOn(); it; ++it) {
      if (it.isVoxelValue()) {
        const Coord c = it.getCoord();
        ijk.insert(ijk.end(), {c.x(), c.y(), c.z()});
        values.push_back(float(*it));
      } else {  // an active tile: every voxel in it
        CoordBBox box;
        it.getBoundingBox(box);
        for (auto c = box.begin(); c; ++c) {
          ijk.insert(ijk.end(), {(*c).x(), (*c).y(), (*c).z()});
          values.push_back(float(*it));
        }
      }
    }
    return 0;
  });
}

void Volume::insert_dense(const float* values, const std::array<std::int64_t, 3>& index_min,
                          const std::array<std::int64_t, 3>& dims, float tolerance) {
  FloatGrid& grid = impl_->floats("inserting a float array");
  for (int a = 0; a < 3; ++a)
    if (dims[a] <= 0) throw InvalidInput("a dense block must have at least one voxel along each axis");
  validate_dense(values, dims);
  const Coord lo(static_cast<int>(index_min[0]), static_cast<int>(index_min[1]), static_cast<int>(index_min[2]));
  const Coord hi = lo + Coord(int(dims[0] - 1), int(dims[1] - 1), int(dims[2] - 1));
  openvdb::tools::Dense<float, openvdb::tools::LayoutZYX> dense(CoordBBox(lo, hi), const_cast<float*>(values));
  openvdb::tools::copyFromDense(dense, grid, tolerance);
}

void Volume::insert_dense(const std::uint8_t* values, const std::array<std::int64_t, 3>& index_min,
                          const std::array<std::int64_t, 3>& dims) {
  if (impl_->type() == VoxelType::Float) throw InvalidInput("a float volume takes float arrays");
  for (int a = 0; a < 3; ++a)
    if (dims[a] <= 0) throw InvalidInput("a dense block must have at least one voxel along each axis");
  // Serial: OpenVDB trees cannot be written from several threads. O(nx ny nz).
  impl_->visit([&](auto& grid) {
    using V = typename std::decay_t<decltype(grid)>::ValueType;
    auto acc = grid.getAccessor();
    const V bg = grid.background();
    std::size_t n = 0;
    for (std::int64_t i = 0; i < dims[0]; ++i)
      for (std::int64_t j = 0; j < dims[1]; ++j)
        for (std::int64_t k = 0; k < dims[2]; ++k, ++n) {
          const V v = std::is_same_v<V, bool> ? V(values[n] != 0) : V(values[n]);
          if (v != bg) acc.setValueOn(Coord(int(index_min[0] + i), int(index_min[1] + j), int(index_min[2] + k)), v);
        }
    return 0;
  });
}

void Volume::finalize_level_set() {
  FloatGrid& grid = impl_->floats("finalize_level_set");
  const float bg = std::abs(grid.background());
  for (auto it = grid.beginValueOn(); it; ++it) {
    const float v = *it;
    if (std::abs(v) >= bg) {
      it.setValue(std::copysign(bg, v));
      it.setValueOff();
    }
  }
  openvdb::tools::signedFloodFill(grid.tree());
  openvdb::tools::pruneLevelSet(grid.tree());
  grid.setGridClass(openvdb::GRID_LEVEL_SET);
}

}  // namespace shapekit
