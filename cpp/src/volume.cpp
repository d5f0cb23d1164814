// shapekit::Volume on OpenVDB float, bool and uint8 grids. The only translation unit that
// includes OpenVDB. Past 800 lines for that reason: OpenVDB's headers stay behind Volume's pimpl
// and compile once. In order: construction (from meshes, points, a sphere), conversions and
// level-set operations, files, queries (sampling, values, rays), meshing.
#include "shapekit/volume.hpp"

#include <openvdb/io/File.h>
#include <openvdb/math/Transform.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/LevelSetMorph.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/RayIntersector.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <type_traits>

#include "io/detail.hpp"
#include "shapekit/error.hpp"
#include "shapekit/files.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/rays.hpp"

namespace shapekit {

namespace {

using openvdb::BoolGrid;
using openvdb::Coord;
using openvdb::CoordBBox;
using openvdb::FloatGrid;
// OpenVDB has no standard 8-bit grid; this one (the standard 5-4-3 tree of uint8) is
// registered for .vdb I/O under its type name "Tree_uint8_5_4_3".
using UInt8Grid = openvdb::Grid<openvdb::tree::Tree4<std::uint8_t, 5, 4, 3>::Type>;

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

// The mesh as OpenVDB wants it: float points, triangles and quads (larger polygons fanned).
struct VdbMesh {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
};

VdbMesh to_vdb_mesh(const double* xyz, std::size_t n_vertices, FaceListView faces) {
  validate_points(xyz, n_vertices);
  validate_faces(faces, n_vertices);
  if (faces.n_faces == 0) throw InvalidInput("the mesh has no faces: there is no surface to convert");
  VdbMesh m;
  m.points.resize(n_vertices);
  for (std::size_t v = 0; v < n_vertices; ++v)
    m.points[v] = openvdb::Vec3s(float(xyz[3 * v]), float(xyz[3 * v + 1]), float(xyz[3 * v + 2]));
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const Index* c = faces.indices + faces.offsets[f];
    const Index k = faces.size(f);
    auto u = [&](Index i) { return openvdb::Index32(c[i]); };
    if (k == 4) {
      m.quads.emplace_back(u(0), u(1), u(2), u(3));
    } else {
      for (Index i = 1; i + 1 < k; ++i) m.triangles.emplace_back(u(0), u(i), u(i + 1));
    }
  }
  return m;
}

}  // namespace

namespace {

const char* type_name(VoxelType t) { return t == VoxelType::Float ? "float" : t == VoxelType::Bool ? "bool" : "uint8"; }

}  // namespace

// Exactly one of the three grids is set.
struct Volume::Impl {
  FloatGrid::Ptr grid;
  BoolGrid::Ptr mask;
  UInt8Grid::Ptr bytes;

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
  FloatGrid& floats(const std::string& what) const {
    if (!grid)
      throw InvalidInput(what + " needs a float volume; this one holds " + type_name(type()) +
                         " voxels (convert it with astype('float'))");
    return *grid;
  }
  void set(openvdb::GridBase::Ptr g) {
    grid = openvdb::gridPtrCast<FloatGrid>(g);
    mask = openvdb::gridPtrCast<BoolGrid>(g);
    bytes = openvdb::gridPtrCast<UInt8Grid>(g);
  }
};

namespace {
// Level-set voxels with |phi| below half a voxel diagonal may be partly inside; the rest are
// wholly inside (phi <= -h) or outside.
constexpr double kHalfDiagonal = 0.8660254037844386;
}  // namespace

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

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// OpenVDB's voxel coordinates are int32; leave room for the band and the top nodes' alignment.
constexpr double kIndexLimit = 2147483647.0 - 65536.0;

// Throws naming the operation when the index box lo..hi (index units), grown by `band` voxels,
// leaves OpenVDB's int32 coordinates (which would wrap around silently).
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

// The mesh's box in index units (points / voxel_size).
struct IndexBox {
  double lo[3] = {kInfinity, kInfinity, kInfinity}, hi[3] = {-kInfinity, -kInfinity, -kInfinity};
};

