// Bindings of shapekit/io.hpp: read_mesh returns a MeshData of numpy arrays (moved, not copied),
// write_mesh takes a dict with the same names. Parsing and formatting run without the GIL.
#include "shapekit/io.hpp"

#include "shapekit/files.hpp"

#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

// Bytes from a file may not be UTF-8; never let a decoding error escape.
py::str to_str(const std::string& s) {
  PyObject* o = PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "replace");
  if (!o) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(o);
}

py::list to_list(const std::vector<std::string>& v) {
  py::list out;
  for (const std::string& s : v) out.append(to_str(s));
  return out;
}

// A mesh as read, as Python receives it (_core.io.MeshData): the arrays, each optional one None
// where the file has none.
struct MeshResult {
  py::array_t<double> vertices;
  py::array_t<Index> face_offsets, face_indices;
  std::optional<py::array_t<double>> vertex_normals;
  std::optional<py::array_t<std::uint8_t>> vertex_colors;
  std::optional<py::array_t<double>> texcoords;
  std::optional<py::array_t<Index>> corner_texcoords;
  std::optional<py::array_t<double>> normals;
  std::optional<py::array_t<Index>> corner_normals;
  std::optional<py::list> tags;
  py::list warnings;
};

MeshResult to_result(MeshData&& m) {
  MeshResult r;
  const auto n = static_cast<py::ssize_t>(m.n_vertices());
  r.vertices = to_numpy_rows(std::move(m.points), 3);
  r.face_offsets = to_numpy(std::move(m.faces.offsets));
  r.face_indices = to_numpy(std::move(m.faces.indices));
  if (!m.vertex_normals.empty()) r.vertex_normals = to_numpy_rows(std::move(m.vertex_normals), 3);
  if (m.color_channels > 0)
    r.vertex_colors = to_numpy(std::move(m.vertex_colors), {n, static_cast<py::ssize_t>(m.color_channels)});
  if (m.texcoord_dims > 0) {
    r.texcoords = to_numpy_rows(std::move(m.texcoords), m.texcoord_dims);
    r.corner_texcoords = to_numpy(std::move(m.corner_texcoords));
  }
  if (!m.normals.empty() || !m.corner_normals.empty()) {
    r.normals = to_numpy_rows(std::move(m.normals), 3);
    r.corner_normals = to_numpy(std::move(m.corner_normals));
  }
  if (!m.tags.empty()) r.tags = to_list(m.tags);
  r.warnings = to_list(m.warnings);
  return r;
}

py::object item(const py::dict& d, const char* key) {
  if (!d.contains(key)) return py::none();
  return d[key];
}

template <class T>
std::vector<T> rows(const py::object& obj, const char* key, py::ssize_t& n_rows, py::ssize_t width_min,
                    py::ssize_t width_max, py::ssize_t& width) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw InvalidInput(std::string(key) + " must be a numeric array");
  if (a.ndim() != 2 || a.shape(1) < width_min || a.shape(1) > width_max) {
    std::string shape = width_min == width_max ? std::to_string(width_min)
                                               : std::to_string(width_min) + " to " + std::to_string(width_max);
    throw InvalidInput(std::string(key) + " must be a 2-D array with " + shape + " columns");
  }
  n_rows = a.shape(0);
  width = a.shape(1);
  return std::vector<T>(a.data(), a.data() + a.size());
}

std::vector<Index> indices(const py::object& obj, const char* key) {
  auto a = IndexArray::ensure(obj);
  if (!a || a.ndim() != 1) throw InvalidInput(std::string(key) + " must be a 1-D integer array");
  return std::vector<Index>(a.data(), a.data() + a.size());
}

MeshData from_dict(const py::dict& d) {
  MeshData m;
  py::ssize_t n = 0, w = 0, k = 0;
  const py::object v = item(d, "vertices");
  if (v.is_none()) throw InvalidInput("the mesh dict needs 'vertices'");
  m.points = rows<double>(v, "vertices", n, 3, 3, w);
  const py::object off = item(d, "face_offsets"), idx = item(d, "face_indices");
  if (off.is_none() != idx.is_none()) throw InvalidInput("give both 'face_offsets' and 'face_indices', or neither");
  if (!off.is_none()) {
    m.faces.offsets = indices(off, "face_offsets");
    m.faces.indices = indices(idx, "face_indices");
  }
  if (py::object o = item(d, "vertex_normals"); !o.is_none()) {
    m.vertex_normals = rows<double>(o, "vertex_normals", k, 3, 3, w);
    if (k != n)
      throw InvalidInput("vertex_normals has " + std::to_string(k) + " rows but there are " + std::to_string(n) +
                         " vertices");
  }
  if (py::object o = item(d, "vertex_colors"); !o.is_none()) {
    m.vertex_colors = rows<std::uint8_t>(o, "vertex_colors", k, 3, 4, w);
    if (k != n)
      throw InvalidInput("vertex_colors has " + std::to_string(k) + " rows but there are " + std::to_string(n) +
                         " vertices");
    m.color_channels = static_cast<int>(w);
  }
  if (py::object o = item(d, "texcoords"); !o.is_none()) {
    m.texcoords = rows<double>(o, "texcoords", k, 1, 3, w);
    m.texcoord_dims = static_cast<int>(w);
  }
  if (py::object o = item(d, "corner_texcoords"); !o.is_none()) m.corner_texcoords = indices(o, "corner_texcoords");
  if (py::object o = item(d, "normals"); !o.is_none()) m.normals = rows<double>(o, "normals", k, 3, 3, w);
  if (py::object o = item(d, "corner_normals"); !o.is_none()) m.corner_normals = indices(o, "corner_normals");
  if (py::object o = item(d, "tags"); !o.is_none()) m.tags = o.cast<std::vector<std::string>>();
  return m;
}

}  // namespace

