// Regular-file checks, whole-file reading and replacement by rename (see shapekit/files.hpp).
#include "shapekit/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>

#include "io/detail.hpp"
#include "shapekit/error.hpp"

namespace shapekit {

namespace {

using io::detail::quoted;

void require_no_nul(const std::string& path) {
  if (path.find('\0') != std::string::npos) throw InvalidInput("the path " + quoted(path) + " contains a NUL byte");
}

// FileError with the system's reason appended, or FormatError where no call failed (os_error 0).
[[noreturn]] void fail(const std::string& path, const std::string& what, int os_error, std::int64_t byte = -1) {
  if (!os_error) throw FormatError(path, -1, byte, what);
  throw FileError(path, byte, what + ": " + std::strerror(os_error), os_error);
}

// What a non-regular file is, for messages; "" for a regular file.
const char* kind_of(mode_t mode) {
  if (S_ISREG(mode)) return "";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// A directory is reported as EISDIR (IsADirectoryError in Python); other kinds have no errno.
void require_regular(const std::string& path, mode_t mode, const char* verb) {
  const char* kind = kind_of(mode);
  if (!*kind) return;
  if (S_ISDIR(mode)) throw FileError(path, -1, std::string("cannot ") + verb + ": it is a directory", EISDIR);
  fail(path, std::string("cannot ") + verb + ": it is " + kind + ", not a regular file", 0);
}

struct Fd {
  int fd = -1;
  Fd() = default;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// A new file beside the target that is removed again unless commit() renames it over the target.
class TempFile {
 public:
  // `shown` is the path the caller gave (for messages); `target` the file to replace.
  TempFile(const std::string& shown, const std::string& target) : shown_(shown), target_(target) {
    const std::size_t slash = target.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "" : target.substr(0, slash + 1);
    std::string base = slash == std::string::npos ? target : target.substr(slash + 1);
    if (base.size() > 200) base.resize(200);  // room for the suffix within NAME_MAX
    thread_local std::mt19937_64 random(
        std::random_device{}() ^ static_cast<std::uint64_t>(::getpid()) ^
        static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
    for (int attempt = 0; attempt < 100; ++attempt) {
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, ".%012llx.tmp",
                    static_cast<unsigned long long>(random() & 0xffffffffffffull));
      name_ = dir + "." + base + suffix;
      fd_ = ::open(name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd_ >= 0) return;
      if (errno != EEXIST) break;
    }
    const int err = errno;
    name_.clear();
    fail(shown_, "cannot open for writing", err);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!name_.empty()) ::unlink(name_.c_str());
  }

  void keep_mode_of(const struct stat& st) { (void)::fchmod(fd_, st.st_mode & 07777); }

  void write(std::string_view bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const std::size_t chunk = std::min<std::size_t>(bytes.size() - done, std::size_t{1} << 30);
      const ssize_t put = ::write(fd_, bytes.data() + done, chunk);
      if (put < 0) {
        if (errno == EINTR) continue;
        fail(shown_, "write failed", errno, static_cast<std::int64_t>(done));
      }
      if (put == 0) fail(shown_, "write failed", EIO, static_cast<std::int64_t>(done));
      done += static_cast<std::size_t>(put);
    }
  }

  void commit() {
    // EINVAL: the file system cannot sync (some special file systems); the data was written.
    if (::fsync(fd_) != 0 && errno != EINVAL) fail(shown_, "write failed", errno);
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0 && errno != EINTR) fail(shown_, "write failed", errno);
    if (::rename(name_.c_str(), target_.c_str()) != 0) fail(shown_, "cannot replace the file", errno);
    name_.clear();
  }

 private:
  std::string shown_;
  std::string target_;
  std::string name_;
  int fd_ = -1;
};

}  // namespace

void require_regular_file(const std::string& path) {
  require_no_nul(path);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail(path, "cannot open file", errno);
  require_regular(path, st.st_mode, "read");
}

std::string read_file(const std::string& path) {
  require_no_nul(path);
  Fd f;
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused right after.
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (f.fd < 0) fail(path, "cannot open file", errno);
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) fail(path, "cannot stat file", errno);
  require_regular(path, st.st_mode, "read");
  std::string buf;
  if (st.st_size > 0) buf.resize(static_cast<std::size_t>(st.st_size));
  std::size_t used = 0;
  for (;;) {
    if (used == buf.size()) buf.resize(std::max<std::size_t>(4096, buf.size() * 2));  // the file grew
    const ssize_t got = ::read(f.fd, buf.data() + used, buf.size() - used);
    if (got < 0) {
      if (errno == EINTR) continue;
      fail(path, "read failed", errno, static_cast<std::int64_t>(used));
    }
    if (got == 0) break;
    used += static_cast<std::size_t>(got);
  }
  buf.resize(used);
  return buf;
}

void replace_file(const std::string& path, std::string_view bytes) {
  require_no_nul(path);
  std::string target = path;
  struct stat st {};
  bool exists = ::lstat(path.c_str(), &st) == 0;
  if (exists && S_ISLNK(st.st_mode)) {
    // Replace the file the link points to, not the link.
    if (char* real = ::realpath(path.c_str(), nullptr)) {
      target = real;
      std::free(real);
      exists = ::stat(target.c_str(), &st) == 0;
    } else {
      exists = false;  // a dangling link is replaced by the new file
    }
  }
  if (exists) {
    require_regular(path, st.st_mode, "write");
  }
  TempFile temp(path, target);
  if (exists) temp.keep_mode_of(st);
  temp.write(bytes);
  temp.commit();
}

}  // namespace shapekit
