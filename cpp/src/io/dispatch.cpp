// Mesh file I/O: shared helpers, dispatch, welding and validation. The readers live in
// obj.cpp, off.cpp, ply.cpp and stl.cpp, the writers in write.cpp; detail.hpp is their private
// shared header.
#include "io/detail.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <tbb/parallel_for.h>

#include "shapekit/error.hpp"
#include "shapekit/files.hpp"

namespace shapekit {
namespace io::detail {

std::string escape(std::string_view s, std::size_t max_len) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  return out;
}

std::string quoted(std::string_view s) { return "'" + escape(s) + "'"; }

std::string count_of(std::int64_t n, const std::string& singular, const std::string& plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

namespace {

// from_chars takes no leading '+': skip one, and reject an empty number or a second sign.
bool skip_plus_sign(const char*& b, const char* e) {
  if (b != e && *b == '+') {
    ++b;
    if (b == e || *b == '-' || *b == '+') return false;
  }
  return b != e;
}

}  // namespace

bool to_double(std::string_view token, double& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (!skip_plus_sign(b, e)) return false;
  const auto r = std::from_chars(b, e, out);
  if (r.ec == std::errc()) return r.ptr == e;
  if (r.ec != std::errc::result_out_of_range || r.ptr != e) return false;
  // Out of double's range: overflow becomes +-inf (rejected later where values must be
  // finite), underflow becomes a denormal or zero, as Python's float() does.
  const bool negative = *b == '-';
  long double wide = 0;
  const auto r2 = std::from_chars(b, e, wide);
  if (r2.ec == std::errc() && r2.ptr == e) {
    if (std::fabs(wide) > static_cast<long double>(std::numeric_limits<double>::max()))
      out = negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    else
      out = static_cast<double>(wide);
    return true;
  }
  const char* x = b;
  while (x != e && *x != 'e' && *x != 'E') ++x;
  const bool tiny = x != e && x + 1 != e && x[1] == '-';
  if (tiny)
    out = negative ? -0.0 : 0.0;
  else
    out = negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  return true;
}

bool to_int(std::string_view token, std::int64_t& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (!skip_plus_sign(b, e)) return false;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

bool to_integral(std::string_view token, std::int64_t& out) {
  if (to_int(token, out)) return true;
  double d;
  if (!to_double(token, d) || !std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e18) return false;
  out = static_cast<std::int64_t>(d);
  return true;
}

char detect_eol(const char* b, const char* e) {
  if (b == e || std::memchr(b, '\n', static_cast<std::size_t>(e - b))) return '\n';
  return std::memchr(b, '\r', static_cast<std::size_t>(e - b)) ? '\r' : '\n';
}

bool LineReader::next(Line& line) {
  while (p_ < end_) {
    const char* b;
    const char* e;
    physical(b, e);
    if (cont_ && e > b && e[-1] == '\\') {
      const std::int64_t first = lineno_;
      const std::int64_t offset = b - data_;
      scratch_.assign(b, e - 1);
      while (p_ < end_) {
        const char* b2;
        const char* e2;
        physical(b2, e2);
        const bool more = e2 > b2 && e2[-1] == '\\';
        scratch_ += ' ';
        scratch_.append(b2, more ? e2 - 1 : e2);
        if (!more) break;
      }
      const char* sb = scratch_.data();
      const char* se = sb + scratch_.size();
      while (sb < se && is_space(*sb)) ++sb;
      while (se > sb && is_space(se[-1])) --se;
      if (sb == se) continue;
      line = Line{sb, se, first, offset, true};
      return true;
    }
    if (b == e) continue;
    line = Line{b, e, lineno_, b - data_, false};
    return true;
  }
  return false;
}

void LineReader::physical(const char*& b, const char*& e) {
  const char* start = p_;
  const auto* nl = static_cast<const char*>(std::memchr(p_, eol_, static_cast<std::size_t>(end_ - p_)));
  const char* stop = nl ? nl : end_;
  p_ = nl ? nl + 1 : end_;
  ++lineno_;
  if (comment_) {
    const auto* h = static_cast<const char*>(std::memchr(start, comment_, static_cast<std::size_t>(stop - start)));
    if (h) stop = h;
  }
  b = start;
  e = stop;
  while (b < e && is_space(*b)) ++b;
  while (e > b && is_space(e[-1])) --e;
}

void colors_to_uint8(const std::vector<double>& values, bool integer_type, std::vector<std::uint8_t>& out) {
  out.resize(values.size());
  double hi = 0;
  for (double v : values) hi = std::max(hi, v);
  const bool scale = !integer_type && hi <= 1.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    double v = values[i];
    if (scale) {
      v = std::nearbyint(std::clamp(v, 0.0, 1.0) * 255.0);
    } else {
      v = std::nearbyint(std::clamp(v, 0.0, 255.0));
    }
    out[i] = static_cast<std::uint8_t>(v);
  }
}

void ignore_once(std::vector<std::pair<std::string, std::int64_t>>& ignored, std::string_view kind) {
  for (auto& [name, n] : ignored)
    if (name == kind) {
      ++n;
      return;
    }
  ignored.emplace_back(std::string(kind), 1);
}

}  // namespace io::detail

using namespace io::detail;

namespace {

std::string checked_format(const std::string& format, const std::string& path) {
  if (format.empty()) {
    std::string f = mesh_format_from_path(path);
    if (f.empty())
      throw FormatError(path, -1, -1,
                        "cannot tell the mesh format from the file name; pass format='obj', 'off', 'stl' or 'ply'");
    return f;
  }
  std::string f = lower(format);
  if (!f.empty() && f[0] == '.') f.erase(0, 1);
  if (f != "obj" && f != "off" && f != "stl" && f != "ply")
    throw InvalidInput("unknown mesh format " + quoted(format) + "; expected 'obj', 'off', 'stl' or 'ply'");
  return f;
}

// The readers' promise, checked once more at the end: a bad index here is a reader bug.
void check_result(const MeshData& m, const std::string& path) {
  const std::size_t n = m.n_vertices();
  const auto& off = m.faces.offsets;
  bool ok = !off.empty() && off[0] == 0 && static_cast<std::size_t>(off.back()) == m.faces.indices.size() &&
            m.points.size() % 3 == 0;
  for (std::size_t f = 0; ok && f + 1 < off.size(); ++f) ok = off[f + 1] - off[f] >= 3;
  for (std::size_t i = 0; ok && i < m.faces.indices.size(); ++i)
    ok = m.faces.indices[i] >= 0 && static_cast<std::size_t>(m.faces.indices[i]) < n;
  for (std::size_t i = 0; ok && i < m.points.size(); ++i) ok = std::isfinite(m.points[i]);
  if (!ok) throw FormatError(path, -1, -1, "internal error: the reader produced an invalid mesh (please report)");
}

}  // namespace

std::string mesh_format_from_path(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  const std::string ext = lower(std::string_view(path).substr(dot + 1));
  if (ext == "obj" || ext == "off" || ext == "stl" || ext == "ply") return ext;
  return "";
}

MeshData parse_mesh(const char* data, std::size_t size, const std::string& format, const std::string& name, bool weld) {
  const std::string fmt = checked_format(format, name);
  if (size == 0) throw FormatError(name, -1, 0, "empty file");
  MeshData m;
  if (fmt == "obj")
    m = read_obj(name, data, size);
  else if (fmt == "off")
    m = read_off(name, data, size);
  else if (fmt == "stl")
    m = read_stl(name, data, size);
  else
    m = read_ply(name, data, size);
  check_result(m, name);
  if (weld) weld_vertices(m);
  return m;
}

MeshData read_mesh(const std::string& path, const std::string& format, bool weld) {
  const std::string buf = read_file(path);
  return parse_mesh(buf.data(), buf.size(), format, path, weld);
}

void write_mesh(const std::string& path, const MeshData& mesh, const std::string& format, bool binary) {
  const std::string fmt = checked_format(format, path);
  replace_file(path, format_mesh(mesh, fmt, binary));
}

namespace {

std::uint64_t position_bits(double v) {
  if (v == 0.0) v = 0.0;  // -0.0 welds to 0.0
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

std::uint64_t position_hash(const double* p) {
  std::uint64_t h = position_bits(p[0]) * 0x9E3779B97F4A7C15ull;
  h ^= (position_bits(p[1]) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2)) * 0xBF58476D1CE4E5B9ull;
  h ^= (position_bits(p[2]) + 0x94D049BB133111EBull + (h << 6) + (h >> 2)) * 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}

bool same_position(const double* p, const double* q) {
  return position_bits(p[0]) == position_bits(q[0]) && position_bits(p[1]) == position_bits(q[1]) &&
         position_bits(p[2]) == position_bits(q[2]);
}

// Keeps the rows of `values` (width per vertex) of the vertices in `kept`, in parallel.
template <class T>
void keep_rows(std::vector<T>& values, const std::vector<Index>& kept, std::size_t width) {
  if (values.empty()) return;
  std::vector<T> out(width * kept.size());
  tbb::parallel_for(std::size_t{0}, kept.size(), [&](std::size_t j) {
    std::copy_n(values.begin() + width * static_cast<std::size_t>(kept[j]), width, out.begin() + width * j);
  });
  values = std::move(out);
}

}  // namespace

// One open-addressing table keyed by the position's hash. The hashes are computed in parallel
// first, so the sequential insertion loop can run a two-stage prefetch: the slot of the vertex
// kFarAhead rows on, then (once that slot is likely cached) the row its entry points to, which a
// repeated position has to be compared with. Slots carry the hash's high bits as a tag, so
// other positions are rejected without touching their rows. STL soups, whose repeats lie
// anywhere in the file, weld at close to memory speed. New vertices keep the order of their
// first occurrence.
std::size_t weld_vertices(MeshData& m) {
  const std::size_t n = m.n_vertices();
  if (n == 0) return 0;
  if (n > static_cast<std::size_t>(kMaxIndex)) throw InvalidInput("too many vertices to weld: " + std::to_string(n));
  std::size_t cap = 16;
  while (cap < 4 * n) cap <<= 1;
  const std::size_t mask = cap - 1;
  std::vector<std::uint64_t> hash(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { hash[i] = position_hash(&m.points[3 * i]); });
  // A slot holds (tag << 32) | (row of the position's first occurrence + 1); 0 is empty.
  std::vector<std::uint64_t> table(cap, 0);
  std::vector<Index> remap(n);
  std::vector<Index> kept;  // the first occurrence of each new vertex
  kept.reserve(n);
  constexpr std::size_t kFarAhead = 16, kNearAhead = 6;
  const double* points = m.points.data();
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kFarAhead < n) __builtin_prefetch(&table[hash[i + kFarAhead] & mask]);
    if (i + kNearAhead < n) {
      const std::uint64_t ahead = table[hash[i + kNearAhead] & mask];
      if (ahead != 0) {
        const std::size_t row = (ahead & 0xffffffffu) - 1;
        __builtin_prefetch(points + 3 * row);
        __builtin_prefetch(&remap[row]);
      }
    }
    const std::uint64_t tag = hash[i] >> 32;
    const double* p = points + 3 * i;
    for (std::size_t slot = hash[i] & mask;; slot = (slot + 1) & mask) {
      const std::uint64_t entry = table[slot];
      if (entry == 0) {
        table[slot] = (tag << 32) | (i + 1);
        remap[i] = static_cast<Index>(kept.size());
        kept.push_back(static_cast<Index>(i));
        break;
      }
      const std::size_t row = (entry & 0xffffffffu) - 1;
      if ((entry >> 32) == tag && same_position(p, points + 3 * row)) {
        remap[i] = remap[row];
        break;
      }
    }
  }
  const std::size_t removed = n - kept.size();
  if (removed == 0) return 0;
  keep_rows(m.points, kept, 3);
  tbb::parallel_for(std::size_t{0}, m.faces.indices.size(),
                    [&](std::size_t c) { m.faces.indices[c] = remap[static_cast<std::size_t>(m.faces.indices[c])]; });
  keep_rows(m.vertex_normals, kept, 3);
  if (m.color_channels > 0) keep_rows(m.vertex_colors, kept, static_cast<std::size_t>(m.color_channels));
  return removed;
}

