// Level sets of shapekit::Volume not read from a grid: signed distance bands of closed meshes
// (OpenVDB's mesh to volume, and the exact band of Embree closest points), unsigned distance to
// any mesh, spheres around points and an analytic sphere.
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/rays.hpp"
#include "volume/detail.hpp"

namespace shapekit {

using namespace volume::detail;

namespace {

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

}  // namespace

// Signed distance band of a closed mesh, exact on every band voxel: the candidates are the
// voxels near enough a voxel a face passes through (see the dilation below: every voxel nearer
// the surface than the band is among them), each an Embree closest-point
// query bounded by the band, signed by the pseudonormal test, which is exact for closed meshes at
// any resolution (thin parts included). The inside tiles come from OpenVDB's signed flood fill.
// O(band voxels * log F), threaded.
FloatGrid::Ptr volume::detail::exact_level_set_grid(const double* points, std::size_t n_vertices, FaceListView faces,
                                                    double voxel_size, double half_width) {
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
  // A band voxel's centre c is within half_width h of a surface point p, and p within 0.5 of a
  // marked voxel's centre m along each axis (0.75 where a degenerate face's edges are sampled
  // every half voxel), so c - m has at most M = floor(h + 0.75) along any axis and
  // L = floor(sqrt(3) h + 1.5 + 0.25 sqrt(3)) in the sum of all three. cube_steps dilations by
  // the 26 neighbours (each adds 1 and 3) and edge_steps by the 18 (1 and 2) reach those; the
  // cube of 26-neighbour dilations alone (h + sqrt(3)/2 of them) queried 1.5 to 2 times as many
  // voxels, most of them beyond the band.
  const int most = int(std::floor(half_width + 0.75));
  const int sum = int(std::floor(std::sqrt(3.0) * (half_width + 0.25) + 1.5));
  const int cube_steps = std::max(0, sum - 2 * most), edge_steps = std::max(0, most - cube_steps);
  if (cube_steps > 0)
    openvdb::tools::dilateActiveValues(candidates->tree(), cube_steps, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::IGNORE_TILES);
  if (edge_steps > 0)
    openvdb::tools::dilateActiveValues(candidates->tree(), edge_steps, openvdb::tools::NN_FACE_EDGE,
                                       openvdb::tools::IGNORE_TILES);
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
  {
    const ProgressStage queries(0.1, 1.0);  // the band's voxels before: the queries are most of the time
    scene.signed_distance(centres.data(), distance.size(), 0, background, distance.data());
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

}  // namespace shapekit