// The index box of the points, checked to fit OpenVDB's coordinates with `band` voxels around.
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

IndexBox check_level_set_input(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                               double half_width, const char* what) {
  init_openvdb();
  check_voxel_size(voxel_size);
  if (!std::isfinite(half_width) || half_width < 1)
    throw InvalidInput("half_width must be >= 1 voxel, got " + std::to_string(half_width));
  validate_points(points, n_vertices);
  validate_faces(faces, n_vertices);
  if (faces.n_faces == 0) throw InvalidInput("the mesh has no faces: there is no surface to convert");
  return index_box(points, n_vertices, voxel_size, half_width, what);
}

// Signed distance band of a closed mesh on the lattice voxel_size * (i, j, k): the polygons go
// to meshToVolume as one quad list (triangles with an invalid fourth index, larger polygons
// fanned), the points in index space, each converted once. O(band voxels + faces), threaded.
// OpenVDB's tools ask their interrupter now and then and return early when it says so; the
// caller then throws Interrupted (interruption_point) rather than keep the partial grid.
// The percentages some tools pass (meshToVolume) are reported as progress.
struct VdbInterrupter : openvdb::util::NullInterrupter {
  bool wasInterrupted(int percent = -1) override {
    if (percent >= 0) report_progress(percent / 100.0);
    return stop_requested();
  }
};

FloatGrid::Ptr level_set_grid(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                              double half_width, int flags) {
  const IndexBox box = check_level_set_input(points, n_vertices, faces, voxel_size, half_width, "mesh to level set");
  std::vector<openvdb::Vec3s> index_points(n_vertices);
  const double scale = 1.0 / voxel_size;
  // OpenVDB takes the points as floats in index space: far from the origin (a part at x = 5e6
  // on a 1 cm lattice) their rounding would crush the mesh. They are voxelized relative to a
  // shift (whole leaves, near the mesh's centre) that the leaves then move back by, exactly.
  constexpr int kLeafDim = FloatGrid::TreeType::LeafNodeType::DIM;
  Coord shift;
  for (int a = 0; a < 3; ++a) shift[a] = int(std::floor(0.5 * (box.lo[a] + box.hi[a]) / kLeafDim)) * kLeafDim;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_vertices, 1 << 14), [&](const auto& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v)
      index_points[v] =
          openvdb::Vec3s(float(points[3 * v] * scale - shift[0]), float(points[3 * v + 1] * scale - shift[1]),
                         float(points[3 * v + 2] * scale - shift[2]));
  });
  std::vector<openvdb::Vec4I> polygons;
  polygons.reserve(faces.n_faces);
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const Index* c = faces.indices + faces.offsets[f];
    const Index k = faces.size(f);
    if (k == 4) {
      polygons.emplace_back(c[0], c[1], c[2], c[3]);
    } else {
      for (Index i = 1; i + 1 < k; ++i) polygons.emplace_back(c[0], c[i], c[i + 1], openvdb::util::INVALID_IDX);
    }
  }
  auto xform = make_transform(voxel_size, {0, 0, 0});
  openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec4I> mesh(index_points, polygons);
  // OpenVDB's voxelizer restarts a scratch tree of the grid's node layout every 100 triangles
  // and counts its leaves once per triangle: with the standard 32^3 top nodes that is a fixed
  // ~1 s per 100k triangles at any resolution (memsets and mask scans). Voxelizing on 16^3 / 8^3
  // nodes removes it; the leaves (the same 8^3 type) then move into the standard layout and the
  // inside tiles are flood-filled again. O(band voxels + faces).
  using CompactGrid = openvdb::Grid<openvdb::tree::Tree4<float, 4, 3, 3>::Type>;
  VdbInterrupter interrupter;
  const CompactGrid::Ptr compact =
      openvdb::tools::meshToVolume<CompactGrid>(interrupter, mesh, *xform, float(half_width), float(half_width), flags);
  interruption_point();
  std::vector<FloatGrid::TreeType::LeafNodeType*> leaves;
  compact->tree().stealNodes(leaves);
  auto grid = FloatGrid::create(compact->background());
  grid->setTransform(compact->transform().copy());
  grid->setGridClass(compact->getGridClass());
  for (auto* leaf : leaves) {
    leaf->setOrigin(leaf->origin() + shift);
    grid->tree().addLeaf(leaf);
  }
  openvdb::tools::signedFloodFill(grid->tree());
  return grid;
}

