#pragma once
// The file handling every shapekit reader and writer goes through.
//
// Reading accepts regular files only: a directory, a FIFO, a device or a socket is refused at
// once (a FIFO is never opened for reading, which would block until a writer appears). Writing
// never touches the target until the new contents are complete: they go to a temporary file
// beside it, every write is checked, the data is flushed to disk, and the temporary file is
// renamed over the target. A failure (disk full, file-size limit, I/O error) leaves the old file
// as it was and no temporary file behind.
//
// Paths are byte strings, passed to the system as they are (file names need not be UTF-8); a
// path with a NUL byte is refused (InvalidInput), since the system would silently cut it there.
// Every other error is a FormatError naming the path; a FileError where a system call failed.
#include <cstdint>
#include <string>
#include <string_view>

#include "shapekit/error.hpp"

namespace shapekit {

// A file operation the system refused: `os_error` is the errno (the bindings raise the matching
// OSError kind: FileNotFoundError, IsADirectoryError, PermissionError, ...).
struct FileError : FormatError {
  FileError(std::string path, std::int64_t byte_offset, const std::string& what, int os_error)
      : FormatError(std::move(path), -1, byte_offset, what), os_error(os_error) {}
  int os_error;
};

// Throws unless `path` names an existing regular file (symbolic links are followed). For
// readers that open the file themselves (OpenVDB, third-party readers).
void require_regular_file(const std::string& path);

// The whole contents of a regular file.
std::string read_file(const std::string& path);

// Replaces (or creates) the file `path` with `bytes` as described above. A symbolic link is
// followed: the file it points to is replaced, the link kept. An existing target keeps its
// permission bits; a new one gets the usual 0666 less the umask.
void replace_file(const std::string& path, std::string_view bytes);

}  // namespace shapekit
