// Mesh writers: OBJ, OFF, STL (ascii, binary), PLY (ascii, binary little endian).
#include <cmath>

#include "io/detail.hpp"

namespace shapekit {

using namespace io::detail;

namespace {

void put(std::string& s, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

void put_float(std::string& s, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

void put(std::string& s, i64 v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

void put_row(std::string& s, const double* v, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) {
    s += ' ';
    put(s, v[k]);
  }
}

bool all_floats(const std::vector<double>& v) {
  for (double x : v) {
    const auto f = static_cast<float>(x);
    if (!(static_cast<double>(f) == x) && !std::isnan(x)) return false;
  }
  return true;
}

// ---------------------------------------------------------------- OBJ
std::string write_obj(const MeshData& m) {
  std::string s;
  const std::size_t n = m.n_vertices();
  s.reserve(n * 64 + m.n_corners() * 12 + m.texcoords.size() * 20 + m.normals.size() * 22 + 64);
  s += "# written by shapekit\n";
  const bool colors = m.color_channels > 0;
  const auto ch = static_cast<std::size_t>(m.color_channels);
  for (std::size_t i = 0; i < n; ++i) {
    s += 'v';
    put_row(s, &m.points[3 * i], 3);
    if (colors)
      for (std::size_t k = 0; k < 3; ++k) {
        s += ' ';
        put(s, m.vertex_colors[ch * i + k] / 255.0);
      }
    s += '\n';
  }
  if (m.texcoord_dims > 0) {
    const auto d = static_cast<std::size_t>(m.texcoord_dims);
    for (std::size_t i = 0; i < m.texcoords.size() / d; ++i) {
      s += "vt";
      put_row(s, &m.texcoords[d * i], d);
      s += '\n';
    }
  }
  // Per-vertex normals without a vn table become one vn per vertex.
  const bool table = !m.normals.empty() || !m.corner_normals.empty();
  const bool per_vertex = !table && !m.vertex_normals.empty();
  const std::vector<double>& vn = per_vertex ? m.vertex_normals : m.normals;
  for (std::size_t i = 0; i < vn.size() / 3; ++i) {
    s += "vn";
    put_row(s, &vn[3 * i], 3);
    s += '\n';
  }
  const auto& off = m.faces.offsets;
  for (std::size_t f = 0; f + 1 < off.size(); ++f) {
    s += 'f';
    for (auto c = static_cast<std::size_t>(off[f]); c < static_cast<std::size_t>(off[f + 1]); ++c) {
      const Index v = m.faces.indices[c];
      const Index t = m.corner_texcoords.empty() ? -1 : m.corner_texcoords[c];
      const Index nn = per_vertex ? v : (m.corner_normals.empty() ? -1 : m.corner_normals[c]);
      s += ' ';
      put(s, static_cast<i64>(v) + 1);
      if (t >= 0 || nn >= 0) {
        s += '/';
        if (t >= 0) put(s, static_cast<i64>(t) + 1);
        if (nn >= 0) {
          s += '/';
          put(s, static_cast<i64>(nn) + 1);
        }
      }
    }
    s += '\n';
  }
  for (const std::string& tag : m.tags) {
    s += tag;
    s += '\n';
  }
  return s;
}

// ---------------------------------------------------------------- OFF
std::string write_off(const MeshData& m) {
  std::string s;
  const std::size_t n = m.n_vertices();
  s.reserve(n * 64 + m.n_corners() * 10 + 64);
  const bool normals = !m.vertex_normals.empty();
  const bool colors = m.color_channels > 0;
  const auto ch = static_cast<std::size_t>(m.color_channels);
  // Colours are written as integers 0-255, except when every value is 0 or 1: readers take
  // colours that never exceed 1 as floats in [0, 1], so those are written as c / 255.
  bool small = colors;
  for (std::uint8_t c : m.vertex_colors) small = small && c <= 1;
  if (colors) s += 'C';
  if (normals) s += 'N';
  s += "OFF\n";
  put(s, static_cast<i64>(n));
  s += ' ';
  put(s, static_cast<i64>(m.n_faces()));
  s += " 0\n";
  for (std::size_t i = 0; i < n; ++i) {
    put(s, m.points[3 * i]);
    put_row(s, &m.points[3 * i + 1], 2);
    if (normals) put_row(s, &m.vertex_normals[3 * i], 3);
    if (colors)
      for (std::size_t k = 0; k < ch; ++k) {
        s += ' ';
        const std::uint8_t c = m.vertex_colors[ch * i + k];
        if (small)
          put(s, c / 255.0);
        else
          put(s, static_cast<i64>(c));
      }
    s += '\n';
  }
  const auto& off = m.faces.offsets;
  for (std::size_t f = 0; f + 1 < off.size(); ++f) {
    put(s, static_cast<i64>(off[f + 1] - off[f]));
    for (auto c = static_cast<std::size_t>(off[f]); c < static_cast<std::size_t>(off[f + 1]); ++c) {
      s += ' ';
      put(s, static_cast<i64>(m.faces.indices[c]));
    }
    s += '\n';
  }
  return s;
}

// ---------------------------------------------------------------- STL
void facet_normal(const MeshData& m, std::size_t c, double out[3]) {
  const double* a = &m.points[3 * static_cast<std::size_t>(m.faces.indices[c])];
  const double* b = &m.points[3 * static_cast<std::size_t>(m.faces.indices[c + 1])];
  const double* d = &m.points[3 * static_cast<std::size_t>(m.faces.indices[c + 2])];
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  double nn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double len = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
  for (int k = 0; k < 3; ++k) out[k] = len > 0 && std::isfinite(len) ? nn[k] / len : 0.0;
}

void check_triangles(const MeshData& m) {
  const auto& off = m.faces.offsets;
  for (std::size_t f = 0; f + 1 < off.size(); ++f)
    if (off[f + 1] - off[f] != 3)
      throw InvalidInput("STL holds only triangles, but face " + std::to_string(f) + " has " +
                         std::to_string(off[f + 1] - off[f]) + " corners (triangulate the mesh first)");
}

std::string write_stl(const MeshData& m, bool binary) {
  check_triangles(m);
  const std::size_t nf = m.n_faces();
  std::string s;
  if (binary) {
    if (nf > 0xffffffffull) throw InvalidInput("binary STL holds at most 2^32 - 1 facets");
    for (std::size_t i = 0; i < m.points.size(); ++i)
      if (std::fabs(m.points[i]) > static_cast<double>(std::numeric_limits<float>::max()))
        throw InvalidInput("vertex " + std::to_string(i / 3) + " has coordinate " + format_double(m.points[i]) +
                           ", beyond the range of binary STL's 32-bit floats");
    s.reserve(84 + 50 * nf);
    std::string header = "binary STL written by shapekit";
    header.resize(80, ' ');
    s += header;
    store_le<std::uint32_t>(s, static_cast<std::uint32_t>(nf));
    for (std::size_t f = 0; f < nf; ++f) {
      const std::size_t c = 3 * f;
      double nn[3];
      facet_normal(m, c, nn);
      for (double x : nn) store_le<float>(s, static_cast<float>(x));
      for (std::size_t j = 0; j < 3; ++j) {
        const double* p = &m.points[3 * static_cast<std::size_t>(m.faces.indices[c + j])];
        for (int k = 0; k < 3; ++k) store_le<float>(s, static_cast<float>(p[k]));
      }
      store_le<std::uint16_t>(s, 0);
    }
    return s;
  }
  s.reserve(nf * 260 + 64);
  s += "solid shapekit\n";
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t c = 3 * f;
    double nn[3];
    facet_normal(m, c, nn);
    s += "  facet normal";
    for (double x : nn) {
      s += ' ';
      put_float(s, static_cast<float>(x));
    }
    s += "\n    outer loop\n";
    for (std::size_t j = 0; j < 3; ++j) {
      s += "      vertex";
      put_row(s, &m.points[3 * static_cast<std::size_t>(m.faces.indices[c + j])], 3);
      s += '\n';
    }
    s += "    endloop\n  endfacet\n";
  }
  s += "endsolid shapekit\n";
  return s;
}

// ---------------------------------------------------------------- PLY
std::string write_ply(const MeshData& m, bool binary) {
  const std::size_t n = m.n_vertices();
  const std::size_t nf = m.n_faces();
  const bool normals = !m.vertex_normals.empty();
  const auto ch = static_cast<std::size_t>(m.color_channels);
  const bool pos_float = all_floats(m.points);
  const bool nrm_float = normals && all_floats(m.vertex_normals);
  const auto& off = m.faces.offsets;
  Index biggest = 0;
  for (std::size_t f = 0; f < nf; ++f) biggest = std::max(biggest, off[f + 1] - off[f]);
  const bool count_uchar = biggest <= 255;

  std::string s;
  s.reserve(256 + n * (binary ? 24 + (normals ? 24 : 0) + ch : 64) + m.n_corners() * (binary ? 4 : 8) + nf * 4);
  s += "ply\nformat ";
  s += binary ? "binary_little_endian" : "ascii";
  s += " 1.0\ncomment written by shapekit\nelement vertex ";
  put(s, static_cast<i64>(n));
  s += '\n';
  for (const char* c : {"x", "y", "z"}) {
    s += pos_float ? "property float " : "property double ";
    s += c;
    s += '\n';
  }
  if (normals)
    for (const char* c : {"nx", "ny", "nz"}) {
      s += nrm_float ? "property float " : "property double ";
      s += c;
      s += '\n';
    }
  static const char* channel_names[] = {"red", "green", "blue", "alpha"};
  for (std::size_t k = 0; k < ch; ++k) {
    s += "property uchar ";
    s += channel_names[k];
    s += '\n';
  }
  s += "element face ";
  put(s, static_cast<i64>(nf));
  s += count_uchar ? "\nproperty list uchar int vertex_indices\n" : "\nproperty list int int vertex_indices\n";
  s += "end_header\n";

  auto value = [&](double x, bool as_float) {
    if (binary) {
      if (as_float)
        store_le<float>(s, static_cast<float>(x));
      else
        store_le<double>(s, x);
    } else {
      s += ' ';
      if (as_float)
        put_float(s, static_cast<float>(x));
      else
        put(s, x);
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t row_start = s.size();
    for (int k = 0; k < 3; ++k) value(m.points[3 * i + k], pos_float);
    if (normals)
      for (int k = 0; k < 3; ++k) value(m.vertex_normals[3 * i + k], nrm_float);
    for (std::size_t k = 0; k < ch; ++k) {
      const std::uint8_t c = m.vertex_colors[ch * i + k];
      if (binary) {
        s += static_cast<char>(c);
      } else {
        s += ' ';
        put(s, static_cast<i64>(c));
      }
    }
    if (!binary) {
      s.erase(row_start, 1);  // the space before the first value
      s += '\n';
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const Index k = off[f + 1] - off[f];
    if (binary) {
      if (count_uchar)
        s += static_cast<char>(static_cast<std::uint8_t>(k));
      else
        store_le<std::int32_t>(s, k);
      for (auto c = static_cast<std::size_t>(off[f]); c < static_cast<std::size_t>(off[f + 1]); ++c)
        store_le<std::int32_t>(s, m.faces.indices[c]);
    } else {
      put(s, static_cast<i64>(k));
      for (auto c = static_cast<std::size_t>(off[f]); c < static_cast<std::size_t>(off[f + 1]); ++c) {
        s += ' ';
        put(s, static_cast<i64>(m.faces.indices[c]));
      }
      s += '\n';
    }
  }
  return s;
}

}  // namespace

std::string format_mesh(const MeshData& mesh, const std::string& format, bool binary) {
  const std::string f = lower(format);
  if (f != "obj" && f != "off" && f != "stl" && f != "ply")
    throw InvalidInput("unknown mesh format " + quoted(format) + "; expected 'obj', 'off', 'stl' or 'ply'");
  validate_mesh_data(mesh);
  if (f == "obj") return write_obj(mesh);
  if (f == "off") return write_off(mesh);
  if (f == "stl") return write_stl(mesh, binary);
  return write_ply(mesh, binary);
}

}  // namespace shapekit