// Marks every voxel whose cell (index space, voxel i spans [i - 1/2, i + 1/2]) a triangle may
// pass through: over the columns of the triangle's box along its dominant normal axis, the
// plane's range within each column's footprint, clamped to the box. O(area / voxel^2) voxels.
void mark_triangle(const openvdb::Vec3d& a, const openvdb::Vec3d& b, const openvdb::Vec3d& c,
                   openvdb::MaskGrid::Accessor& mask) {
  const openvdb::Vec3d n = (b - a).cross(c - a);
  const openvdb::Vec3d lo = minComponent(minComponent(a, b), c), hi = maxComponent(maxComponent(a, b), c);
  auto voxel = [](double x) { return int(std::floor(x + 0.5)); };
  const int w = std::abs(n[0]) >= std::abs(n[1]) && std::abs(n[0]) >= std::abs(n[2]) ? 0
                : std::abs(n[1]) >= std::abs(n[2])                                   ? 1
                                                                                     : 2;
  const int u = (w + 1) % 3, v = (w + 2) % 3;
  if (!(std::abs(n[w]) > 0)) {  // degenerate: its edges, sampled every half voxel
    for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      const int steps = 1 + int(2 * (q - p).length());
      for (int k = 0; k <= steps; ++k) {
        const openvdb::Vec3d x = p + (q - p) * (double(k) / steps);
        mask.setValueOn(Coord(voxel(x[0]), voxel(x[1]), voxel(x[2])));
      }
    }
    return;
  }
  for (int iu = voxel(lo[u]); iu <= voxel(hi[u]); ++iu)
    for (int iv = voxel(lo[v]); iv <= voxel(hi[v]); ++iv) {
      double w_lo = hi[w], w_hi = lo[w];
      for (double du : {-0.5, 0.5})
        for (double dv : {-0.5, 0.5}) {
          const double x = a[w] - (n[u] * (iu + du - a[u]) + n[v] * (iv + dv - a[v])) / n[w];
          w_lo = std::min(w_lo, x), w_hi = std::max(w_hi, x);
        }
      for (int iw = voxel(std::max(w_lo, lo[w])); iw <= voxel(std::min(w_hi, hi[w])); ++iw) {
        Coord ijk;
        ijk[u] = iu, ijk[v] = iv, ijk[w] = iw;
        mask.setValueOn(ijk);
      }
    }
}

