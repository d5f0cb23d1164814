#pragma once
// Sparse volumes on OpenVDB: float (level sets, fog), bool (occupancy) and uint8 (opacity or
// coverage, 0 transparent to 255 opaque) grids behind one pimpl, so no OpenVDB header leaks
// from here: only the sources of cpp/src/volume/ pay OpenVDB's compile cost.
//
// Index space: voxel (i, j, k) has its centre at world point origin + voxel_size * (i, j, k)
// (a uniform linear transform with a translation). Dense arrays are x-major: element
// [i][j][k] (numpy C order, shape (nx, ny, nz)) is voxel (i0 + i, j0 + j, k0 + k).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shapekit/marching_cubes.hpp"
#include "shapekit/types.hpp"

namespace shapekit {

enum class VolumeClass { Unknown, LevelSet, FogVolume };
enum class VoxelType { Float, Bool, UInt8 };

// Polygons out of volume -> mesh: points (3 doubles each) and CSR faces.
struct VolumeMesh {
  std::vector<double> points;
  Csr faces;
};

// Surface voxelization: the voxels whose closed cube (centre origin + voxel_size * (i, j, k),
// side voxel_size) meets a triangle of the mesh (any mesh, open or closed; polygons with more
// than four corners fan-triangulated), by the separating-axis triangle/box test (Akenine-Moller:
// box axes, triangle normal, the nine edge cross products), threaded over triangles. Returns
// (i, j, k) triples, each voxel once, sorted lexicographically (i, then j, then k). Throws
// InvalidInput for bad faces, non-finite points, a bad voxel size or origin, and indices
// beyond +-2^30 or a mesh spanning more than 2^21 voxels along an axis.
// O(F + V_out log V_out), the candidate voxels bounded per triangle by its plane.
std::vector<std::int32_t> surface_voxels(const double* points, std::size_t n_vertices, FaceListView faces,
                                         double voxel_size, const std::array<double, 3>& origin);

class Volume {
 public:
  // An empty volume (every voxel inactive at `background`). Throws InvalidInput for a
  // voxel size that is not finite and > 0, an origin that is not finite, a NaN background, or
  // a background a bool (0, 1) or uint8 (0..255) grid cannot hold.
  Volume(double voxel_size, const std::array<double, 3>& origin, double background, VolumeClass cls,
         VoxelType type = VoxelType::Float);
  ~Volume();
  Volume(Volume&&) noexcept;
  Volume& operator=(Volume&&) noexcept;
  Volume copy() const;

  // Signed distance narrow band (half_width voxels each side) of a closed, outward mesh;
  // polygons with more than four corners are fan-triangulated. Threaded (TBB). `renormalize`
  // and `remove_intersecting` are OpenVDB's renormalization of the voxels at the zero crossing
  // and its removal of voxels from self-intersecting parts (both on in OpenVDB's default).
  static Volume mesh_to_level_set(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                                  double half_width, bool renormalize = true, bool remove_intersecting = true);
  // The same band with every voxel exact: Embree closest points, pseudonormal signs (exact for
  // closed meshes at any resolution); the default of the Python facade, and the band behind
  // mesh_to_occupancy and mesh_to_coverage.
  static Volume mesh_to_exact_level_set(const double* points, std::size_t n_vertices, FaceListView faces,
                                        double voxel_size, double half_width);
  // Unsigned distance up to band_width voxels from the surface (any mesh, open or closed).
  static Volume mesh_to_unsigned_distance(const double* points, std::size_t n_vertices, FaceListView faces,
                                          double voxel_size, double band_width);

  // Solid voxelization of a closed, outward mesh on the lattice voxel_size * (i, j, k).
  // Occupancy: a bool grid, active and true where the voxel centre is inside (the interior of
  // the signed distance band, OpenVDB sdfInteriorMask: the deep inside is stored as tiles).
  // Coverage: a uint8 grid, the fraction of each voxel's cube inside the mesh times 255,
  // counted on supersample^3 sub-points per voxel by trilinear interpolation of the signed
  // distance (exact for a plane); voxels fully outside stay inactive at 0. Both threaded.
  static Volume mesh_to_occupancy(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size);
  static Volume mesh_to_coverage(const double* points, std::size_t n_vertices, FaceListView faces, double voxel_size,
                                 int supersample);

  // Narrow-band level set of the union of spheres around n points (OpenVDB particles to level
  // set): radius radii[i] (or `radius` for all when radii is null), world units. Spheres under
  // 1.5 voxels in radius are raised to 1.5 voxels (OpenVDB skips smaller ones). Throws
  // InvalidInput for non-finite points and radii <= 0.
  static Volume points_to_level_set(const double* points, const double* radii, std::size_t n, double radius,
                                    double voxel_size, double half_width);

  // Narrow-band level set of an analytic sphere (OpenVDB createLevelSetSphere: only the band's
  // voxels are visited, so 512³ and beyond are cheap).
  static Volume sphere(double radius, const std::array<double, 3>& center, double voxel_size, double half_width);

