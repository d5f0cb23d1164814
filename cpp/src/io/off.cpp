// OFF reader (ascii OFF, COFF, NOFF, CNOFF). The format is whitespace-separated tokens counted
// by the header: a vertex's coordinates and a face's indices may continue on the following lines;
// what follows them on the line where they end (colours) belongs to that record, and the next
// record starts on a new line.
#include <cmath>

#include "io/detail.hpp"

namespace shapekit {
namespace io::detail {

namespace {

class OffReader {
 public:
  OffReader(const std::string& path, const char* data, std::size_t size) : path_(path), data_(data), size_(size) {}

  MeshData run() {
    const char* begin = data_;
    const char* end = data_ + size_;
    if (size_ >= 3 && std::memcmp(begin, "\xEF\xBB\xBF", 3) == 0) begin += 3;
    LineReader lines(data_, begin, end, 0, detect_eol(begin, end), '#', false);
    Line ln;
    if (!lines.next(ln)) throw FormatError(path_, -1, 0, "not an OFF file: it holds only comments and blank lines");
    header(ln, lines);
    vertices(lines);
    faces(lines);
    i64 trailing = 0;
    while (lines.next(ln)) ++trailing;
    if (n_extra_vertex_values_)
      m_.warnings.push_back("ignored extra values on " +
                            count_of(n_extra_vertex_values_, "vertex line", "vertex lines"));
    if (n_nonfinite_normals_)
      m_.warnings.push_back(count_of(n_nonfinite_normals_, "vertex normal has", "vertex normals have") +
                            " NaN or infinite values (kept)");
    if (n_face_colors_) m_.warnings.push_back("ignored the colours of " + count_of(n_face_colors_, "face", "faces"));
    if (trailing) m_.warnings.push_back("ignored " + count_of(trailing, "line", "lines") + " after the last face");
    return std::move(m_);
  }

 private:
  [[noreturn]] void fail(const Line& ln, const char* at, const std::string& what) const {
    throw FormatError(path_, ln.number, ln.offset_of(at), what);
  }

  void header(Line ln, LineReader& lines) {
    Tokens tk(ln);
    std::string_view kw;
    tk.next(kw);
    if (kw.size() < 3 || !iequals(kw.substr(kw.size() - 3), "OFF"))
      fail(ln, kw.data(), "not an OFF file: it starts with " + quoted(kw) + " instead of OFF, COFF, NOFF or CNOFF");
    for (char c : kw.substr(0, kw.size() - 3)) {
      if ((c == 'C' || c == 'c') && !has_c_)
        has_c_ = true;
      else if ((c == 'N' || c == 'n') && !has_n_)
        has_n_ = true;
      else
        fail(ln, kw.data(), "unsupported OFF variant " + quoted(kw) + " (supported: OFF, COFF, NOFF, CNOFF)");
    }
    std::string_view t;
    std::vector<std::string_view> counts;
    while (tk.next(t)) {
      if (counts.empty() && iequals(t, "BINARY")) fail(ln, t.data(), "binary OFF is not supported");
      counts.push_back(t);
    }
    if (counts.empty()) {
      if (!lines.next(ln)) fail(ln, ln.e, "the OFF header has no vertex and face counts");
      Tokens tc(ln);
      while (tc.next(t)) counts.push_back(t);
    }
    counts_line_ = ln;
    if (counts.size() < 2)
      fail(ln, ln.b,
           "the OFF counts line needs the vertex and face counts, got " + quoted(std::string_view(ln.b, ln.e - ln.b)));
    for (int k = 0; k < 2; ++k) {
      i64 c;
      if (!to_int(counts[k], c))
        fail(ln, counts[k].data(), std::string("bad ") + (k ? "face" : "vertex") + " count " + quoted(counts[k]));
      if (c < 0)
        fail(ln, counts[k].data(), std::string("negative ") + (k ? "face" : "vertex") + " count " + quoted(counts[k]));
      if (c > kMaxIndex)
        fail(ln, counts[k].data(),
             std::string(k ? "face" : "vertex") + " count " + quoted(counts[k]) + " exceeds the limit of 2^31 - 1");
      (k ? nf_ : nv_) = c;
    }
  }

  [[noreturn]] void ran_out(const char* what, const char* plural, i64 declared, i64 found) const {
    throw FormatError(path_, counts_line_.number, counts_line_.offset,
                      "the header declares " + count_of(declared, what, plural) + " but the file holds only " +
                          std::to_string(found));
  }