// Signed distance band of a closed mesh, exact on every band voxel: the candidates are the
// voxels within ceil(half_width + sqrt(3)/2) (Chebyshev) of a voxel a face passes through (so
// every voxel nearer the surface than the band is among them), each an Embree closest-point
// query bounded by the band, signed by the pseudonormal test, which is exact for closed meshes at
// any resolution (thin parts included). The inside tiles come from OpenVDB's signed flood fill.
// O(band voxels * log F), threaded.
FloatGrid::Ptr exact_level_set_grid(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                                    double half_width) {
  check_level_set_input(points, n_vertices, faces, voxel_size, half_width, "exact mesh to level set");
  RayScene scene(BuildQuality::High, true);
  scene.add_mesh(points, n_vertices, faces, nullptr);
  scene.commit();
  tbb::enumerable_thread_specific<openvdb::MaskGrid::Ptr> local([] { return openvdb::MaskGrid::create(); });
  const double scale = 1.0 / voxel_size;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.n_faces, 1024), [&](const auto& r) {
    auto mask = local.local()->getAccessor();
    auto at = [&](Index v) {
      const double* p = points + 3 * static_cast<std::size_t>(v);
      return openvdb::Vec3d(p[0] * scale, p[1] * scale, p[2] * scale);
    };
    interruption_point();
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const Index* c = faces.indices + faces.offsets[f];
      for (Index i = 1; i + 1 < faces.size(f); ++i) mark_triangle(at(c[0]), at(c[i]), at(c[i + 1]), mask);
    }
  });
  auto candidates = openvdb::MaskGrid::create();
  for (auto& mask : local) candidates->tree().topologyUnion(mask->tree());
  openvdb::tools::dilateActiveValues(candidates->tree(), int(std::ceil(half_width + 0.8660254037844386)),
                                     openvdb::tools::NN_FACE_EDGE_VERTEX, openvdb::tools::IGNORE_TILES);
  const float background = float(half_width * voxel_size);
  auto grid = FloatGrid::create(background);
  grid->setTransform(make_transform(voxel_size, {0, 0, 0}));
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->tree().topologyUnion(candidates->tree());
  std::vector<FloatGrid::TreeType::LeafNodeType*> leaves;
  grid->tree().getNodes(leaves);
  std::vector<std::size_t> first(leaves.size() + 1, 0);
  for (std::size_t l = 0; l < leaves.size(); ++l) first[l + 1] = first[l] + leaves[l]->onVoxelCount();
  std::vector<double> centres(3 * first.back()), distance(first.back());
  tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t l) {
    std::size_t i = first[l];
    for (auto v = leaves[l]->cbeginValueOn(); v; ++v, ++i) {
      const Coord ijk = v.getCoord();
      for (int k = 0; k < 3; ++k) centres[3 * i + k] = voxel_size * ijk[k];
    }
  });
  // In chunks, with a cancellation point between (the distance queries are most of the time).
  constexpr std::size_t kChunk = std::size_t(1) << 16;
  for (std::size_t i = 0; i < distance.size(); i += kChunk) {
    report_progress(0.1 + 0.9 * double(i) / double(distance.size()));  // the band's voxels before
    interruption_point();
    scene.signed_distance(centres.data() + 3 * i, std::min(kChunk, distance.size() - i), 0, background,
                          distance.data() + i);
  }
  // Centres on the surface (within a millionth of a voxel) are stored a millionth of a voxel
  // inside: the solid is closed, so "value < 0" tests (marching cubes, interior masks, volumes)
  // keep them, and no marching-cubes vertex lands exactly on a sample (a lattice-aligned cube's
  // faces would otherwise lose a wedge along every edge).
  const float on_surface = float(1e-6 * voxel_size);
  tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t l) {
    std::size_t i = first[l];
    for (auto v = leaves[l]->beginValueOn(); v; ++v, ++i) {
      float value = float(distance[i]);
      if (std::abs(value) < on_surface) value = -on_surface;
      if (std::isnan(value) || std::abs(value) >= background) {
        v.setValue(value < 0 ? -background : background);  // signed again by the flood fill
        v.setValueOff();
      } else {
        v.setValue(value);
      }
    }
  });
  // Leaves left without active voxels would keep the sign written above (unknown beyond the
  // band): as inactive tiles the flood fill signs them from their neighbours.
  openvdb::tools::pruneInactive(grid->tree());
  openvdb::tools::signedFloodFill(grid->tree());
  openvdb::tools::pruneLevelSet(grid->tree());
  return grid;
}

}  // namespace

Volume Volume::mesh_to_level_set(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                                 double half_width, bool renormalize, bool remove_intersecting) {
  int flags = 0;
  if (!renormalize) flags |= openvdb::tools::DISABLE_RENORMALIZATION;
  if (!remove_intersecting) flags |= openvdb::tools::DISABLE_INTERSECTING_VOXEL_REMOVAL;
  auto impl = std::make_unique<Impl>();
  impl->grid = level_set_grid(points, n_vertices, faces, voxel_size, half_width, flags);
  return Volume(std::move(impl));
}

