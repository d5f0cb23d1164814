#pragma once
// Exceptions thrown by the core. The Python bindings translate each into a Python exception:
// InvalidInput -> ValueError, FormatError -> shapekit.MeshFormatError, NonManifoldError ->
// shapekit.NonManifoldError. Every message names the offending element (face, vertex, line).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace shapekit {

// A caller passed arrays that do not describe a valid mesh (bad index, bad shape, NaN, ...).
struct InvalidInput : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// A file could not be read: `path`, and where known the 1-based `line` or the `byte_offset`.
struct FormatError : std::runtime_error {
  FormatError(std::string path, std::int64_t line, std::int64_t byte_offset, const std::string& what)
      : std::runtime_error(describe(path, line, byte_offset, what)),
        path(std::move(path)),
        line(line),
        byte_offset(byte_offset),
        reason(what) {}

  std::string path;
  std::int64_t line;         // 1-based, or -1 when not a text position
  std::int64_t byte_offset;  // 0-based, or -1 when not known
  std::string reason;

 private:
  static std::string describe(const std::string& path, std::int64_t line, std::int64_t byte_offset,
                              const std::string& what) {
    std::string where = path;
    if (line >= 0) where += ":" + std::to_string(line);
    if (byte_offset >= 0) where += " (byte " + std::to_string(byte_offset) + ")";
    return where + ": " + what;
  }
};

// The half-edge structure cannot hold the input as given and the caller asked not to split it.
struct NonManifoldError : std::invalid_argument {
  NonManifoldError(const std::string& what, std::vector<std::int32_t> faces)
      : std::invalid_argument(what), faces(std::move(faces)) {}
  std::vector<std::int32_t> faces;  // every face involved, ascending
};

}  // namespace shapekit
