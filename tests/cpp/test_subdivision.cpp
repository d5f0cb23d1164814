// Uniform refinement counts: every level of Catmull-Clark turns an n-gon into n quads, every
// level of Loop a triangle into four; the new vertices are one per face (Catmull-Clark), one per
// edge and one per old vertex, so V, E and F follow from Euler's formula on a closed mesh.
#include <gtest/gtest.h>
#include <shapekit/error.hpp>
#include <shapekit/subdivision.hpp>
#include <shapekit/topology.hpp>

#include <cmath>

#include "shapes.hpp"

namespace {

shapekit::SubdivisionInput input_of(const shapes::Mesh& mesh) {
  shapekit::SubdivisionInput input;
  input.points = mesh.points.data();
  input.n_vertices = mesh.n_vertices();
  input.faces = mesh.faces();
  return input;
}

TEST(Subdivision, CatmullClarkOfACube) {
  const shapes::Mesh cube = shapes::cube();
  shapekit::SubdivisionOptions options;
  options.scheme = shapekit::SubdivisionScheme::CatmullClark;
  for (int levels = 1; levels <= 3; ++levels) {
    options.levels = levels;
    const shapekit::SubdivisionResult r = shapekit::subdivide(input_of(cube), options);
    const std::size_t faces = 6u << (2 * levels);  // x4 per level
    EXPECT_EQ(r.faces.n_rows(), faces);
    EXPECT_EQ(shapekit::estimate_subdivided_faces(cube.faces(), options.scheme, levels), faces);
    // All quads: E = 2 F, and V = 2 + E - F on the sphere.
    EXPECT_EQ(r.points.size() / 3, 2 + faces);
    const shapekit::TopologyReport t =
        shapekit::compute_topology(r.points.data(), r.points.size() / 3, shapekit::FaceListView(r.faces));
    EXPECT_EQ(t.euler_characteristic, 2);
    EXPECT_TRUE(t.is_closed && t.is_consistently_oriented);
  }
}

TEST(Subdivision, CatmullClarkLevelOneFacePoint) {
  // A face point is the centroid of its face: the bottom face's (0.5, 0.5, 0) is one of the
  // refined vertices (the API does not promise their order).
  const shapes::Mesh cube = shapes::cube();
  shapekit::SubdivisionOptions options;
  const shapekit::SubdivisionResult r = shapekit::subdivide(input_of(cube), options);
  bool found = false;
  for (std::size_t v = 0; v < r.points.size() / 3; ++v)
    found |= r.points[3 * v] == 0.5 && r.points[3 * v + 1] == 0.5 && r.points[3 * v + 2] == 0.0;
  EXPECT_TRUE(found) << "no refined vertex at the bottom face's centroid (0.5, 0.5, 0)";
}

TEST(Subdivision, LoopOfATetrahedron) {
  const shapes::Mesh tet = shapes::tetrahedron();
  shapekit::SubdivisionOptions options;
  options.scheme = shapekit::SubdivisionScheme::Loop;
  options.levels = 2;
  const shapekit::SubdivisionResult r = shapekit::subdivide(input_of(tet), options);
  EXPECT_EQ(r.faces.n_rows(), 64u);     // 4 * 4^2
  EXPECT_EQ(r.points.size() / 3, 34u);  // V = 2 + E - F with E = 3F / 2
  EXPECT_EQ(r.faces.indices.size(), 3 * 64u);
}

TEST(Subdivision, LimitPointsLieInsideTheControlHull) {
  // Catmull-Clark limit surfaces lie in the convex hull of the control points.
  const shapes::Mesh cube = shapes::cube();
  shapekit::SubdivisionOptions options;
  options.levels = 2;
  const shapekit::SubdivisionResult r = shapekit::subdivide_limit(input_of(cube), options);
  ASSERT_EQ(r.limit_points.size(), r.points.size());
  for (double x : r.limit_points) {
    EXPECT_GT(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
}

TEST(Subdivision, LoopRefusesQuads) {
  const shapes::Mesh cube = shapes::cube();
  shapekit::SubdivisionOptions options;
  options.scheme = shapekit::SubdivisionScheme::Loop;
  EXPECT_THROW(shapekit::subdivide(input_of(cube), options), shapekit::InvalidInput);
}

}  // namespace