Volume Volume::mesh_to_exact_level_set(const double* points, std::size_t n_vertices, FaceListView faces,
                                       double voxel_size, double half_width) {
  auto impl = std::make_unique<Impl>();
  impl->grid = exact_level_set_grid(points, n_vertices, faces, voxel_size, half_width);
  return Volume(std::move(impl));
}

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

Volume Volume::mesh_to_unsigned_distance(const double* points, std::size_t n_vertices, FaceListView faces,
                                         double voxel_size, double band_width) {
  init_openvdb();
  check_voxel_size(voxel_size);
  if (!std::isfinite(band_width) || band_width < 1)
    throw InvalidInput("band_width must be >= 1 voxel, got " + std::to_string(band_width));
  const VdbMesh m = to_vdb_mesh(points, n_vertices, faces);
  index_box(points, n_vertices, voxel_size, band_width, "mesh to unsigned distance");
  auto xform = make_transform(voxel_size, {0, 0, 0});
  auto impl = std::make_unique<Impl>();
  impl->grid =
      openvdb::tools::meshToUnsignedDistanceField<FloatGrid>(*xform, m.points, m.triangles, m.quads, float(band_width));
  return Volume(std::move(impl));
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

Volume Volume::csg(const Volume& a, const Volume& b, CsgOp op) {
  const FloatGrid& ga = a.impl_->floats("level-set CSG");
  const FloatGrid& gb = b.impl_->floats("level-set CSG");
  if (ga.getGridClass() != openvdb::GRID_LEVEL_SET || gb.getGridClass() != openvdb::GRID_LEVEL_SET)
    throw InvalidInput("level-set CSG needs two level sets");
  if (ga.transform() != gb.transform())
    throw InvalidInput("level-set CSG needs both volumes on the same grid (voxel size and origin)");
  auto impl = std::make_unique<Impl>();
  switch (op) {
    case CsgOp::Union: impl->grid = openvdb::tools::csgUnionCopy(ga, gb); break;
    case CsgOp::Intersection: impl->grid = openvdb::tools::csgIntersectionCopy(ga, gb); break;
    case CsgOp::Difference: impl->grid = openvdb::tools::csgDifferenceCopy(ga, gb); break;
  }
  impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
  return Volume(std::move(impl));
}

void Volume::offset(double distance) {
  require_level_set(impl_->floats("offset"), "offset");
  if (!std::isfinite(distance)) throw InvalidInput("the offset distance must be finite");
  VdbInterrupter interrupter;
  openvdb::tools::LevelSetFilter<FloatGrid> filter(*impl_->grid, &interrupter);
  // OpenVDB's offset loop, one of its half-voxel steps (each re-tracked) per call, the same
  // steps in the same float arithmetic: progress and a poll between two.
  const float step = 0.5f * float(impl_->grid->voxelSize()[0]), total = std::abs(float(distance));
  float done = 0.0f;
  while (total - done > 0.001f * step) {
    const float delta = std::min(total - done, step);
    {
      const ProgressStage stage(double(done) / double(total), double(done + delta) / double(total));
      filter.offset(std::copysign(delta, float(distance)));
    }
    done += delta;
    interruption_point();
  }
}

std::size_t Volume::morph(const Volume& target, double time) {
  FloatGrid& source = impl_->floats("morphing");
  const FloatGrid& goal = target.impl_->floats("morphing");
  require_level_set(source, "morphing");
  require_level_set(goal, "the morph target");
  if (!std::isfinite(time) || time < 0) throw InvalidInput("the morph time must be finite and >= 0");
  if (time == 0) return 0;
  VdbInterrupter interrupter;
  openvdb::tools::LevelSetMorphing<FloatGrid> morphing(source, goal, &interrupter);
  // Near the target the speed phi - phi_target makes phi' = -(phi - phi_target): OpenVDB's CFL
  // step only bounds advection, and a step over 1 time unit overshoots that decay (the surface
  // then oscillates about the target). Steps of at most half a unit keep the approach monotone.
  std::size_t steps = 0;
  for (double t0 = 0; t0 < time;) {
    const double t1 = std::min(time, t0 + 0.5);
    steps += morphing.advect(float(t0), float(t1));
    interruption_point();
    t0 = t1;
  }
  return steps;
}

void Volume::smooth(const std::string& name, int width, int iterations) {
  require_level_set(impl_->floats("smooth"), "smooth");
  if (width < 1) throw InvalidInput("the filter width must be >= 1 voxel");
  if (iterations < 0) throw InvalidInput("iterations must be >= 0");
  using Filter = openvdb::tools::LevelSetFilter<FloatGrid>;
  void (*step)(Filter&, int) = nullptr;
  if (name == "gaussian")
    step = [](Filter& f, int w) { f.gaussian(w); };
  else if (name == "mean")
    step = [](Filter& f, int w) { f.mean(w); };
  else if (name == "median")
    step = [](Filter& f, int w) { f.median(w); };
  else if (name == "mean_curvature")
    step = [](Filter& f, int) { f.meanCurvature(); };
  else if (name == "laplacian")
    step = [](Filter& f, int) { f.laplacian(); };
  else
    throw InvalidInput("filter must be 'gaussian', 'mean', 'median', 'mean_curvature' or 'laplacian', got '" + name +
                       "'");
  VdbInterrupter interrupter;
  Filter filter(*impl_->grid, &interrupter);
  for (int i = 0; i < iterations; ++i) {
    {
      const ProgressStage pass(double(i) / iterations, double(i + 1) / iterations);
      step(filter, width);
    }
    interruption_point();
  }
}

void Volume::renormalize() {
  require_level_set(impl_->floats("renormalize"), "renormalize");
  VdbInterrupter interrupter;
  openvdb::tools::LevelSetTracker<FloatGrid> tracker(*impl_->grid, &interrupter);
  tracker.normalize();
  interruption_point();
}

namespace {
// The bytes io::File::write would put in a .vdb file. io::File writes straight into the target
// without checking its stream, so a failed write went unnoticed; the archive's seekable writer
// (protected in io::Archive) fills a string instead, which replace_file then writes checked.
class VdbBytes : public openvdb::io::Archive {
 public:
  std::string operator()(const openvdb::GridCPtrVec& grids) const {
    std::ostringstream out(std::ios_base::out | std::ios_base::binary);
    write(out, grids, /*seekable=*/true);
    if (!out) throw std::runtime_error("could not serialise the grid");
    return std::move(out).str();
  }
};
}  // namespace

void Volume::write(const std::string& path, const std::string& name) const {
  openvdb::GridBase::Ptr grid = impl_->base().deepCopyGrid();  // setName must not touch a shared grid
  grid->setName(name.empty() ? "volume" : name);
  std::string bytes;
  try {
    bytes = VdbBytes()(openvdb::GridCPtrVec{grid});
  } catch (const openvdb::Exception& e) {
    throw FormatError(path, -1, -1, std::string("cannot write the .vdb file: ") + e.what());
  }
  replace_file(path, bytes);
}

Volume Volume::read(const std::string& path, const std::string& name) {
  init_openvdb();
  require_regular_file(path);  // OpenVDB would wait forever on a FIFO
  openvdb::GridBase::Ptr base;
  try {
    openvdb::io::File file(path);
    file.open();
    if (name.empty()) {
      for (auto it = file.beginName(); it != file.endName(); ++it) {
        openvdb::GridBase::Ptr meta = file.readGridMetadata(it.gridName());
        if (meta->isType<FloatGrid>() || meta->isType<BoolGrid>() || meta->isType<UInt8Grid>()) {
          base = file.readGrid(it.gridName());
          break;
        }
      }
      if (!base) throw FormatError(path, -1, -1, "the file holds no float, bool or uint8 grid");
    } else {
      if (!file.hasGrid(name)) throw FormatError(path, -1, -1, "the file holds no grid named '" + name + "'");
      base = file.readGrid(name);
    }
    file.close();
  } catch (const openvdb::Exception& e) {
    throw FormatError(path, -1, -1, std::string("not a readable .vdb file: ") + e.what());
  }
  auto impl = std::make_unique<Impl>();
  impl->set(base);
  if (!impl->grid && !impl->mask && !impl->bytes)
    throw FormatError(path, -1, -1,
                      "grid '" + base->getName() + "' holds " + base->valueType() +
                          " values; shapekit.Volume reads float, bool and uint8 grids");
  if (!base->transform().isLinear() || !base->hasUniformVoxels())
    throw FormatError(path, -1, -1, "grid '" + base->getName() + "' has a non-uniform or non-linear transform");
  return Volume(std::move(impl));
}

std::vector<std::string> Volume::grid_names(const std::string& path) {
  init_openvdb();
  std::vector<std::string> names;
  require_regular_file(path);
  try {
    openvdb::io::File file(path);
    file.open();
    for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
    file.close();
  } catch (const openvdb::Exception& e) {
    throw FormatError(path, -1, -1, std::string("not a readable .vdb file: ") + e.what());
  }
  return names;
}

namespace {
// The particle list ParticlesToLevelSet reads: world positions and radii.
struct ParticleList {
  using PosType = openvdb::Vec3R;
  const double* xyz;
  const double* radii;
  std::size_t n;
  double radius;
  double min_radius;
  std::size_t size() const { return n; }
  void getPos(std::size_t i, openvdb::Vec3R& p) const {
    p = openvdb::Vec3R(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }
  void getPosRad(std::size_t i, openvdb::Vec3R& p, openvdb::Real& r) const {
    getPos(i, p);
    r = std::max(radii ? radii[i] : radius, min_radius);
  }
};
}  // namespace

Volume Volume::points_to_level_set(const double* points, const double* radii, std::size_t n, double radius,
                                   double voxel_size, double half_width) {
  init_openvdb();
  check_voxel_size(voxel_size);
  if (!std::isfinite(half_width) || half_width < 1)
    throw InvalidInput("half_width must be >= 1 voxel, got " + std::to_string(half_width));
  validate_points(points, n);
  if (radii) {
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(radii[i]) || radii[i] <= 0)
        throw InvalidInput("radius " + std::to_string(i) + " must be finite and > 0");
  } else if (!std::isfinite(radius) || radius <= 0) {
    throw InvalidInput("radius must be finite and > 0, got " + std::to_string(radius));
  }
  double largest = radius;
  if (radii) largest = n ? *std::max_element(radii, radii + n) : 0.0;
  index_box(points, n, voxel_size, largest / voxel_size + half_width, "points to level set");
  auto impl = std::make_unique<Impl>();
  impl->grid = openvdb::createLevelSet<FloatGrid>(voxel_size, half_width);
  VdbInterrupter interrupter;
  openvdb::tools::ParticlesToLevelSet<FloatGrid> raster(*impl->grid, &interrupter);
  // OpenVDB skips spheres above 100 voxels in radius by default (an empty result, silently);
  // the caller bounded the output size, so every sphere is rasterized.
  raster.setRmax(std::max(100.0, largest / voxel_size + 1));
  const ParticleList list{points, radii, n, radius, 1.5 * voxel_size};
  raster.rasterizeSpheres(list);
  interruption_point();
  raster.finalize(/*prune=*/true);
  return Volume(std::move(impl));
}

Volume Volume::sphere(double radius, const std::array<double, 3>& center, double voxel_size, double half_width) {
  init_openvdb();
  check_voxel_size(voxel_size);
  if (!std::isfinite(radius) || radius <= 0) throw InvalidInput("radius must be finite and > 0");
  if (!std::isfinite(half_width) || half_width < 1) throw InvalidInput("half_width must be >= 1 voxel");
  for (double c : center)
    if (!std::isfinite(c)) throw InvalidInput("the centre must be finite");
  auto impl = std::make_unique<Impl>();
  impl->grid = openvdb::tools::createLevelSetSphere<FloatGrid>(
      float(radius), openvdb::Vec3f(float(center[0]), float(center[1]), float(center[2])), float(voxel_size),
      float(half_width));
  return Volume(std::move(impl));
}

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