void validate_mesh_data(const MeshData& m) {
  if (m.points.size() % 3 != 0)
    throw InvalidInput("points has " + std::to_string(m.points.size()) + " values, not a multiple of 3");
  const std::size_t n = m.n_vertices();
  if (n > static_cast<std::size_t>(kMaxIndex)) throw InvalidInput("too many vertices: " + std::to_string(n));
  const auto& off = m.faces.offsets;
  if (off.empty() || off[0] != 0) throw InvalidInput("face offsets must start with 0");
  for (std::size_t f = 0; f + 1 < off.size(); ++f)
    if (off[f + 1] < off[f]) throw InvalidInput("face offsets must not decrease (face " + std::to_string(f) + ")");
  if (static_cast<std::size_t>(off.back()) != m.faces.indices.size())
    throw InvalidInput("the last face offset is " + std::to_string(off.back()) + " but there are " +
                       std::to_string(m.faces.indices.size()) + " face indices");
  validate_faces(FaceListView(m.faces), n);
  validate_points(m.points.data(), n);
  const std::size_t corners = m.faces.indices.size();
  if (!m.vertex_normals.empty() && m.vertex_normals.size() != 3 * n)
    throw InvalidInput("vertex_normals has " + std::to_string(m.vertex_normals.size() / 3) + " rows but there are " +
                       std::to_string(n) + " vertices");
  if (m.color_channels == 0 ? !m.vertex_colors.empty()
                            : (m.color_channels != 3 && m.color_channels != 4) ||
                                  m.vertex_colors.size() != n * static_cast<std::size_t>(m.color_channels))
    throw InvalidInput("vertex_colors must have shape (n_vertices, 3) or (n_vertices, 4)");
  auto check_corners = [&](const std::vector<Index>& corner, std::size_t table, const char* what) {
    if (corner.empty()) return;
    if (corner.size() != corners)
      throw InvalidInput(std::string(what) + " has " + std::to_string(corner.size()) + " entries but the faces have " +
                         std::to_string(corners) + " corners");
    for (std::size_t c = 0; c < corner.size(); ++c)
      if (corner[c] < -1 || (corner[c] >= 0 && static_cast<std::size_t>(corner[c]) >= table))
        throw InvalidInput(std::string(what) + "[" + std::to_string(c) + "] is " + std::to_string(corner[c]) +
                           " but the table has " + std::to_string(table) + " rows (-1 means none)");
  };
  std::size_t n_tex = 0;
  if (m.texcoord_dims == 0) {
    if (!m.texcoords.empty() || !m.corner_texcoords.empty())
      throw InvalidInput("texcoords given without texcoord_dims");
  } else {
    if (m.texcoord_dims < 1 || m.texcoord_dims > 3 || m.texcoords.size() % static_cast<std::size_t>(m.texcoord_dims))
      throw InvalidInput("texcoords must have shape (n, 1), (n, 2) or (n, 3)");
    n_tex = m.texcoords.size() / static_cast<std::size_t>(m.texcoord_dims);
  }
  check_corners(m.corner_texcoords, n_tex, "corner_texcoords");
  if (m.normals.size() % 3 != 0) throw InvalidInput("normals must have shape (n, 3)");
  check_corners(m.corner_normals, m.normals.size() / 3, "corner_normals");
  for (std::size_t t = 0; t < m.tags.size(); ++t)
    if (m.tags[t].find_first_of("\r\n") != std::string::npos)
      throw InvalidInput("tag " + std::to_string(t) + " contains a line break");
}

}  // namespace shapekit
