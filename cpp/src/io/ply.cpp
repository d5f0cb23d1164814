// PLY reader: ascii, binary_little_endian and binary_big_endian.
#include <cmath>

#include "io/detail.hpp"

namespace shapekit {
namespace io::detail {

namespace {

enum class PT : std::uint8_t { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };

bool parse_type(std::string_view s, PT& t) {
  static const std::pair<const char*, PT> names[] = {
      {"char", PT::I8},     {"int8", PT::I8},    {"uchar", PT::U8},   {"uint8", PT::U8},    {"short", PT::I16},
      {"int16", PT::I16},   {"ushort", PT::U16}, {"uint16", PT::U16}, {"int", PT::I32},     {"int32", PT::I32},
      {"uint", PT::U32},    {"uint32", PT::U32}, {"float", PT::F32},  {"float32", PT::F32}, {"double", PT::F64},
      {"float64", PT::F64}, {"int64", PT::I64},  {"uint64", PT::U64}, {"long", PT::I64},    {"ulong", PT::U64}};
  for (const auto& [name, type] : names)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

std::size_t type_size(PT t) {
  switch (t) {
    case PT::I8:
    case PT::U8: return 1;
    case PT::I16:
    case PT::U16: return 2;
    case PT::I32:
    case PT::U32:
    case PT::F32: return 4;
    default: return 8;
  }
}

bool is_float(PT t) { return t == PT::F32 || t == PT::F64; }

double load_double(const unsigned char* p, PT t, bool swap) {
  switch (t) {
    case PT::I8: return load<std::int8_t>(p, swap);
    case PT::U8: return load<std::uint8_t>(p, swap);
    case PT::I16: return load<std::int16_t>(p, swap);
    case PT::U16: return load<std::uint16_t>(p, swap);
    case PT::I32: return load<std::int32_t>(p, swap);
    case PT::U32: return load<std::uint32_t>(p, swap);
    case PT::I64: return static_cast<double>(load<std::int64_t>(p, swap));
    case PT::U64: return static_cast<double>(load<std::uint64_t>(p, swap));
    case PT::F32: return load<float>(p, swap);
    case PT::F64: return load<double>(p, swap);
  }
  return 0;
}

// Integer value of a list count or index; false if it is not an integer in int64's range.
bool load_int(const unsigned char* p, PT t, bool swap, i64& out) {
  switch (t) {
    case PT::I8: out = load<std::int8_t>(p, swap); return true;
    case PT::U8: out = load<std::uint8_t>(p, swap); return true;
    case PT::I16: out = load<std::int16_t>(p, swap); return true;
    case PT::U16: out = load<std::uint16_t>(p, swap); return true;
    case PT::I32: out = load<std::int32_t>(p, swap); return true;
    case PT::U32: out = load<std::uint32_t>(p, swap); return true;
    case PT::I64: out = load<std::int64_t>(p, swap); return true;
    case PT::U64: {
      const std::uint64_t u = load<std::uint64_t>(p, swap);
      if (u > static_cast<std::uint64_t>(std::numeric_limits<i64>::max())) return false;
      out = static_cast<i64>(u);
      return true;
    }
    case PT::F32:
    case PT::F64: {
      const double d = load_double(p, t, swap);
      if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e18) return false;
      out = static_cast<i64>(d);
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  bool list = false;
  PT count_type = PT::U8;
  PT type = PT::F32;
  int role = -1;  // vertex: 0-2 xyz, 3-5 normal, 6-9 rgba; face: 0 = the vertex index list
};

struct Element {
  std::string name;
  i64 count = 0;
  std::vector<Property> props;
  i64 line = 0, offset = 0;  // of its header line
  int kind = 0;              // 1 vertex, 2 face, 0 other
  std::size_t fixed = 0;     // row size if every property is scalar
  std::size_t min_row = 0;   // scalar sizes + list count sizes
  bool all_scalar = true;
};

enum class Format { Ascii, Little, Big };

class PlyReader {
 public:
  PlyReader(const std::string& path, const char* data, std::size_t size) : path_(path), data_(data), size_(size) {}

  MeshData run() {
    header();
    roles();
    if (format_ == Format::Ascii)
      ascii();
    else
      binary();
    finish();
    return std::move(m_);
  }

 private:
  [[noreturn]] void fail_at(i64 line, i64 offset, const std::string& what) const {
    throw FormatError(path_, line, offset, what);
  }

  // ---------------------------------------------------------------- header
  void header() {
    const char* end = data_ + size_;
    const char* p = data_;
    i64 lineno = 0;
    bool have_format = false;
    for (;;) {
      if (p >= end) fail_at(lineno, static_cast<i64>(size_), "the PLY header has no 'end_header' line");
      const auto* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      const char* le = nl ? nl : end;
      ++lineno;
      Line ln{p, le, lineno, p - data_, false};
      while (ln.e > ln.b && is_space(ln.e[-1])) --ln.e;
      const char* next = nl ? nl + 1 : end;
      Tokens tk(ln);
      std::string_view kw;
      if (lineno == 1) {
        if (!tk.next(kw) || kw != "ply" || !tk.empty())
          fail_at(1, 0,
                  "not a PLY file: the first line is " +
                      quoted(std::string_view(ln.b, static_cast<std::size_t>(ln.e - ln.b))) + ", not 'ply'");
        p = next;
        continue;
      }
      if (!tk.next(kw)) {
        p = next;
        continue;
      }
      auto fail = [&](const char* at, const std::string& what) { fail_at(lineno, ln.offset_of(at), what); };
      std::string_view a, b, c, d;
      if (kw == "comment" || kw == "obj_info") {
      } else if (kw == "format") {
        if (!tk.next(a)) fail(ln.e, "the format line needs ascii, binary_little_endian or binary_big_endian");
        if (a == "ascii")
          format_ = Format::Ascii;
        else if (a == "binary_little_endian")
          format_ = Format::Little;
        else if (a == "binary_big_endian")
          format_ = Format::Big;
        else
          fail(a.data(),
               "unknown PLY format " + quoted(a) + " (expected ascii, binary_little_endian or binary_big_endian)");
        if (tk.next(b) && b != "1.0") warn_once("PLY version " + quoted(b) + " is not 1.0; read as 1.0");
        have_format = true;
      } else if (kw == "element") {
        if (!tk.next(a) || !tk.next(b) || !tk.empty()) fail(ln.b, "expected 'element <name> <count>'");
        Element e;
        e.name = std::string(a);
        if (!to_int(b, e.count)) fail(b.data(), "bad element count " + quoted(b) + " for element " + quoted(a));
        if (e.count < 0) fail(b.data(), "negative element count " + quoted(b) + " for element " + quoted(a));
        e.line = lineno;
        e.offset = ln.offset;
        elements_.push_back(std::move(e));
      } else if (kw == "property") {
        if (elements_.empty()) fail(kw.data(), "'property' before any 'element'");
        Property prop;
        if (!tk.next(a)) fail(ln.e, "expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
        if (a == "list") {
          if (!tk.next(b) || !tk.next(c) || !tk.next(d) || !tk.empty())
            fail(ln.b, "expected 'property list <count type> <item type> <name>'");
          if (!parse_type(b, prop.count_type)) fail(b.data(), "unknown PLY property type " + quoted(b));
          if (is_float(prop.count_type)) fail(b.data(), "a list count must have an integer type, not " + quoted(b));
          if (!parse_type(c, prop.type)) fail(c.data(), "unknown PLY property type " + quoted(c));
          prop.list = true;
          prop.name = std::string(d);
        } else {
          if (!tk.next(b) || !tk.empty()) fail(ln.b, "expected 'property <type> <name>'");
          if (!parse_type(a, prop.type)) fail(a.data(), "unknown PLY property type " + quoted(a));
          prop.name = std::string(b);
        }
        elements_.back().props.push_back(std::move(prop));
      } else if (kw == "end_header") {
        header_lines_ = lineno;
        data_start_ = static_cast<std::size_t>(next - data_);
        break;
      } else {
        fail(kw.data(), "unexpected PLY header line starting with " + quoted(kw));
      }
      p = next;
    }
    if (!have_format) fail_at(-1, -1, "the PLY header has no 'format' line");
  }

  void warn_once(std::string w) { m_.warnings.push_back(std::move(w)); }

  // Which element is the vertex and face element, and what each property means.
  void roles() {
    static const char* vnames[] = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "alpha"};
    for (std::size_t i = 0; i < elements_.size(); ++i) {
      Element& e = elements_[i];
      for (const Property& p : e.props) {
        e.min_row += p.list ? type_size(p.count_type) : type_size(p.type);
        if (p.list) e.all_scalar = false;
      }
      e.fixed = e.all_scalar ? e.min_row : 0;
      if (e.name == "vertex" && !vertex_) {
        e.kind = 1;
        vertex_ = &e;
      } else if (e.name == "face" && !face_) {
        e.kind = 2;
        face_ = &e;
      } else if (e.count > 0) {
        warn_once("ignored PLY element " + quoted(e.name) + " (" + count_of(e.count, "row", "rows") + ")");
      }
    }
    if (!vertex_) {
      fail_at(-1, -1, "the PLY file has no 'vertex' element");
    }
    Element& v = *vertex_;
    if (v.count > kMaxIndex)
      fail_at(v.line, v.offset, "element 'vertex' declares " + std::to_string(v.count) + " rows, more than 2^31 - 1");
    nv_ = v.count;
    for (Property& p : v.props)
      for (int r = 0; r < 10; ++r)
        if (p.name == vnames[r]) {
          bool taken = false;
          for (const Property& q : v.props) taken = taken || (&q != &p && q.role == r);
          if (!taken) p.role = r;
        }
    for (int r = 0; r < 3; ++r) {
      const Property* found = nullptr;
      for (const Property& p : v.props)
        if (p.role == r) found = &p;
      if (!found) fail_at(v.line, v.offset, std::string("the PLY vertex element has no '") + vnames[r] + "' property");
      if (found->list) fail_at(v.line, v.offset, std::string("the PLY vertex property '") + vnames[r] + "' is a list");
    }
    auto has = [&](int r) {
      for (const Property& p : v.props)
        if (p.role == r && !p.list) return true;
      return false;
    };
    has_normals_ = has(3) && has(4) && has(5);
    has_colors_ = has(6) && has(7) && has(8);
    channels_ = has_colors_ ? (has(9) ? 4 : 3) : 0;
    std::string skipped;
    for (Property& p : v.props) {
      if (p.list || (p.role >= 3 && p.role <= 5 && !has_normals_) || (p.role >= 6 && !has_colors_)) p.role = -1;
      if (p.role < 0) skipped += (skipped.empty() ? "" : ", ") + quoted(p.name);
      if (p.role >= 6 && is_float(p.type)) colors_integer_ = false;
    }
    if (!skipped.empty() && v.count > 0) warn_once("ignored PLY vertex properties " + skipped);
    if (face_) {
      Element& f = *face_;
      if (f.count > kMaxIndex)
        fail_at(f.line, f.offset, "element 'face' declares " + std::to_string(f.count) + " rows, more than 2^31 - 1");
      for (Property& p : f.props)
        if ((p.name == "vertex_indices" || p.name == "vertex_index") && p.list) {
          p.role = 0;
          break;
        }
      bool have = false;
      skipped.clear();
      for (const Property& p : f.props) {
        have = have || p.role == 0;
        if (p.role != 0) skipped += (skipped.empty() ? "" : ", ") + quoted(p.name);
      }
      if (!have && f.count > 0)
        fail_at(f.line, f.offset, "the PLY face element has no 'vertex_indices' (or 'vertex_index') list property");
      if (!skipped.empty() && f.count > 0) warn_once("ignored PLY face properties " + skipped);
    }
  }

  void store_vertex(i64 row, int role, double value, i64 line, i64 offset, std::string_view token = {}) {
    const auto r = static_cast<std::size_t>(row);
    if (role < 3) {
      if (!std::isfinite(value))
        fail_at(line, offset,
                "vertex " + std::to_string(row) + " has a non-finite coordinate " +
                    (token.empty() ? format_double(value) : quoted(token)));
      m_.points[3 * r + static_cast<std::size_t>(role)] = value;
    } else if (role < 6) {
      if (!std::isfinite(value)) ++n_nonfinite_normals_;
      m_.vertex_normals[3 * r + static_cast<std::size_t>(role - 3)] = value;
    } else {
      if (!std::isfinite(value))
        fail_at(line, offset,
                "vertex " + std::to_string(row) + " has a non-finite colour value " +
                    (token.empty() ? format_double(value) : quoted(token)));
      colors_[static_cast<std::size_t>(channels_) * r + static_cast<std::size_t>(role - 6)] = value;
    }
  }

  // Room for `rows` vertices. Binary files call it once the file is known to hold them; ascii
  // files grow row by row, so that a header's count never allocates more than the data.
  void allocate(std::size_t rows) {
    m_.points.resize(3 * rows, 0.0);
    if (has_normals_) m_.vertex_normals.resize(3 * rows, 0.0);
    if (has_colors_) colors_.resize(static_cast<std::size_t>(channels_) * rows, 0.0);
  }

  void face_corner(i64 face, i64 v, i64 line, i64 offset) {
    if (v < 0 || v >= nv_)
      fail_at(line, offset,
              "face " + std::to_string(face) + " refers to vertex " + std::to_string(v) + " but there are only " +
                  std::to_string(nv_) + " vertices");
    m_.faces.indices.push_back(static_cast<Index>(v));
  }

  void face_size(i64 face, i64 k, i64 line, i64 offset) {
    if (k < 3)
      fail_at(line, offset,
              "face " + std::to_string(face) + " has " + count_of(k, "corner", "corners") + " (at least 3 needed)");
    if (static_cast<i64>(m_.faces.indices.size()) + k > kMaxIndex)
      fail_at(line, offset, "too many face corners (limit 2^31 - 1)");
  }

  [[noreturn]] void truncated_row(const Element& e, i64 row, std::size_t need, std::size_t pos) const {
    fail_at(-1, static_cast<i64>(pos),
            "truncated binary PLY: element " + quoted(e.name) + " row " + std::to_string(row) + " of " +
                std::to_string(e.count) + " needs " + std::to_string(need) + " more bytes at byte " +
                std::to_string(pos) + " but the file ends at byte " + std::to_string(size_));
  }

  [[noreturn]] void bad_length(const Element& e, i64 row, i64 k, bool in_range, std::size_t at) const {
    fail_at(-1, static_cast<i64>(at),
            "element " + quoted(e.name) + " row " + std::to_string(row) + ": bad list length " +
                (in_range ? std::to_string(k) : std::string("(beyond int64)")));
  }

  [[noreturn]] void list_overrun(const Element& e, i64 row, i64 k, std::size_t item, std::size_t pos,
                                 std::size_t at) const {
    fail_at(-1, static_cast<i64>(at),
            "truncated binary PLY: element " + quoted(e.name) + " row " + std::to_string(row) + " lists " +
                std::to_string(k) + " values of " + std::to_string(item) + " bytes from byte " + std::to_string(pos) +
                " but the file ends at byte " + std::to_string(size_));
  }

  // The common face layouts (a single list of 32-bit indices), without per-value dispatch.
  template <class C, class I>
  void faces_fast(const Element& e, const unsigned char* base, std::size_t& pos, bool swap) {
    auto& idx = m_.faces.indices;
    auto& off = m_.faces.offsets;
    for (i64 row = 0; row < e.count; ++row) {
      if (size_ - pos < sizeof(C)) truncated_row(e, row, sizeof(C), pos);
      const std::size_t at = pos;
      const auto k = static_cast<i64>(load<C>(base + pos, swap));
      pos += sizeof(C);
      if (k < 0) bad_length(e, row, k, true, at);
      if (static_cast<std::uint64_t>(k) > (size_ - pos) / sizeof(I)) list_overrun(e, row, k, sizeof(I), pos, at);
      face_size(row, k, -1, static_cast<i64>(at));
      for (i64 c = 0; c < k; ++c, pos += sizeof(I)) {
        const auto v = static_cast<i64>(load<I>(base + pos, swap));
        if (v < 0 || v >= nv_) face_corner(row, v, -1, static_cast<i64>(pos));
        idx.push_back(static_cast<Index>(v));
      }
      off.push_back(static_cast<Index>(idx.size()));
    }
  }

  bool try_faces_fast(const Element& e, const unsigned char* base, std::size_t& pos, bool swap) {
    if (e.props.size() != 1 || e.props[0].role != 0) return false;
    const PT c = e.props[0].count_type, i = e.props[0].type;
    if (i != PT::I32 && i != PT::U32) return false;
    const bool u = i == PT::U32;
    switch (c) {
      case PT::U8:
        u ? faces_fast<std::uint8_t, std::uint32_t>(e, base, pos, swap)
          : faces_fast<std::uint8_t, std::int32_t>(e, base, pos, swap);
        return true;
      case PT::I8:
        u ? faces_fast<std::int8_t, std::uint32_t>(e, base, pos, swap)
          : faces_fast<std::int8_t, std::int32_t>(e, base, pos, swap);
        return true;
      case PT::U16:
        u ? faces_fast<std::uint16_t, std::uint32_t>(e, base, pos, swap)
          : faces_fast<std::uint16_t, std::int32_t>(e, base, pos, swap);
        return true;
      case PT::I32:
        u ? faces_fast<std::int32_t, std::uint32_t>(e, base, pos, swap)
          : faces_fast<std::int32_t, std::int32_t>(e, base, pos, swap);
        return true;
      case PT::U32:
        u ? faces_fast<std::uint32_t, std::uint32_t>(e, base, pos, swap)
          : faces_fast<std::uint32_t, std::int32_t>(e, base, pos, swap);
        return true;
      default: return false;
    }
  }

  // Vertex rows of fixed size: only the properties in use are read.
  void vertices_fixed(const Element& e, const unsigned char* base, std::size_t& pos, bool swap) {
    struct Use {
      std::size_t offset;
      PT type;
      int role;
    };
    std::vector<Use> use;
    std::size_t o = 0;
    for (const Property& p : e.props) {
      if (p.role >= 0) use.push_back({o, p.type, p.role});
      o += type_size(p.type);
    }
    for (i64 row = 0; row < e.count; ++row, pos += e.fixed)
      for (const Use& u : use)
        store_vertex(row, u.role, load_double(base + pos + u.offset, u.type, swap), -1,
                     static_cast<i64>(pos + u.offset));
  }

  // ---------------------------------------------------------------- binary
  void binary() {
    const bool swap = (format_ == Format::Big) != host_big_endian();
    const auto* base = reinterpret_cast<const unsigned char*>(data_);
    std::size_t pos = data_start_;
    auto truncated = [&](const Element& e, i64 row, std::size_t need) { truncated_row(e, row, need, pos); };
    for (Element& e : elements_) {
      if (e.count == 0 || e.min_row == 0) continue;
      const std::size_t remain = size_ - pos;
      if (static_cast<std::uint64_t>(e.count) > remain / e.min_row) {
        std::uint64_t total;
        const bool overflow = __builtin_mul_overflow(static_cast<std::uint64_t>(e.count), e.min_row, &total);
        const std::string bytes = overflow ? std::string("more than 2^64") : std::to_string(total);
        if (e.all_scalar)
          fail_at(e.line, static_cast<i64>(pos),
                  "truncated binary PLY: element " + quoted(e.name) + " declares " + std::to_string(e.count) +
                      " rows of " + std::to_string(e.min_row) + " bytes (" + bytes + " bytes from byte " +
                      std::to_string(pos) + "), but the file has " + std::to_string(size_) + " bytes, room for " +
                      std::to_string(remain / e.min_row) + " rows");
        fail_at(e.line, static_cast<i64>(pos),
                "truncated binary PLY: element " + quoted(e.name) + " declares " + std::to_string(e.count) +
                    " rows of at least " + std::to_string(e.min_row) + " bytes (" + bytes + " bytes from byte " +
                    std::to_string(pos) + "), but the file has " + std::to_string(size_) + " bytes");
      }
      if (e.kind == 1) {
        allocate(static_cast<std::size_t>(e.count));
        if (e.all_scalar) {
          vertices_fixed(e, base, pos, swap);
          continue;
        }
      }
      if (e.kind == 0) {
        if (e.all_scalar) {
          pos += static_cast<std::size_t>(e.count) * e.fixed;
          continue;
        }
      }
      if (e.kind == 2) {
        m_.faces.offsets.reserve(static_cast<std::size_t>(e.count) + 1);
        std::size_t list_item = 4;
        for (const Property& p : e.props)
          if (p.role == 0) list_item = type_size(p.type);
        m_.faces.indices.reserve(std::min(3 * static_cast<std::size_t>(e.count), (size_ - pos) / list_item));
        if (try_faces_fast(e, base, pos, swap)) continue;
      }
      for (i64 row = 0; row < e.count; ++row) {
        for (const Property& p : e.props) {
          if (!p.list) {
            const std::size_t s = type_size(p.type);
            if (size_ - pos < s) truncated(e, row, s);
            if (e.kind == 1 && p.role >= 0)
              store_vertex(row, p.role, load_double(base + pos, p.type, swap), -1, static_cast<i64>(pos));
            pos += s;
            continue;
          }
          const std::size_t cs = type_size(p.count_type);
          if (size_ - pos < cs) truncated(e, row, cs);
          i64 k;
          const std::size_t at = pos;
          const bool in_range = load_int(base + pos, p.count_type, swap, k);
          if (!in_range || k < 0) bad_length(e, row, k, in_range, at);
          pos += cs;
          const std::size_t is = type_size(p.type);
          if (static_cast<std::uint64_t>(k) > (size_ - pos) / is) list_overrun(e, row, k, is, pos, at);
          if (e.kind == 2 && p.role == 0) {
            face_size(row, k, -1, static_cast<i64>(at));
            for (i64 c = 0; c < k; ++c) {
              i64 v;
              if (!load_int(base + pos, p.type, swap, v))
                fail_at(-1, static_cast<i64>(pos),
                        "face " + std::to_string(row) + " has a non-integer vertex index " +
                            format_double(load_double(base + pos, p.type, swap)));
              face_corner(row, v, -1, static_cast<i64>(pos));
              pos += is;
            }
            m_.faces.offsets.push_back(static_cast<Index>(m_.faces.indices.size()));
          } else {
            pos += static_cast<std::size_t>(k) * is;
          }
        }
      }
    }
    if (pos < size_)
      warn_once("ignored " + count_of(static_cast<i64>(size_ - pos), "byte", "bytes") + " after the last PLY element");
  }

  // ---------------------------------------------------------------- ascii
  void ascii() {
    const char* end = data_ + size_;
    const char* begin = data_ + data_start_;
    LineReader lines(data_, begin, end, header_lines_, detect_eol(data_, end), 0, false);
    i64 extra_rows = 0;
    Line ln;
    const std::size_t cap = static_cast<std::size_t>(end - begin) / 6 + 1;
    for (Element& e : elements_) {
      if (e.count == 0 || e.props.empty()) continue;
      const std::size_t expect = std::min<std::size_t>(static_cast<std::size_t>(e.count), cap);
      if (e.kind == 1) {
        m_.points.reserve(3 * expect);
        if (has_normals_) m_.vertex_normals.reserve(3 * expect);
        if (has_colors_) colors_.reserve(static_cast<std::size_t>(channels_) * expect);
      }
      if (e.kind == 2) m_.faces.offsets.reserve(expect + 1);
      for (i64 row = 0; row < e.count; ++row) {
        if (e.kind == 1) allocate(static_cast<std::size_t>(row) + 1);
        if (!lines.next(ln))
          fail_at(e.line, e.offset,
                  "element " + quoted(e.name) + " declares " + count_of(e.count, "row", "rows") +
                      " but the file ends after " + std::to_string(row));
        Tokens tk(ln);
        std::string_view t;
        auto need = [&](const std::string& what) {
          if (!tk.next(t))
            fail_at(ln.number, ln.offset_of(ln.e),
                    "row " + std::to_string(row) + " of element " + quoted(e.name) + " ends before " + what);
        };
        for (const Property& p : e.props) {
          if (!p.list) {
            need("property " + quoted(p.name));
            if (e.kind != 1 || p.role < 0) continue;
            double x;
            if (is_float(p.type)) {
              if (!to_double(t, x))
                fail_at(ln.number, ln.offset_of(t.data()),
                        "non-numeric token " + quoted(t) + " for property " + quoted(p.name));
              if (p.type == PT::F32 && std::isfinite(x)) x = static_cast<double>(static_cast<float>(x));
            } else {
              i64 iv;
              if (!to_integral(t, iv))
                fail_at(ln.number, ln.offset_of(t.data()),
                        "non-integer token " + quoted(t) + " for integer property " + quoted(p.name));
              x = static_cast<double>(iv);
            }
            store_vertex(row, p.role, x, ln.number, ln.offset_of(t.data()), t);
            continue;
          }
          need("the length of list " + quoted(p.name));
          i64 k;
          const char* at = t.data();
          if (!to_integral(t, k) || k < 0)
            fail_at(ln.number, ln.offset_of(at), "bad list length " + quoted(t) + " for list " + quoted(p.name));
          const bool indices = e.kind == 2 && p.role == 0;
          if (indices) face_size(row, k, ln.number, ln.offset_of(at));
          for (i64 c = 0; c < k; ++c) {
            if (!tk.next(t))
              fail_at(ln.number, ln.offset_of(ln.e),
                      "row " + std::to_string(row) + " of element " + quoted(e.name) + ": list " + quoted(p.name) +
                          " declares " + std::to_string(k) + " values but the line has only " + std::to_string(c));
            if (!indices) continue;
            i64 v;
            if (!to_integral(t, v))
              fail_at(ln.number, ln.offset_of(t.data()),
                      "non-integer vertex index " + quoted(t) + " in face " + std::to_string(row));
            face_corner(row, v, ln.number, ln.offset_of(t.data()));
          }
          if (indices) m_.faces.offsets.push_back(static_cast<Index>(m_.faces.indices.size()));
        }
        if (!tk.empty()) ++extra_rows;
      }
    }
    if (extra_rows)
      warn_once("ignored extra values at the end of " + count_of(extra_rows, "PLY data line", "PLY data lines"));
    i64 trailing = 0;
    while (lines.next(ln)) ++trailing;
    if (trailing) warn_once("ignored " + count_of(trailing, "line", "lines") + " after the last PLY element");
  }

  void finish() {
    if (has_colors_) {
      colors_to_uint8(colors_, colors_integer_, m_.vertex_colors);
      m_.color_channels = channels_;
    }
    if (n_nonfinite_normals_)
      warn_once(count_of(n_nonfinite_normals_, "vertex normal value is", "vertex normal values are") +
                " NaN or infinite (kept)");
  }

  const std::string& path_;
  const char* data_;
  std::size_t size_;
  MeshData m_;
  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
  i64 header_lines_ = 0;
  std::size_t data_start_ = 0;
  Element* vertex_ = nullptr;
  Element* face_ = nullptr;
  i64 nv_ = 0;
  bool has_normals_ = false, has_colors_ = false, colors_integer_ = true;
  int channels_ = 0;
  std::vector<double> colors_;
  i64 n_nonfinite_normals_ = 0;
};

}  // namespace

MeshData read_ply(const std::string& path, const char* data, std::size_t size) {
  return PlyReader(path, data, size).run();
}

}  // namespace io::detail
}  // namespace shapekit
