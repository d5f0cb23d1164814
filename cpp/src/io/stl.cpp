// STL reader (ascii and binary), producing the unwelded triangle soup the file stores.
#include <cmath>

#include "io/detail.hpp"

namespace shapekit {
namespace io::detail {

namespace {

bool starts_with_solid(const char* data, std::size_t size) {
  std::size_t i = 0;
  while (i < size && is_space(data[i])) ++i;
  if (size - i < 5 || !iequals(std::string_view(data + i, 5), "solid")) return false;
  return size - i == 5 || is_space(data[i + 5]);
}

// Bytes no text file holds: NUL and the control characters other than whitespace.
bool looks_binary(const char* data, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) {
    const auto c = static_cast<unsigned char>(data[i]);
    if ((c < 0x20 && !is_space(static_cast<char>(c))) || c == 0x7f) return true;
  }
  return false;
}

MeshData read_binary(const std::string& path, const char* data, std::size_t size) {
  if (size < 84)
    throw FormatError(path, -1, static_cast<i64>(size),
                      "truncated binary STL: the file has " + count_of(static_cast<i64>(size), "byte", "bytes") +
                          ", less than the 84-byte header (80 bytes + facet count)");
  const auto* u = reinterpret_cast<const unsigned char*>(data);
  const bool swap = host_big_endian();
  const std::uint64_t n = load<std::uint32_t>(u + 80, swap);
  const std::uint64_t need = 84 + 50 * n;
  if (need > size)
    throw FormatError(path, -1, 80,
                      "truncated binary STL: the header declares " + count_of(static_cast<i64>(n), "facet", "facets") +
                          ", which need 84 + 50 * " + std::to_string(n) + " = " + std::to_string(need) +
                          " bytes, but the file has " + std::to_string(size) + " bytes (room for " +
                          std::to_string((size - 84) / 50) + " complete facets)");
  if (3 * n > static_cast<std::uint64_t>(kMaxIndex))
    throw FormatError(path, -1, 80,
                      "binary STL with " + std::to_string(n) + " facets exceeds the limit of 2^31 - 1 corners");
  MeshData m;
  if (need < size)
    m.warnings.push_back("ignored " + count_of(static_cast<i64>(size - need), "byte", "bytes") +
                         " after the last facet");
  m.points.resize(9 * n);
  for (std::uint64_t f = 0; f < n; ++f) {
    const unsigned char* rec = u + 84 + 50 * f + 12;  // skip the stored normal
    for (int k = 0; k < 9; ++k) {
      const float x = load<float>(rec + 4 * k, swap);
      if (!std::isfinite(x))
        throw FormatError(path, -1, static_cast<i64>(84 + 50 * f + 12 + 4 * k),
                          "facet " + std::to_string(f) + " vertex " + std::to_string(k / 3) +
                              " has a non-finite coordinate " + format_double(x));
      m.points[9 * f + k] = x;
    }
  }
  m.faces.offsets.resize(n + 1);
  for (std::uint64_t f = 0; f <= n; ++f) m.faces.offsets[f] = static_cast<Index>(3 * f);
  m.faces.indices.resize(3 * n);
  for (std::uint64_t i = 0; i < 3 * n; ++i) m.faces.indices[i] = static_cast<Index>(i);
  return m;
}

MeshData read_ascii(const std::string& path, const char* data, std::size_t size) {
  MeshData m;
  const char* end = data + size;
  LineReader lines(data, data, end, 0, detect_eol(data, end), 0, false);
  auto fail = [&](const Line& ln, const char* at, const std::string& what) {
    throw FormatError(path, ln.number, ln.offset_of(at), what);
  };
  m.points.reserve(size / 30);
  Line ln;
  Line facet_line;
  bool in_facet = false, in_loop = false;
  std::size_t facet_start = 0;  // first point value of the open facet
  while (lines.next(ln)) {
    Tokens tk(ln);
    std::string_view kw, t;
    tk.next(kw);
    if (iequals(kw, "vertex")) {
      if (!in_loop) fail(ln, kw.data(), "'vertex' outside an 'outer loop'");
      double v[3];
      int n = 0;
      while (tk.next(t)) {
        if (n < 3) {
          if (!to_double(t, v[n])) fail(ln, t.data(), "non-numeric token " + quoted(t) + " in a vertex line");
          if (!std::isfinite(v[n]))
            fail(ln, t.data(), "facet " + std::to_string(m.n_faces()) + " has a non-finite coordinate " + quoted(t));
        }
        ++n;
      }
      if (n != 3) fail(ln, ln.b, "'vertex' needs 3 numbers, got " + std::to_string(n));
      if (m.n_vertices() >= static_cast<std::size_t>(kMaxIndex)) fail(ln, ln.b, "too many vertices (limit 2^31 - 1)");
      m.points.insert(m.points.end(), v, v + 3);
    } else if (iequals(kw, "facet")) {
      if (in_facet) fail(ln, kw.data(), "'facet' inside a facet (missing 'endfacet')");
      if (!tk.next(t) || !iequals(t, "normal")) fail(ln, ln.b, "expected 'facet normal nx ny nz'");
      int n = 0;
      while (tk.next(t)) {
        double x;
        if (!to_double(t, x)) fail(ln, t.data(), "non-numeric token " + quoted(t) + " in a facet normal");
        ++n;
      }
      if (n != 3) fail(ln, ln.b, "'facet normal' needs 3 numbers, got " + std::to_string(n));
      in_facet = true;
      facet_line = ln;
      facet_start = m.points.size();
    } else if (iequals(kw, "outer")) {
      if (!in_facet || in_loop) fail(ln, kw.data(), "'outer loop' outside a facet");
      if (!tk.next(t) || !iequals(t, "loop")) fail(ln, ln.b, "expected 'outer loop'");
      in_loop = true;
    } else if (iequals(kw, "endloop")) {
      if (!in_loop) fail(ln, kw.data(), "'endloop' without 'outer loop'");
      in_loop = false;
    } else if (iequals(kw, "endfacet")) {
      if (!in_facet || in_loop)
        fail(ln, kw.data(), in_loop ? "'endfacet' before 'endloop'" : "'endfacet' without 'facet'");
      const std::size_t k = (m.points.size() - facet_start) / 3;
      if (k < 3)
        fail(facet_line, facet_line.b,
             "facet " + std::to_string(m.n_faces()) + " has " + count_of(static_cast<i64>(k), "vertex", "vertices") +
                 " (at least 3 needed)");
      m.faces.offsets.push_back(static_cast<Index>(m.points.size() / 3));
      in_facet = false;
    } else if (iequals(kw, "solid") || iequals(kw, "endsolid")) {
      if (in_facet) fail(ln, kw.data(), quoted(kw) + " inside a facet (missing 'endfacet')");
    } else {
      fail(ln, kw.data(), "unexpected " + quoted(kw) + " in an ascii STL file");
    }
  }
  if (in_facet)
    fail(facet_line, facet_line.b, "the file ends inside facet " + std::to_string(m.n_faces()) + " (no 'endfacet')");
  m.points.resize(3 * (static_cast<std::size_t>(m.faces.offsets.back())));
  m.faces.indices.resize(m.n_vertices());
  for (std::size_t i = 0; i < m.faces.indices.size(); ++i) m.faces.indices[i] = static_cast<Index>(i);
  return m;
}

}  // namespace

// Binary if the size is exactly 84 + 50 * (facet count at byte 80), or if the file does not
// start with "solid", or if its start holds bytes no text file has (binary files whose 80-byte
// header happens to start with "solid" and which are truncated or padded).
MeshData read_stl(const std::string& path, const char* data, std::size_t size) {
  bool binary = !starts_with_solid(data, size);
  if (!binary && size >= 84) {
    const std::uint64_t n = load<std::uint32_t>(reinterpret_cast<const unsigned char*>(data) + 80, host_big_endian());
    binary = 84 + 50 * n == size || looks_binary(data, std::min<std::size_t>(size, 1024));
  }
  return binary ? read_binary(path, data, size) : read_ascii(path, data, size);
}

}  // namespace io::detail
}  // namespace shapekit
