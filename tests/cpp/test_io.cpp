// Mesh files written and read back by the core: text formats are exact, binary STL stores
// float32 (exact for these coordinates), and a broken file names its line.
#include <gtest/gtest.h>
#include <shapekit/error.hpp>
#include <shapekit/io.hpp>

#include <cstdio>
#include <string>
#include <unistd.h>

#include "shapes.hpp"

namespace {

shapekit::MeshData data_of(const shapes::Mesh& mesh) {
  shapekit::MeshData data;
  data.points = mesh.points;
  data.faces.offsets = mesh.offsets;
  data.faces.indices = mesh.indices;
  return data;
}

std::string temp_path(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/shapekit_cpp_test_" + std::to_string(getpid()) + "_" + name;
}

class RoundTrip : public ::testing::TestWithParam<std::pair<const char*, bool>> {};

TEST_P(RoundTrip, KeepsPointsAndFaces) {
  const auto [format, binary] = GetParam();
  // STL holds triangle soups only: the tetrahedron, read back welded (vertices renumbered in
  // order of first appearance, so every corner keeps its position). The other formats keep the
  // cube's quads and numbering exactly.
  const bool stl = std::string(format) == "stl";
  const shapes::Mesh mesh = stl ? shapes::tetrahedron() : shapes::cube();
  const std::string path = temp_path(std::string("round_trip.") + format);
  shapekit::write_mesh(path, data_of(mesh), "", binary);
  const shapekit::MeshData back = shapekit::read_mesh(path, "", /*weld=*/stl);
  std::remove(path.c_str());
  ASSERT_EQ(back.faces.offsets, mesh.offsets);
  ASSERT_EQ(back.n_vertices(), mesh.n_vertices());
  for (std::size_t c = 0; c < mesh.indices.size(); ++c)
    for (int axis = 0; axis < 3; ++axis)
      EXPECT_EQ(back.points[3 * back.faces.indices[c] + axis], mesh.points[3 * mesh.indices[c] + axis]) << c;
  if (!stl) {
    EXPECT_EQ(back.points, mesh.points);
    EXPECT_EQ(back.faces.indices, mesh.indices);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(std::make_pair("obj", false), std::make_pair("off", false),
                                           std::make_pair("ply", false), std::make_pair("ply", true),
                                           std::make_pair("stl", false), std::make_pair("stl", true)));

TEST(Io, ShortestDoublesReadBackExactly) {
  shapes::Mesh mesh = shapes::tetrahedron();
  mesh.points[0] = 0.1;
  mesh.points[4] = 1.0 / 3.0;
  mesh.points[11] = -2.5e-300;
  const std::string text = shapekit::format_mesh(data_of(mesh), "obj");
  const shapekit::MeshData back = shapekit::parse_mesh(text.data(), text.size(), "obj");
  EXPECT_EQ(back.points, mesh.points);
}

TEST(Io, BadFaceIndexNamesFileAndLine) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  try {
    shapekit::parse_mesh(text.data(), text.size(), "obj", "broken.obj");
    FAIL() << "a face index past the vertices was accepted";
  } catch (const shapekit::FormatError& error) {
    EXPECT_EQ(error.path, "broken.obj");
    EXPECT_EQ(error.line, 4);
  }
}

TEST(Io, MissingFileIsAFormatError) {
  EXPECT_THROW(shapekit::read_mesh(temp_path("does_not_exist.off")), shapekit::FormatError);
}

}  // namespace