void bind_io(py::module_& parent) {
  py::module_ m = parent.def_submodule("io", "Mesh file readers and writers (shapekit.io).");
  py::class_<MeshResult>(m, "MeshData",
                         "A mesh as read: vertices (n, 3) float64, face_offsets and face_indices int32, warnings "
                         "(list of str); vertex_normals (n, 3), vertex_colors (n, 3 or 4) uint8, texcoords (t, 1 to 3) "
                         "with corner_texcoords, normals (k, 3) with corner_normals, and tags (list of str) are None "
                         "where the file has none.")
      .def_readonly("vertices", &MeshResult::vertices)
      .def_readonly("face_offsets", &MeshResult::face_offsets)
      .def_readonly("face_indices", &MeshResult::face_indices)
      .def_readonly("vertex_normals", &MeshResult::vertex_normals)
      .def_readonly("vertex_colors", &MeshResult::vertex_colors)
      .def_readonly("texcoords", &MeshResult::texcoords)
      .def_readonly("corner_texcoords", &MeshResult::corner_texcoords)
      .def_readonly("normals", &MeshResult::normals)
      .def_readonly("corner_normals", &MeshResult::corner_normals)
      .def_readonly("tags", &MeshResult::tags)
      .def_readonly("warnings", &MeshResult::warnings);
  m.def(
      "read_mesh",
      [](const FilePath& path, const std::string& format, bool weld) {
        MeshData data;
        {
          py::gil_scoped_release release;
          data = read_mesh(path.value, format, weld);
        }
        return to_result(std::move(data));
      },
      py::arg("path"), py::arg("format") = "", py::arg("weld") = false,
      "Reads an OBJ, OFF, STL or PLY file into a MeshData of numpy arrays. Raises "
      "shapekit.errors.MeshFormatError.");
  m.def(
      "read_mesh_bytes",
      [](py::bytes data, const std::string& format, bool weld, const std::string& name) {
        std::string buf = data;
        MeshData out;
        {
          py::gil_scoped_release release;
          out = parse_mesh(buf.data(), buf.size(), format, name, weld);
        }
        return to_result(std::move(out));
      },
      py::arg("data"), py::arg("format"), py::arg("weld") = false, py::arg("name") = "<bytes>",
      "read_mesh on bytes in memory; `name` stands for the path in error messages.");
  m.def(
      "checked_mesh_dict",
      [](const py::dict& mesh, bool weld) {
        MeshData data = from_dict(mesh);
        {
          py::gil_scoped_release release;
          validate_mesh_data(data);
          if (weld) weld_vertices(data);
        }
        return to_result(std::move(data));
      },
      py::arg("mesh"), py::arg("weld") = false,
      "A dict with MeshData's names, validated (ValueError naming the problem) and with weld, welded as "
      "read_mesh welds, as a MeshData; for meshes read by other libraries.");
  m.def(
      "require_regular_file",
      [](const FilePath& path) {
        py::gil_scoped_release release;
        require_regular_file(path.value);
      },
      py::arg("path"),
      "Raises MeshFormatError (FileNotFoundError, IsADirectoryError, ...) unless path is an existing regular file.");
  m.def(
      "write_mesh",
      [](const FilePath& path, const py::dict& mesh, const std::string& format, bool binary) {
        MeshData data = from_dict(mesh);
        py::gil_scoped_release release;
        write_mesh(path.value, data, format, binary);
      },
      py::arg("path"), py::arg("mesh"), py::arg("format") = "", py::arg("binary") = true,
      "Writes a dict with MeshData's names as OBJ, OFF, STL or PLY (format from the extension if empty).");
}

}  // namespace shapekit::bindings
