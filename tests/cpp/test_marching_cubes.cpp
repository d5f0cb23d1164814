// Marching cubes of a sampled sphere: a closed genus-0 surface whose vertices lie on the sphere
// (linear interpolation of the exact distance along grid edges) and whose volume is the ball's.
#include <gtest/gtest.h>
#include <shapekit/marching_cubes.hpp>
#include <shapekit/topology.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

TEST(MarchingCubes, SphereOfRadiusOne) {
  const std::int64_t n = 41;
  const double voxel = 0.06, origin = -1.2, radius = 1.0;
  std::vector<float> samples(n * n * n);
  for (std::int64_t i = 0; i < n; ++i)
    for (std::int64_t j = 0; j < n; ++j)
      for (std::int64_t k = 0; k < n; ++k) {
        const double x = origin + voxel * i, y = origin + voxel * j, z = origin + voxel * k;
        samples[(i * n + j) * n + k] = static_cast<float>(std::sqrt(x * x + y * y + z * z) - radius);
      }
  const shapekit::IsoSurface surface =
      shapekit::marching_cubes(samples.data(), {n, n, n}, 0.0, voxel, {origin, origin, origin});
  const std::size_t n_points = surface.points.size() / 3, n_triangles = surface.triangles.size() / 3;
  ASSERT_GT(n_triangles, 1000u);

  // Interpolating the exact distance linearly along a grid edge of length h misses the sphere by
  // about h^2 / (8 r) at most; h^2 / r leaves room for the float samples.
  double worst = 0;
  for (std::size_t v = 0; v < n_points; ++v) {
    const double* p = &surface.points[3 * v];
    worst = std::max(worst, std::abs(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - radius));
  }
  EXPECT_LT(worst, voxel * voxel / radius);

  std::vector<shapekit::Index> offsets(n_triangles + 1);
  for (std::size_t f = 0; f <= n_triangles; ++f) offsets[f] = static_cast<shapekit::Index>(3 * f);
  const shapekit::TopologyReport t = shapekit::compute_topology(
      surface.points.data(), n_points, shapekit::FaceListView(offsets.data(), surface.triangles.data(), n_triangles));
  EXPECT_TRUE(t.is_closed && t.is_edge_manifold && t.is_vertex_manifold && t.is_consistently_oriented);
  EXPECT_EQ(t.euler_characteristic, 2);
  ASSERT_TRUE(t.genus.has_value());
  EXPECT_EQ(*t.genus, 0);
  // Outward winding: positive volume, a little under the ball's (the facets are chords).
  const double ball = 4.0 / 3.0 * std::acos(-1.0) * radius * radius * radius;
  ASSERT_TRUE(t.signed_volume.has_value());
  EXPECT_LT(*t.signed_volume, ball);
  EXPECT_GT(*t.signed_volume, 0.99 * ball);
}

TEST(MarchingCubes, FieldWithoutCrossingGivesNothing) {
  const std::vector<float> samples(27, 1.0f);
  const shapekit::IsoSurface surface = shapekit::marching_cubes(samples.data(), {3, 3, 3}, 0.0, 1.0, {0, 0, 0});
  EXPECT_TRUE(surface.points.empty());
  EXPECT_TRUE(surface.triangles.empty());
}

}  // namespace
