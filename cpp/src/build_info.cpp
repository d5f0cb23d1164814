#include "shapekit/build_info.hpp"

#include <OpenMesh/Core/System/config.h>
#include <embree3/rtcore.h>
#include <opensubdiv/version.h>
#include <openvdb/version.h>
#include <tbb/version.h>

namespace shapekit {

std::string version() { return SHAPEKIT_VERSION; }

std::vector<std::pair<std::string, std::string>> library_versions() {
  const auto dotted = [](int major, int minor, int patch) {
    return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
  };
  return {
      {"OpenMesh", dotted(OM_GET_VER, OM_GET_MAJ, OM_GET_MIN)},
      {"OpenSubdiv", dotted(OPENSUBDIV_VERSION_MAJOR, OPENSUBDIV_VERSION_MINOR, OPENSUBDIV_VERSION_PATCH)},
      {"OpenVDB", openvdb::getLibraryVersionString()},
      {"Embree", dotted(RTC_VERSION_MAJOR, RTC_VERSION_MINOR, RTC_VERSION_PATCH)},
      {"TBB", dotted(TBB_VERSION_MAJOR, TBB_VERSION_MINOR, TBB_VERSION_PATCH)},
  };
}

}  // namespace shapekit
