// The half-edge mesh and the topology report built from flat arrays, against counts and
// invariants known for the shapes.
#include <gtest/gtest.h>
#include <shapekit/error.hpp>
#include <shapekit/mesh.hpp>
#include <shapekit/mesh_arrays.hpp>
#include <shapekit/topology.hpp>

#include <cmath>

#include "shapes.hpp"

namespace {

TEST(HalfEdgeMesh, CountsOfATetrahedron) {
  const shapes::Mesh tet = shapes::tetrahedron();
  const shapekit::HalfEdgeMesh mesh(tet.points.data(), tet.n_vertices(), tet.faces());
  EXPECT_EQ(mesh.n_vertices(), 4u);
  EXPECT_EQ(mesh.n_edges(), 6u);
  EXPECT_EQ(mesh.n_faces(), 4u);
  EXPECT_EQ(mesh.n_halfedges(), 12u);
  EXPECT_TRUE(mesh.split_report().empty());
  EXPECT_EQ(mesh.valence(), (std::vector<shapekit::Index>{3, 3, 3, 3}));
  // Face 3 (1, 2, 3) faces the direction (1, 1, 1) / sqrt(3).
  const std::vector<double> normals = shapekit::face_normals(
      shapekit::MeshArrays{mesh.points(), mesh.n_vertices(), shapekit::FaceListView(mesh.faces())});
  for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(normals[9 + axis], 1 / std::sqrt(3.0), 1e-15);
}

TEST(HalfEdgeMesh, PointsAreTheInputPoints) {
  const shapes::Mesh cube = shapes::cube();
  const shapekit::HalfEdgeMesh mesh(cube.points.data(), cube.n_vertices(), cube.faces());
  ASSERT_EQ(mesh.n_vertices(), 8u);
  for (std::size_t i = 0; i < cube.points.size(); ++i) EXPECT_EQ(mesh.points()[i], cube.points[i]);
  EXPECT_EQ(mesh.n_edges(), 12u);
  EXPECT_EQ(mesh.faces().indices, cube.indices);
}

TEST(HalfEdgeMesh, EdgeWithThreeFacesIsSplitOrRefused) {
  // Three triangles on the edge 0-1.
  const std::vector<double> points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
  const std::vector<shapekit::Index> offsets = {0, 3, 6, 9};
  const std::vector<shapekit::Index> corners = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  const shapekit::FaceListView faces(offsets.data(), corners.data(), 3);
  const shapekit::HalfEdgeMesh split(points.data(), 5, faces);
  EXPECT_FALSE(split.split_report().empty());
  EXPECT_EQ(split.n_faces(), 3u);  // nothing dropped
  EXPECT_EQ(split.split_report().cut_edges, (std::vector<shapekit::Index>{0, 1}));
  EXPECT_THROW(shapekit::HalfEdgeMesh(points.data(), 5, faces, shapekit::NonManifoldPolicy::Raise),
               shapekit::NonManifoldError);
}

TEST(HalfEdgeMesh, BadIndexIsInvalidInput) {
  const shapes::Mesh tet = shapes::tetrahedron();
  std::vector<shapekit::Index> corners = tet.indices;
  corners[5] = 7;
  const shapekit::FaceListView faces(tet.offsets.data(), corners.data(), tet.n_faces());
  try {
    shapekit::HalfEdgeMesh(tet.points.data(), tet.n_vertices(), faces);
    FAIL() << "an index past the vertices was accepted";
  } catch (const shapekit::InvalidInput& error) {
    EXPECT_NE(std::string(error.what()).find("face 1"), std::string::npos) << error.what();
  }
}

// A closed, orientable, connected surface of V vertices, E edges and F faces: V - E + F = 2 - 2 g.
void expect_closed_surface(const shapekit::TopologyReport& t, std::size_t n_vertices, std::size_t n_edges,
                           std::size_t n_faces, std::int64_t genus) {
  EXPECT_EQ(t.n_vertices, n_vertices);
  EXPECT_EQ(t.n_edges, n_edges);
  EXPECT_EQ(t.n_faces, n_faces);
  EXPECT_EQ(t.euler_characteristic, 2 - 2 * genus);
  ASSERT_TRUE(t.genus.has_value());
  EXPECT_EQ(*t.genus, genus);
  EXPECT_TRUE(t.is_closed && t.is_edge_manifold && t.is_vertex_manifold && t.is_orientable);
  EXPECT_TRUE(t.is_consistently_oriented);
  EXPECT_EQ(t.n_components, 1u);
  EXPECT_EQ(t.n_boundary_loops, 0u);
}

TEST(Topology, TetrahedronIsASphere) {
  const shapes::Mesh tet = shapes::tetrahedron();
  const shapekit::TopologyReport t = shapekit::compute_topology(tet.points.data(), tet.n_vertices(), tet.faces());
  expect_closed_surface(t, 4, 6, 4, 0);
  ASSERT_TRUE(t.signed_volume.has_value());
  EXPECT_NEAR(*t.signed_volume, 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(t.area, 1.5 + std::sqrt(3.0) / 2, 1e-15);
  EXPECT_EQ(t.bbox, (std::array<double, 6>{0, 0, 0, 1, 1, 1}));
}

TEST(Topology, TorusHasGenusOne) {
  const shapes::Mesh torus = shapes::torus(8, 6);
  const shapekit::TopologyReport t = shapekit::compute_topology(torus.points.data(), torus.n_vertices(), torus.faces());
  expect_closed_surface(t, 48, 96, 48, 1);
}

TEST(Topology, OpenCubeHasOneBoundaryLoop) {
  shapes::Mesh open = shapes::cube();
  open.indices.resize(open.offsets[5]);  // drop the last face, (3, 0, 4, 7)
  open.offsets.pop_back();
  const shapekit::TopologyReport t = shapekit::compute_topology(open.points.data(), open.n_vertices(), open.faces());
  EXPECT_FALSE(t.is_closed);
  EXPECT_FALSE(t.signed_volume.has_value());
  EXPECT_EQ(t.n_boundary_edges, 4u);
  ASSERT_EQ(t.n_boundary_loops, 1u);
  EXPECT_EQ(t.boundary_loops.offsets, (std::vector<shapekit::Index>{0, 4}));
  EXPECT_EQ(t.euler_characteristic, 1);  // a disk
  ASSERT_TRUE(t.genus.has_value());
  EXPECT_EQ(*t.genus, 0);
}

TEST(Topology, PinchVertexIsReported) {
  // Two triangles sharing only vertex 0.
  const std::vector<double> points = {0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0};
  const std::vector<shapekit::Index> offsets = {0, 3, 6};
  const std::vector<shapekit::Index> corners = {0, 1, 2, 0, 3, 4};
  const shapekit::TopologyReport t =
      shapekit::compute_topology(points.data(), 5, shapekit::FaceListView(offsets.data(), corners.data(), 2));
  EXPECT_FALSE(t.is_vertex_manifold);
  EXPECT_EQ(t.nonmanifold_vertices, (std::vector<shapekit::Index>{0}));
  EXPECT_FALSE(t.genus.has_value());
}

}  // namespace
