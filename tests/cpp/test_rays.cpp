// Ray queries against shapes whose hits are known in closed form.
#include <gtest/gtest.h>
#include <shapekit/error.hpp>
#include <shapekit/rays.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "shapes.hpp"

namespace {

shapekit::RayBatch batch(const std::vector<double>& origins, const std::vector<double>& directions) {
  shapekit::RayBatch rays;
  rays.origins_d = origins.data();
  rays.directions_d = directions.data();
  rays.n = origins.size() / 3;
  return rays;
}

TEST(Rays, CubeHitsAtKnownDistances) {
  const shapes::Mesh cube = shapes::cube();
  shapekit::RayScene scene;
  const shapekit::Index id = scene.add_mesh(cube.points.data(), cube.n_vertices(), cube.faces(), nullptr);
  scene.commit();
  // Up through the bottom face from z = -1; down onto the top face from z = 3; one past the cube.
  const std::vector<double> origins = {0.25, 0.5, -1, 0.5, 0.75, 3, 2, 2, -1};
  const std::vector<double> directions = {0, 0, 1, 0, 0, -2, 0, 0, 1};
  std::vector<double> t(3);
  std::vector<shapekit::Index> shape(3), face(3);
  shapekit::HitArrays out;
  out.t = t.data();
  out.shape = shape.data();
  out.face = face.data();
  // Embree intersects triangles in single precision: t to float accuracy.
  const double eps = 1e-6;
  for (int packet : {1, 16}) {
    scene.intersect(batch(origins, directions), out, packet);
    EXPECT_NEAR(t[0], 1.0, eps);
    EXPECT_NEAR(t[1], 1.0, eps);  // t is in units of the direction's length: 2 per unit
    EXPECT_EQ(t[2], std::numeric_limits<double>::infinity());
    EXPECT_EQ(shape[0], id);
    EXPECT_EQ(face[0], 0);  // bottom
    EXPECT_EQ(face[1], 1);  // top
    EXPECT_EQ(face[2], -1);
  }
  // Every hit along the first ray: in at z = 0, out at z = 1.
  const shapekit::AllHits all = scene.all_hits(batch({0.25, 0.5, -1}, {0, 0, 1}));
  ASSERT_EQ(all.offsets, (std::vector<std::int64_t>{0, 2}));
  EXPECT_NEAR(all.t[0], 1.0, eps);
  EXPECT_NEAR(all.t[1], 2.0, eps);
  EXPECT_EQ(all.face, (std::vector<shapekit::Index>{0, 1}));
}

TEST(Rays, AnalyticSphere) {
  shapekit::RayScene scene;
  const double center[3] = {1, 2, 3};
  scene.add_sphere(center, 0.5);
  scene.commit();
  const std::vector<double> origins = {1, 2, -2, 1, 2, 3};
  const std::vector<double> directions = {0, 0, 1, 1, 0, 0};
  std::vector<double> t(2);
  shapekit::HitArrays out;
  out.t = t.data();
  scene.intersect(batch(origins, directions), out);
  EXPECT_NEAR(t[0], 4.5, 1e-12);  // from z = -2 to the near pole at z = 2.5
  EXPECT_NEAR(t[1], 0.5, 1e-12);  // from the centre out to the surface
  std::vector<std::uint8_t> blocked(2);
  scene.occluded(batch(origins, {0, 0, -1, 0, 1, 0}), blocked.data());
  EXPECT_EQ(blocked, (std::vector<std::uint8_t>{0, 1}));
}

TEST(Rays, SignedDistanceToTheCube) {
  const shapes::Mesh cube = shapes::cube();
  shapekit::RayScene scene;
  const shapekit::Index id = scene.add_mesh(cube.points.data(), cube.n_vertices(), cube.faces(), nullptr);
  scene.commit();
  const std::vector<double> points = {0.5, 0.5, 0.5, 0.5, 0.5, 3, 2, 2, 2};
  std::vector<double> distance(3);
  scene.signed_distance(points.data(), 3, id, 10.0, distance.data());
  EXPECT_NEAR(distance[0], -0.5, 1e-12);
  EXPECT_NEAR(distance[1], 2.0, 1e-12);
  EXPECT_NEAR(distance[2], std::sqrt(3.0), 1e-12);
}

TEST(Rays, ZeroDirectionIsInvalidInput) {
  const std::vector<double> origins = {0, 0, 0}, directions = {0, 0, 0};
  EXPECT_THROW(shapekit::validate_rays(batch(origins, directions)), shapekit::InvalidInput);
}

}  // namespace
