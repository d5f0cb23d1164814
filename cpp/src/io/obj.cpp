// Wavefront OBJ reader.
#include <cmath>

#include "io/detail.hpp"

namespace shapekit {
namespace io::detail {

namespace {

const char* describe_ignored(std::string_view kw) {
  if (kw == "g") return "group (g)";
  if (kw == "o") return "object (o)";
  if (kw == "s") return "smoothing group (s)";
  if (kw == "usemtl") return "material (usemtl)";
  if (kw == "mtllib") return "material library (mtllib)";
  if (kw == "l") return "polyline (l)";
  if (kw == "p") return "point (p)";
  if (kw == "vp") return "parameter-space vertex (vp)";
  if (kw == "mg") return "merging group (mg)";
  return nullptr;
}

class ObjReader {
 public:
  ObjReader(const std::string& path, const char* data, std::size_t size) : path_(path), data_(data), size_(size) {}

  MeshData run() {
    const char* begin = data_;
    const char* end = data_ + size_;
    if (size_ >= 3 && std::memcmp(begin, "\xEF\xBB\xBF", 3) == 0) begin += 3;  // UTF-8 BOM
    LineReader lines(data_, begin, end, 0, detect_eol(begin, end), '#', true);
    m_.points.reserve(size_ / 64);
    m_.faces.indices.reserve(size_ / 16);
    Line ln;
    while (lines.next(ln)) line(ln);
    finish();
    return std::move(m_);
  }

 private:
  [[noreturn]] void fail(const Line& ln, const char* at, const std::string& what) const {
    throw FormatError(path_, ln.number, ln.offset_of(at), what);
  }

  void line(const Line& ln) {
    Tokens tk(ln);
    std::string_view kw;
    tk.next(kw);
    if (kw == "v") {
      vertex(ln, tk);
    } else if (kw == "f") {
      face(ln, tk, kw);
    } else if (kw == "vt") {
      texcoord(ln, tk);
    } else if (kw == "vn") {
      normal(ln, tk);
    } else if (kw == "t") {
      std::string tag(kw);
      std::string_view t;
      while (tk.next(t)) {
        tag += ' ';
        tag += t;
      }
      m_.tags.push_back(std::move(tag));
    } else {
      for (char c : kw)
        if ((static_cast<unsigned char>(c) < 0x20 && !is_space(c)) || c == 0x7f)
          fail(ln, kw.data(), "not an OBJ file: binary data " + quoted(kw) + " where a statement was expected");
      if (ignored_.size() < 32 || describe_ignored(kw))
        ignore_once(ignored_, kw);
      else
        ++other_ignored_;
    }
  }

  void vertex(const Line& ln, Tokens& tk) {
    double v[6];
    std::string_view toks[6];
    int n = 0;
    std::string_view t;
    while (tk.next(t)) {
      if (n < 6) {
        if (!to_double(t, v[n])) fail(ln, t.data(), "non-numeric token " + quoted(t) + " in a 'v' line");
        toks[n] = t;
      }
      ++n;
    }
    if (n != 3 && n != 4 && n != 6)
      fail(ln, ln.b, "'v' needs 3 (x y z), 4 (x y z w) or 6 (x y z r g b) numbers, got " + std::to_string(n));
    const std::size_t index = m_.n_vertices();
    if (index >= static_cast<std::size_t>(kMaxIndex)) fail(ln, ln.b, "too many vertices (limit 2^31 - 1)");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(v[k]))
        fail(ln, toks[k].data(), "vertex " + std::to_string(index) + " has a non-finite coordinate " + quoted(toks[k]));
    m_.points.insert(m_.points.end(), v, v + 3);
    if (n == 6) {
      for (int k = 3; k < 6; ++k)
        if (!std::isfinite(v[k]))
          fail(ln, toks[k].data(),
               "vertex " + std::to_string(index) + " has a non-finite colour value " + quoted(toks[k]));
      if (n_color_lines_ == 0) colors_.assign(3 * index, 0.0);
      colors_.insert(colors_.end(), v + 3, v + 6);
      ++n_color_lines_;
    } else if (n_color_lines_ > 0) {
      colors_.insert(colors_.end(), 3, 0.0);
    }
  }

  void texcoord(const Line& ln, Tokens& tk) {
    double v[3] = {0, 0, 0};
    int n = 0;
    bool finite = true;
    std::string_view t;
    while (tk.next(t)) {
      if (n < 3) {
        if (!to_double(t, v[n])) fail(ln, t.data(), "non-numeric token " + quoted(t) + " in a 'vt' line");
        finite = finite && std::isfinite(v[n]);
      }
      ++n;
    }
    if (n < 1 || n > 3) fail(ln, ln.b, "'vt' needs 1 to 3 numbers, got " + std::to_string(n));
    if (vt_.size() / 3 >= static_cast<std::size_t>(kMaxIndex)) fail(ln, ln.b, "too many texture coordinates");
    if (!finite) ++n_nonfinite_vt_;
    vt_dims_ = std::max(vt_dims_, n);
    vt_.insert(vt_.end(), v, v + 3);
  }

  void normal(const Line& ln, Tokens& tk) {
    double v[3];
    int n = 0;
    bool finite = true;
    std::string_view t;
    while (tk.next(t)) {
      if (n < 3) {
        if (!to_double(t, v[n])) fail(ln, t.data(), "non-numeric token " + quoted(t) + " in a 'vn' line");
        finite = finite && std::isfinite(v[n]);
      }
      ++n;
    }
    if (n != 3) fail(ln, ln.b, "'vn' needs 3 numbers, got " + std::to_string(n));
    if (m_.normals.size() / 3 >= static_cast<std::size_t>(kMaxIndex)) fail(ln, ln.b, "too many normals");
    if (!finite) ++n_nonfinite_vn_;
    m_.normals.insert(m_.normals.end(), v, v + 3);
  }