  void vertices(LineReader& lines) {
    const std::size_t cap = size_ / 6 + 1;
    m_.points.reserve(3 * std::min<std::size_t>(static_cast<std::size_t>(nv_), cap));
    const int ncols = has_n_ ? 6 : 3;
    if (has_n_) m_.vertex_normals.reserve(m_.points.capacity());
    std::vector<double> colors;
    std::vector<char> has_alpha;
    Line ln;
    for (i64 i = 0; i < nv_; ++i) {
      if (!lines.next(ln)) ran_out("vertex", "vertices", nv_, i);
      const Line first = ln;
      Tokens tk(ln);
      double v[10];
      int n = 0;
      std::string_view t;
      // Values are checked as they are read, while their line is at hand.
      auto take = [&](std::string_view tok) {
        double x;
        if (!to_double(tok, x))
          fail(ln, tok.data(), "non-numeric token " + quoted(tok) + " in vertex " + std::to_string(i));
        if (n < 3 && !std::isfinite(x))
          fail(ln, tok.data(), "vertex " + std::to_string(i) + " has a non-finite coordinate " + quoted(tok));
        if (has_c_ && n >= ncols && !std::isfinite(x))
          fail(ln, tok.data(), "vertex " + std::to_string(i) + " has a non-finite colour value " + quoted(tok));
        if (n < 10) v[n] = x;
        ++n;
      };
      while (tk.next(t)) take(t);
      while (n < ncols) {  // the coordinates continue on the next line
        if (!lines.next(ln))
          fail(first, first.b,
               "vertex " + std::to_string(i) + " needs at least " + std::to_string(ncols) + " numbers (" +
                   (has_n_ ? "x y z nx ny nz" : "x y z") + "), got " + std::to_string(n));
        tk = Tokens(ln);
        while (tk.next(t)) take(t);
      }
      m_.points.insert(m_.points.end(), v, v + 3);
      if (has_n_) {
        if (!std::isfinite(v[3]) || !std::isfinite(v[4]) || !std::isfinite(v[5])) ++n_nonfinite_normals_;
        m_.vertex_normals.insert(m_.vertex_normals.end(), v + 3, v + 6);
      }
      const int extra = n - ncols;
      if (has_c_) {
        if (extra != 3 && extra != 4)
          fail(ln, ln.b,
               "vertex " + std::to_string(i) + " needs 3 or 4 colour values (r g b [a]) after its " +
                   std::to_string(ncols) + " coordinates, got " + std::to_string(extra));
        colors.insert(colors.end(), v + ncols, v + ncols + 3);
        colors.push_back(extra == 4 ? v[ncols + 3] : 0.0);
        has_alpha.push_back(extra == 4);
      } else if (extra > 0) {
        ++n_extra_vertex_values_;
      }
    }
    if (has_c_ && nv_ > 0) {
      const bool any_alpha = std::find(has_alpha.begin(), has_alpha.end(), 1) != has_alpha.end();
      std::vector<double> values;
      values.reserve(colors.size());
      for (std::size_t i = 0; i < has_alpha.size(); ++i) {
        values.insert(values.end(), &colors[4 * i], &colors[4 * i] + 3);
        if (has_alpha[i]) values.push_back(colors[4 * i + 3]);
      }
      std::vector<std::uint8_t> bytes;
      colors_to_uint8(values, false, bytes);
      m_.color_channels = any_alpha ? 4 : 3;
      if (!any_alpha) {
        m_.vertex_colors = std::move(bytes);
      } else {
        m_.vertex_colors.resize(4 * has_alpha.size());
        std::size_t j = 0;
        for (std::size_t i = 0; i < has_alpha.size(); ++i) {
          for (int k = 0; k < 3; ++k) m_.vertex_colors[4 * i + k] = bytes[j++];
          m_.vertex_colors[4 * i + 3] = has_alpha[i] ? bytes[j++] : 255;
        }
      }
    }
  }

  // A face record is its corner count k and k vertex indices, read as tokens: a long polygon
  // may continue on the following lines. Whatever follows on the line where the indices end is
  // the face's colour (ignored); the next face starts on a new line.
  void faces(LineReader& lines) {
    auto& idx = m_.faces.indices;
    m_.faces.offsets.reserve(std::min<std::size_t>(static_cast<std::size_t>(nf_), size_ / 8 + 1) + 1);
    idx.reserve(3 * (m_.faces.offsets.capacity() - 1));
    Line ln;
    for (i64 f = 0; f < nf_; ++f) {
      if (!lines.next(ln)) ran_out("face", "faces", nf_, f);
      const Line first = ln;
      Tokens tk(ln);
      std::string_view t;
      tk.next(t);
      const char* count_at = t.data();
      i64 k;
      if (!to_int(t, k))
        fail(ln, t.data(), "bad corner count " + quoted(t) + " at the start of face " + std::to_string(f));
      if (k < 3)
        fail(ln, t.data(),
             "face " + std::to_string(f) + " has " + count_of(k, "corner", "corners") + " (at least 3 needed)");
      for (i64 c = 0; c < k; ++c) {
        while (!tk.next(t)) {
          if (!lines.next(ln))
            fail(first, count_at,
                 "face " + std::to_string(f) + " declares " + std::to_string(k) + " corners but lists only " +
                     count_of(c, "vertex index", "vertex indices") + " before the end of the file");
          tk = Tokens(ln);
        }
        i64 v;
        if (!to_int(t, v))
          fail(ln, t.data(), "non-integer vertex index " + quoted(t) + " in face " + std::to_string(f));
        if (v < 0 || v >= nv_)
          fail(ln, t.data(),
               "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) + " but there are only " +
                   std::to_string(nv_) + " vertices");
        if (idx.size() >= static_cast<std::size_t>(kMaxIndex))
          fail(ln, t.data(), "too many face corners (limit 2^31 - 1)");
        idx.push_back(static_cast<Index>(v));
      }
      if (!tk.empty()) ++n_face_colors_;
      m_.faces.offsets.push_back(static_cast<Index>(idx.size()));
    }
  }

  const std::string& path_;
  const char* data_;
  std::size_t size_;
  MeshData m_;
  bool has_c_ = false, has_n_ = false;
  i64 nv_ = 0, nf_ = 0;
  Line counts_line_;
  i64 n_extra_vertex_values_ = 0, n_nonfinite_normals_ = 0, n_face_colors_ = 0;
};

}  // namespace

MeshData read_off(const std::string& path, const char* data, std::size_t size) {
  return OffReader(path, data, size).run();
}

}  // namespace io::detail
}  // namespace shapekit
