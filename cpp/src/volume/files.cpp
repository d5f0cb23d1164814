// .vdb files of shapekit::Volume: writing (checked, replacing the old file only when complete),
// reading one grid and listing the grids' names.
#include <openvdb/io/File.h>

#include <sstream>
#include <stdexcept>

#include "shapekit/error.hpp"
#include "shapekit/files.hpp"
#include "volume/detail.hpp"

namespace shapekit {

using namespace volume::detail;

namespace {
// The bytes io::File::write would put in a .vdb file. io::File writes straight into the target
// without checking its stream, so a failed write went unnoticed; the archive's seekable writer
// (protected in io::Archive) fills a string instead, which replace_file then writes checked.
class VdbBytes : public openvdb::io::Archive {
 public:
  std::string operator()(const openvdb::GridCPtrVec& grids) const {
    std::ostringstream out(std::ios_base::out | std::ios_base::binary);
    write(out, grids, /*seekable=*/true);
    if (!out) throw std::runtime_error("could not serialise the grid");
    return std::move(out).str();
  }
};
}  // namespace

void Volume::write(const std::string& path, const std::string& name) const {
  openvdb::GridBase::Ptr grid = impl_->base().deepCopyGrid();  // setName must not touch a shared grid
  grid->setName(name.empty() ? "volume" : name);
  std::string bytes;
  try {
    bytes = VdbBytes()(openvdb::GridCPtrVec{grid});
  } catch (const openvdb::Exception& e) {
    throw FormatError(path, -1, -1, std::string("cannot write the .vdb file: ") + e.what());
  }
  replace_file(path, bytes);
}

Volume Volume::read(const std::string& path, const std::string& name) {
  init_openvdb();
  require_regular_file(path);  // OpenVDB would wait forever on a FIFO
  openvdb::GridBase::Ptr base;
  try {
    openvdb::io::File file(path);
    file.open();
    if (name.empty()) {
      for (auto it = file.beginName(); it != file.endName(); ++it) {
        openvdb::GridBase::Ptr meta = file.readGridMetadata(it.gridName());
        if (meta->isType<FloatGrid>() || meta->isType<BoolGrid>() || meta->isType<UInt8Grid>()) {
          base = file.readGrid(it.gridName());
          break;
        }
      }
      if (!base) throw FormatError(path, -1, -1, "the file holds no float, bool or uint8 grid");
    } else {
      if (!file.hasGrid(name)) throw FormatError(path, -1, -1, "the file holds no grid named '" + name + "'");
      base = file.readGrid(name);
    }
    file.close();
  } catch (const openvdb::Exception& e) {
    throw FormatError(path, -1, -1, std::string("not a readable .vdb file: ") + e.what());
  }
  auto impl = std::make_unique<Impl>();
  impl->set(base);
  if (!impl->grid && !impl->mask && !impl->bytes)
    throw FormatError(path, -1, -1,
                      "grid '" + base->getName() + "' holds " + base->valueType() +
                          " values; shapekit.Volume reads float, bool and uint8 grids");
  if (!base->transform().isLinear() || !base->hasUniformVoxels())
    throw FormatError(path, -1, -1, "grid '" + base->getName() + "' has a non-uniform or non-linear transform");
  return Volume(std::move(impl));
}

std::vector<std::string> Volume::grid_names(const std::string& path) {
  init_openvdb();
  std::vector<std::string> names;
  require_regular_file(path);
  try {
    openvdb::io::File file(path);
    file.open();
    for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
    file.close();
  } catch (const openvdb::Exception& e) {
    throw FormatError(path, -1, -1, std::string("not a readable .vdb file: ") + e.what());
  }
  return names;
}

}  // namespace shapekit