  Index resolve(const Line& ln, std::string_view field, std::string_view corner, i64 count, const char* what) const {
    i64 i;
    if (!to_int(field, i))
      fail(ln, field.data(),
           std::string("non-numeric ") + what + " index " + quoted(field) + " in face corner " + quoted(corner));
    if (i > 0) {
      if (i > count)
        fail(ln, field.data(),
             std::string("face refers to ") + what + " " + std::to_string(i) + " but only " + std::to_string(count) +
                 " are defined up to this line");
      return static_cast<Index>(i - 1);
    }
    if (i < 0) {
      if (i < -count)
        fail(ln, field.data(),
             std::string("face refers to relative ") + what + " " + std::to_string(i) + " but only " +
                 std::to_string(count) + " are defined up to this line");
      return static_cast<Index>(count + i);
    }
    fail(ln, field.data(), std::string(what) + " index 0 is invalid (OBJ indices start at 1)");
  }

  void face(const Line& ln, Tokens& tk, std::string_view kw) {
    auto& idx = m_.faces.indices;
    const std::size_t start = idx.size();
    const i64 nv = static_cast<i64>(m_.n_vertices());
    const i64 nt = static_cast<i64>(vt_.size() / 3);
    const i64 nn = static_cast<i64>(m_.normals.size() / 3);
    std::string_view t;
    while (tk.next(t)) {
      const char* p = t.data();
      const char* e = p + t.size();
      auto field = [&]() {
        const char* b = p;
        while (p < e && *p != '/') ++p;
        return std::string_view(b, static_cast<std::size_t>(p - b));
      };
      const std::string_view fv = field();
      std::string_view ft, fn;
      if (p < e) {
        ++p;
        ft = field();
        if (p < e) {
          ++p;
          fn = field();
          if (p < e) fail(ln, t.data(), "bad face corner " + quoted(t) + " (expected v, v/vt, v//vn or v/vt/vn)");
        }
      }
      if (fv.empty()) fail(ln, t.data(), "bad face corner " + quoted(t) + " (no vertex index)");
      idx.push_back(resolve(ln, fv, t, nv, "vertex"));
      corner_t_.push_back(ft.empty() ? -1 : resolve(ln, ft, t, nt, "texture coordinate"));
      corner_n_.push_back(fn.empty() ? -1 : resolve(ln, fn, t, nn, "normal"));
      if (idx.size() >= static_cast<std::size_t>(kMaxIndex))
        fail(ln, t.data(), "too many face corners (limit 2^31 - 1)");
    }
    const std::size_t k = idx.size() - start;
    if (k < 3)
      fail(ln, kw.data(),
           "face " + std::to_string(m_.faces.n_rows()) + " has " + count_of(static_cast<i64>(k), "corner", "corners") +
               " (at least 3 needed)");
    m_.faces.offsets.push_back(static_cast<Index>(idx.size()));
  }

  void finish() {
    const std::size_t n = m_.n_vertices();
    if (n_color_lines_ > 0) {
      if (n_color_lines_ == n) {
        colors_to_uint8(colors_, false, m_.vertex_colors);
        m_.color_channels = 3;
      } else {
        m_.warnings.push_back("ignored the colours of " + std::to_string(n_color_lines_) + " of " +
                              count_of(static_cast<i64>(n), "'v' line", "'v' lines") +
                              " (colours are kept only when every vertex has one)");
      }
    }
    const std::size_t nt = vt_.size() / 3;
    if (nt > 0) {
      m_.texcoord_dims = std::max(2, vt_dims_);
      const auto d = static_cast<std::size_t>(m_.texcoord_dims);
      m_.texcoords.resize(nt * d);
      for (std::size_t i = 0; i < nt; ++i)
        for (std::size_t k = 0; k < d; ++k) m_.texcoords[i * d + k] = vt_[3 * i + k];
      m_.corner_texcoords = std::move(corner_t_);
    }
    if (!m_.normals.empty()) m_.corner_normals = std::move(corner_n_);
    if (n_nonfinite_vt_)
      m_.warnings.push_back(count_of(n_nonfinite_vt_, "'vt' line has", "'vt' lines have") +
                            " NaN or infinite values (kept)");
    if (n_nonfinite_vn_)
      m_.warnings.push_back(count_of(n_nonfinite_vn_, "'vn' line has", "'vn' lines have") +
                            " NaN or infinite values (kept)");
    for (const auto& [kw, count] : ignored_) {
      const char* what = describe_ignored(kw);
      m_.warnings.push_back("ignored " + count_of(count, std::string(what ? what : quoted(kw)) + " line",
                                                  std::string(what ? what : quoted(kw)) + " lines"));
    }
    if (other_ignored_)
      m_.warnings.push_back("ignored " + count_of(other_ignored_, "line", "lines") + " with other unknown statements");
  }

  const std::string& path_;
  const char* data_;
  std::size_t size_;
  MeshData m_;
  std::vector<double> colors_;
  std::size_t n_color_lines_ = 0;
  std::vector<double> vt_;  // 3 per vt line
  int vt_dims_ = 0;
  std::vector<Index> corner_t_, corner_n_;
  i64 n_nonfinite_vt_ = 0, n_nonfinite_vn_ = 0;
  std::vector<std::pair<std::string, i64>> ignored_;
  i64 other_ignored_ = 0;
};

}  // namespace

MeshData read_obj(const std::string& path, const char* data, std::size_t size) {
  return ObjReader(path, data, size).run();
}

}  // namespace io::detail
}  // namespace shapekit
