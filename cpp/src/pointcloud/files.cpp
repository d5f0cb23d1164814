// Point clouds in .xyz files: x y z [nx ny nz] a line.
#include <cmath>
#include <string>

#include "io/detail.hpp"
#include "shapekit/error.hpp"
#include "shapekit/files.hpp"
#include "shapekit/pointcloud.hpp"

namespace shapekit::pointcloud {

XyzData read_xyz(const std::string& path) {
  using namespace io::detail;
  const std::string buf = read_file(path);
  const char* b = buf.data();
  const char* e = b + buf.size();
  LineReader lines(b, b, e, 0, detect_eol(b, e), '#', false);
  XyzData out;
  Line ln;
  int columns = 0;
  double v[6];
  while (lines.next(ln)) {
    Tokens tk(ln);
    std::string_view t;
    int c = 0;
    while (tk.next(t)) {
      if (c == 6)
        throw FormatError(path, ln.number, ln.offset_of(t.data()),
                          "more than 6 values on an XYZ line (expected x y z [nx ny nz])");
      if (!to_double(t, v[c]))
        throw FormatError(path, ln.number, ln.offset_of(t.data()), "non-numeric token " + quoted(t));
      if (c < 3 && !std::isfinite(v[c]))
        throw FormatError(
            path, ln.number, ln.offset_of(t.data()),
            "point " + std::to_string(out.points.size() / 3) + " has a non-finite coordinate " + quoted(t));
      ++c;
    }
    if (columns == 0) {
      if (c != 3 && c != 6)
        throw FormatError(path, ln.number, ln.offset,
                          "an XYZ line holds 3 (x y z) or 6 (x y z nx ny nz) values, not " + std::to_string(c));
      columns = c;
    } else if (c != columns) {
      throw FormatError(path, ln.number, ln.offset,
                        "point " + std::to_string(out.points.size() / 3) + " has " + std::to_string(c) +
                            " values but the first line has " + std::to_string(columns));
    }
    out.points.insert(out.points.end(), v, v + 3);
    if (columns == 6) out.normals.insert(out.normals.end(), v + 3, v + 6);
  }
  return out;
}

void write_xyz(const std::string& path, const double* xyz, const double* normals, std::size_t n) {
  using io::detail::format_double;
  std::string text;
  text.reserve(n * (normals ? 120 : 60));
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) (text += d ? " " : "") += format_double(xyz[3 * i + d]);
    if (normals)
      for (int d = 0; d < 3; ++d) (text += " ") += format_double(normals[3 * i + d]);
    text += '\n';
  }
  replace_file(path, text);
}

}  // namespace shapekit::pointcloud
