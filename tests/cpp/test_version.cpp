// The version the library reports is the one its CMake package was installed with.
#include <gtest/gtest.h>
#include <shapekit/build_info.hpp>

#include <map>

namespace {

TEST(BuildInfo, VersionMatchesThePackage) { EXPECT_EQ(shapekit::version(), SHAPEKIT_PACKAGE_VERSION); }

TEST(BuildInfo, LibraryVersionsNameTheDependencies) {
  std::map<std::string, std::string> versions;
  for (const auto& [name, version] : shapekit::library_versions()) versions[name] = version;
  for (const char* name : {"OpenMesh", "OpenSubdiv", "OpenVDB", "Embree", "TBB"}) {
    ASSERT_EQ(versions.count(name), 1u) << name;
    EXPECT_FALSE(versions[name].empty()) << name;
  }
}

}  // namespace
