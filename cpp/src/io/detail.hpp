#pragma once
// Private helpers shared by the mesh readers and writers of this folder, and by the other areas
// that read or write files or format numbers in messages (not installed; the public interface
// is shapekit/io.hpp and shapekit/files.hpp).
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "shapekit/error.hpp"
#include "shapekit/io.hpp"

namespace shapekit {
namespace io::detail {

using i64 = std::int64_t;
constexpr i64 kMaxIndex = std::numeric_limits<Index>::max();

// Printable rendering of file bytes for messages: non-ASCII and control bytes as \xNN, cut at
// max_len characters. Messages must stay ASCII: they become Python strings.
std::string escape(std::string_view s, std::size_t max_len = 40);
std::string quoted(std::string_view s);  // 'escaped'
std::string count_of(i64 n, const std::string& singular, const std::string& plural);
std::string format_double(double v);  // shortest round-trip form
std::string lower(std::string_view s);
bool iequals(std::string_view a, std::string_view b);  // ASCII case-insensitive

// Whole-token number parsing (a leading '+' is accepted). to_double accepts nan/inf (callers
// check finiteness) and maps values beyond double's range to +-inf or to 0.
bool to_double(std::string_view token, double& out);
bool to_int(std::string_view token, std::int64_t& out);
bool to_integral(std::string_view token, std::int64_t& out);  // also "3.0"

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// '\n', or '\r' for files with classic-Mac line ends only.
char detect_eol(const char* b, const char* e);

// One logical text line: [b, e) trimmed, comment removed.
struct Line {
  const char* b = nullptr;
  const char* e = nullptr;
  i64 number = 0;       // 1-based number of its (first) physical line
  i64 offset = 0;       // byte offset of b in the file
  bool joined = false;  // continuation lines joined in a scratch buffer
  i64 offset_of(const char* p) const { return joined ? offset : offset + (p - b); }
};

// Yields the non-blank lines of [begin, end), after removing `comment` (0: none) to the end of
// the line and, with `continuation`, joining lines that end in a backslash.
class LineReader {
 public:
  LineReader(const char* data, const char* begin, const char* end, i64 lines_before, char eol, char comment,
             bool continuation)
      : data_(data), p_(begin), end_(end), lineno_(lines_before), eol_(eol), comment_(comment), cont_(continuation) {}
  bool next(Line& line);
  i64 physical_lines() const { return lineno_; }

 private:
  void physical(const char*& b, const char*& e);
  const char* data_;
  const char* p_;
  const char* end_;
  i64 lineno_;
  char eol_;
  char comment_;
  bool cont_;
  std::string scratch_;
};

// Whitespace-separated tokens of a line.
struct Tokens {
  const char* p;
  const char* e;
  explicit Tokens(const Line& l) : p(l.b), e(l.e) {}
  bool next(std::string_view& tok) {
    while (p < e && is_space(*p)) ++p;
    if (p == e) return false;
    const char* b = p;
    while (p < e && !is_space(*p)) ++p;
    tok = std::string_view(b, static_cast<std::size_t>(p - b));
    return true;
  }
  bool empty() {
    while (p < e && is_space(*p)) ++p;
    return p == e;
  }
};

// Colour values to bytes, as the reference readers do: integer-typed values are clipped to
// [0, 255]; floating values are scaled by 255 if none exceeds 1, else clipped; then rounded.
void colors_to_uint8(const std::vector<double>& values, bool integer_type, std::vector<std::uint8_t>& out);

// Counts one more occurrence of `kind` (kept in first-seen order).
void ignore_once(std::vector<std::pair<std::string, i64>>& ignored, std::string_view kind);

// Little-endian / big-endian loads and stores.
inline bool host_big_endian() {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  return true;
#else
  return false;
#endif
}
template <class T>
inline T load(const unsigned char* p, bool swap) {
  static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return v;
}
template <class T>
inline void store_le(std::string& out, T value) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (host_big_endian()) std::reverse(b, b + sizeof(T));
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

MeshData read_obj(const std::string& path, const char* data, std::size_t size);
MeshData read_off(const std::string& path, const char* data, std::size_t size);
MeshData read_stl(const std::string& path, const char* data, std::size_t size);
MeshData read_ply(const std::string& path, const char* data, std::size_t size);

}  // namespace io::detail
}  // namespace shapekit
