#pragma once
// The geometry libraries the core is compiled and linked against, with their versions as the
// headers state them. Each library's header is included by this one translation unit, so a
// missing or mismatched package fails the build here rather than in a later area.
#include <string>
#include <utility>
#include <vector>

namespace shapekit {

// shapekit's own version, "major.minor.patch" (cmake/shapekit_version.cmake).
std::string version();

// {name, version} pairs for OpenMesh, OpenSubdiv, OpenVDB, Embree and TBB.
std::vector<std::pair<std::string, std::string>> library_versions();

}  // namespace shapekit