  // Copies a dense x-major block whose first element is voxel `index_min` into the tree.
  // Values within `tolerance` of the background stay inactive. Throws InvalidInput on NaN.
  // The float overload is for float volumes, the byte one for bool (nonzero is true) and
  // uint8 volumes (values equal to the background stay inactive).
  void insert_dense(const float* values, const std::array<std::int64_t, 3>& index_min,
                    const std::array<std::int64_t, 3>& dims, float tolerance);
  void insert_dense(const std::uint8_t* values, const std::array<std::int64_t, 3>& index_min,
                    const std::array<std::int64_t, 3>& dims);
  // For level sets after insert_dense: deactivates voxels with |v| >= background, clamps
  // them to +-background and flood-fills the signs of inactive tiles and voxels.
  void finalize_level_set();

  // Level-set CSG (OpenVDB csg*Copy): both must be level sets with the same transform (voxel
  // size and origin); throws InvalidInput otherwise. The inputs are not modified.
  enum class CsgOp { Union, Intersection, Difference };
  static Volume csg(const Volume& a, const Volume& b, CsgOp op);

  // Level-set filters (OpenVDB LevelSetFilter; in place, threaded). offset: phi += distance
  // (world units; > 0 erodes, < 0 dilates), in half-voxel steps re-tracked each time.
  // smooth: "gaussian", "mean", "median" (kernel width in voxels) or "mean_curvature",
  // "laplacian", `iterations` times. renormalize: restores |grad phi| = 1 in the band.
  // Throw InvalidInput unless the volume is a level set.
  void offset(double distance);
  // Morphing (OpenVDB LevelSetMorphing): advects this level set toward `target` for `time`
  // (phi moves at speed phi - phi_target, so a gap of d inside the band shrinks as
  // d exp(-time), in steps of at most half a time unit so that it never overshoots). Both
  // must be level sets; returns the number of CFL steps taken.
  std::size_t morph(const Volume& target, double time);
  void smooth(const std::string& filter, int width, int iterations);
  void renormalize();

  // .vdb files (OpenVDB's own format, readable by other VDB tools). read takes the named
  // grid, or the first float, bool or uint8 grid when `name` is empty; throws FormatError for
  // unreadable files, missing grids and grids of other value types.
  void write(const std::string& path, const std::string& name) const;
  static Volume read(const std::string& path, const std::string& name);
  static std::vector<std::string> grid_names(const std::string& path);

  double voxel_size() const;
  std::array<double, 3> origin() const;  // world centre of voxel (0, 0, 0)
  double background() const;
  VolumeClass volume_class() const;
  VoxelType voxel_type() const;
  // The same voxels as another type: float from bool (0, 1) or uint8 (0..255, unscaled), bool
  // from the others (nonzero is true), uint8 from float (rounded, clamped to 0..255).
  Volume converted(VoxelType type) const;
  std::size_t active_voxel_count() const;
  std::size_t leaf_count() const;
  // Inclusive index bbox of the active voxels (min xyz, max xyz); false when empty.
  bool index_bbox(std::array<std::int64_t, 6>& out) const;
  std::size_t memory_bytes() const;  // the tree's own memory use
  std::size_t dense_bytes() const;   // an array of the voxel type over the active index bbox

  // Dense float array over [index_min, index_min + dims), x-major. Threaded. to_dense for
  // float volumes, to_dense_bytes for bool (0, 1) and uint8 ones.
  std::vector<float> to_dense(const std::array<std::int64_t, 3>& index_min,
                              const std::array<std::int64_t, 3>& dims) const;
  std::vector<std::uint8_t> to_dense_bytes(const std::array<std::int64_t, 3>& index_min,
                                           const std::array<std::int64_t, 3>& dims) const;
  // World-space trilinear interpolation at n points (3 doubles each), of 0/1 for bool grids. Threaded.
  void sample(const double* points, std::size_t n, double* out) const;
  // Index-space value lookup (no interpolation) at n (i, j, k) triples.
  void values_at(const std::int32_t* ijk, std::size_t n, float* out) const;
  // Active voxels: (i, j, k) triples and their values, in tree order.
  void active_voxels(std::vector<std::int32_t>& ijk, std::vector<float>& values) const;
  // First zero crossing of n rays (origins, directions: 3 doubles each) with a level set
  // (OpenVDB LevelSetRayIntersector, threaded): t in units of the direction's length (inf on a
  // miss), hit points and unit normals (NaN on a miss). Throws InvalidInput unless a level set,
  // and for non-finite or zero-length rays.
  void intersect_rays(const double* origins, const double* directions, std::size_t n, double* t, double* points,
                      double* normals) const;

  // Isosurface (OpenVDB volumeToMesh): quads and triangles, wound so that their normals point
  // towards larger values... flipped for level sets so that they point outward (towards +).
  VolumeMesh to_mesh(double isovalue, double adaptivity) const;
  // Classic marching cubes (marching_cubes.hpp) of a float volume over every cell that
  // touches one of the tree's 8^3 leaf blocks (where a level set's band lives; leaves are
  // meshed in parallel, then welded). Wound counter-clockwise seen from above the isovalue.
  IsoSurface marching_cubes(double isovalue) const;

 private:
  struct Impl;
  explicit Volume(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace shapekit
