// Bindings of the z-buffer rasterizer (shapekit::render). The GIL is released while rasterizing.
#include "shapekit/render.hpp"
#include "shapekit/shading.hpp"
#include "shapekit/visible_surface.hpp"

#include <pybind11/stl.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

render::RasterOptions make_options(int width, int height, bool cull, bool depth_test, bool coverage) {
  render::RasterOptions o;
  o.width = width;
  o.height = height;
  o.cull_backfaces = cull;
  o.depth_test = depth_test;
  o.count_coverage = coverage;
  return o;
}

// The rasterizers' results as Python receives them (_core.render.Buffers and .Stats): the
// counts every algorithm keeps, and those of the painter and the A-buffer (None elsewhere).
struct Stats {
  std::int64_t input_triangles = 0, clipped_away = 0, clipped_pieces = 0, culled = 0, degenerate = 0, rasterized = 0;
  std::optional<std::int64_t> tested_pairs, reordered, splits, unresolved, painted, fragments, max_fragments;
};

struct Buffers {
  py::array_t<float> depth;
  py::array_t<Index> face;
  py::array_t<float> attributes;
  std::optional<py::array_t<std::int32_t>> coverage;
  std::optional<py::array_t<float>> rgba;
  Stats stats;
};

Buffers to_buffers(render::RasterResult&& r, int width, int height, std::size_t k) {
  Buffers out;
  const py::ssize_t H = height, W = width;
  out.depth = to_numpy(std::move(r.depth), {H, W});
  out.face = to_numpy(std::move(r.face), {H, W});
  out.attributes = to_numpy(std::move(r.attributes), {H, W, static_cast<py::ssize_t>(k)});
  if (!r.coverage.empty()) out.coverage = to_numpy(std::move(r.coverage), {H, W});
  const render::RasterStats& s = r.stats;
  out.stats.input_triangles = s.input_triangles;
  out.stats.clipped_away = s.clipped_away;
  out.stats.clipped_pieces = s.clipped_pieces;
  out.stats.culled = s.culled;
  out.stats.degenerate = s.degenerate;
  out.stats.rasterized = s.rasterized;
  return out;
}

void bind_buffers(py::module_& m) {
  py::class_<Stats>(m, "Stats",
                    "Triangle counts of one rasterization: input, clipped away, pieces made by clipping, culled, "
                    "degenerate, rasterized; the painter's tested pairs, reorders, splits, unresolved orders and "
                    "painted pieces, and the A-buffer's fragments and deepest list (None for the other algorithms).")
      .def_readonly("input_triangles", &Stats::input_triangles)
      .def_readonly("clipped_away", &Stats::clipped_away)
      .def_readonly("clipped_pieces", &Stats::clipped_pieces)
      .def_readonly("culled", &Stats::culled)
      .def_readonly("degenerate", &Stats::degenerate)
      .def_readonly("rasterized", &Stats::rasterized)
      .def_readonly("tested_pairs", &Stats::tested_pairs)
      .def_readonly("reordered", &Stats::reordered)
      .def_readonly("splits", &Stats::splits)
      .def_readonly("unresolved", &Stats::unresolved)
      .def_readonly("painted", &Stats::painted)
      .def_readonly("fragments", &Stats::fragments)
      .def_readonly("max_fragments", &Stats::max_fragments);
  py::class_<Buffers>(m, "Buffers",
                      "Per pixel: depth (H, W) float32 NDC (inf empty), face (H, W) int32 (-1 empty), attributes "
                      "(H, W, k) float32, coverage (H, W) int32 when counted and rgba (H, W, 4) float32 from the "
                      "A-buffer (else None); stats, the triangle counts.")
      .def_readonly("depth", &Buffers::depth)
      .def_readonly("face", &Buffers::face)
      .def_readonly("attributes", &Buffers::attributes)
      .def_readonly("coverage", &Buffers::coverage)
      .def_readonly("rgba", &Buffers::rgba)
      .def_readonly("stats", &Buffers::stats);
}

struct ClipInput {
  const double* clip;
  std::size_t n_vertices;
  const Index* triangles;
  std::size_t n_triangles;
  const Index* face_id;
  const float* attributes;
  std::size_t k;
};

ClipInput borrow_clip(const PointArray& clip, const IndexArray& triangles, const py::object& face_id,
                      const py::object& attributes, IndexArray& face_keep, FloatArray& attr_keep) {
  if (clip.ndim() != 2 || clip.shape(1) != 4) throw InvalidInput("clip-space vertices must have shape (n, 4)");
  if (triangles.ndim() != 2 || triangles.shape(1) != 3) throw InvalidInput("triangles must have shape (m, 3)");
  ClipInput in{clip.data(),
               static_cast<std::size_t>(clip.shape(0)),
               triangles.data(),
               static_cast<std::size_t>(triangles.shape(0)),
               nullptr,
               nullptr,
               0};
  if (!face_id.is_none()) {
    face_keep = face_id.cast<IndexArray>();
    if (face_keep.ndim() != 1 || static_cast<std::size_t>(face_keep.shape(0)) != in.n_triangles)
      throw InvalidInput("face_id must have shape (m,), one id per triangle");
    in.face_id = face_keep.data();
  }
  if (!attributes.is_none()) {
    attr_keep = attributes.cast<FloatArray>();
    if (attr_keep.ndim() != 2 || static_cast<std::size_t>(attr_keep.shape(0)) != in.n_vertices)
      throw InvalidInput("attributes must have shape (n, k), one row per vertex");
    in.k = static_cast<std::size_t>(attr_keep.shape(1));
    if (in.k) in.attributes = attr_keep.data();
  }
  return in;
}

// The visible-surface algorithms on screen triangles; the A-buffer adds "rgba".
Buffers run_visible_surface(const std::string& algorithm, const render::ScreenTriangles& s,
                            const render::RasterOptions& options, const render::RasterStats& clip_stats,
                            const render::BilinearQuads* quads = nullptr) {
  const std::size_t k = s.n_attributes;
  render::PainterStats painter_stats;
  render::ABufferResult a;
  bool is_abuffer = algorithm == "abuffer";
  auto r = without_gil([&] {
    if (algorithm == "zbuffer") return render::rasterize_screen(s, options);
    if (algorithm == "scanline") return render::scanline(s, options);
    if (algorithm == "warnock") return render::warnock(s, options);
    if (algorithm == "painter") return render::painter(s, options, &painter_stats);
    if (is_abuffer) {
      a = render::abuffer(s, options, quads);
      return std::move(a.buffers);
    }
    throw InvalidInput("algorithm must be 'zbuffer', 'scanline', 'warnock', 'painter' or 'abuffer', got '" + algorithm +
                       "'");
  });
  r.stats.input_triangles = clip_stats.input_triangles;
  r.stats.clipped_away = clip_stats.clipped_away;
  r.stats.clipped_pieces = clip_stats.clipped_pieces;
  r.stats.culled += clip_stats.culled;
  Buffers out = to_buffers(std::move(r), options.width, options.height, k);
  if (algorithm == "painter") {
    out.stats.tested_pairs = painter_stats.tested_pairs;
    out.stats.reordered = painter_stats.reordered;
    out.stats.splits = painter_stats.splits;
    out.stats.unresolved = painter_stats.unresolved;
    out.stats.painted = painter_stats.painted;
  }
  if (is_abuffer) {
    out.rgba = to_numpy(std::move(a.rgba), {py::ssize_t(options.height), py::ssize_t(options.width), py::ssize_t{4}});
    out.stats.fragments = a.fragments;
    out.stats.max_fragments = a.max_fragments;
  }
  return out;
}

std::array<double, 4> as_eye(const py::object& eye) {
  PointArray e = eye.cast<PointArray>();
  if (e.size() != 4)
    throw InvalidInput("eye must be 4 numbers: (x, y, z, 1) or a direction towards the viewer (dx, dy, dz, 0)");
  return {e.data()[0], e.data()[1], e.data()[2], e.data()[3]};
}

// Shading parameters from Python: lights as (L,) kinds (0 directional, 1 point), (L, 3) vectors
// (towards the light, or its position) and (L, 3) colours times intensity.
render::Shading make_shading(double ambient, double diffuse, double specular, double shininess, py::object eye,
                             const PointArray& forward, const IndexArray& kind, const PointArray& vec,
                             const PointArray& rgb, const std::string& specular_model) {
  render::Shading s;
  s.ambient = ambient, s.diffuse = diffuse, s.specular = specular, s.shininess = shininess;
  if (specular_model != "blinn" && specular_model != "phong")
    throw InvalidInput("specular_model must be 'blinn' (half vector) or 'phong' (reflection vector), got '" +
                       specular_model + "'");
  s.reflection = specular_model == "phong";
  if (forward.size() != 3) throw InvalidInput("forward must have 3 components");
  std::copy_n(forward.data(), 3, s.forward);
  s.orthographic = eye.is_none();
  if (!s.orthographic) {
    PointArray e = eye.cast<PointArray>();
    if (e.size() != 3) throw InvalidInput("eye must have 3 components");
    std::copy_n(e.data(), 3, s.eye);
  }
  const auto n = std::size_t(kind.size());
  if (std::size_t(vec.size()) != 3 * n || std::size_t(rgb.size()) != 3 * n)
    throw InvalidInput("lights: kinds (L,), vectors (L, 3) and colours (L, 3) must agree");
  for (std::size_t l = 0; l < n; ++l) {
    render::Light light;
    light.point = kind.data()[l] == 1;
    std::copy_n(vec.data() + 3 * l, 3, light.vec);
    std::copy_n(rgb.data() + 3 * l, 3, light.rgb);
    s.lights.push_back(light);
  }
  return s;
}

}  // namespace

void bind_render(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "render", "The z-buffer rasterizer, the visible-surface algorithms and shading (shapekit.rendering).");
  bind_buffers(m);
  m.def(
      "world_to_clip",
      [](const PointArray& vertices, const PointArray& matrix) {
        if (vertices.ndim() != 2 || vertices.shape(1) != 3) throw InvalidInput("vertices must have shape (n, 3)");
        if (matrix.size() != 16) throw InvalidInput("matrix must be 4 x 4");
        const auto n = std::size_t(vertices.shape(0));
        std::vector<double> out(4 * n);
        const double* v = vertices.data();
        const double* M = matrix.data();
        without_gil([&] {
          tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16384),
                            [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                                for (int row = 0; row < 4; ++row)
                                  out[4 * i + row] = M[4 * row] * v[3 * i] + M[4 * row + 1] * v[3 * i + 1] +
                                                     M[4 * row + 2] * v[3 * i + 2] + M[4 * row + 3];
                            });
        });
        return to_numpy(std::move(out), {py::ssize_t(n), py::ssize_t{4}});
      },
      py::arg("vertices"), py::arg("matrix"), "(n, 4) homogeneous clip coordinates M @ (v, 1) of (n, 3) points.");

  m.def(
      "shade_points",
      [](const PointArray& normals, const PointArray& points, const PointArray& base, py::object visibility,
         double ambient, double diffuse, double specular, double shininess, py::object eye, const PointArray& forward,
         const IndexArray& kind, const PointArray& vec, const PointArray& rgb, const std::string& specular_model) {
        const render::Shading s =
            make_shading(ambient, diffuse, specular, shininess, eye, forward, kind, vec, rgb, specular_model);
        const auto n = std::size_t(normals.size() / 3);
        if (normals.ndim() != 2 || normals.shape(1) != 3 || std::size_t(points.size()) != 3 * n)
          throw InvalidInput("normals and points must both have shape (n, 3)");
        const bool one_base = base.size() == 3;
        if (!one_base && std::size_t(base.size()) != 3 * n)
          throw InvalidInput("base colours must have shape (n, 3) or (3,)");
        py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> vis;
        const std::uint8_t* vis_ptr = nullptr;
        if (!visibility.is_none()) {
          vis = visibility.cast<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>();
          if (std::size_t(vis.size()) != s.lights.size() * n)
            throw InvalidInput("visibility must have shape (n_lights, n)");
          vis_ptr = vis.data();
        }
        std::vector<double> out(3 * n);
        without_gil([&] {
          render::shade_points(s, n, normals.data(), points.data(), base.data(), one_base ? 0 : 3, vis_ptr, out.data());
        });
        return to_numpy(std::move(out), {py::ssize_t(n), py::ssize_t{3}});
      },
      py::arg("normals"), py::arg("points"), py::arg("base"), py::arg("visibility"), py::arg("ambient"),
      py::arg("diffuse"), py::arg("specular"), py::arg("shininess"), py::arg("eye"), py::arg("forward"),
      py::arg("light_kind"), py::arg("light_vector"), py::arg("light_rgb"), py::arg("specular_model") = "blinn",
      "Phong/Blinn colours (n, 3) float64 of points with unit normals.");

  m.def(
      "shade_image",
      [](const std::string& mode, const IndexArray& face, const FloatArray& attributes, const PointArray& face_normals,
         const PointArray& vertices, const IndexArray& offsets, const IndexArray& indices,
         const PointArray& vertex_base, const PointArray& background, bool as_float, double ambient, double diffuse,
         double specular, double shininess, py::object eye, const PointArray& forward, const IndexArray& kind,
         const PointArray& vec, const PointArray& rgb, const std::string& specular_model) {
        const render::Shading s =
            make_shading(ambient, diffuse, specular, shininess, eye, forward, kind, vec, rgb, specular_model);
        if (face.ndim() != 2) throw InvalidInput("face buffer must have shape (H, W)");
        const py::ssize_t H = face.shape(0), W = face.shape(1);
        const auto n_pixels = std::size_t(H * W);
        const render::ShadingMode m_ = mode == "flat"      ? render::ShadingMode::kFlat
                                       : mode == "gouraud" ? render::ShadingMode::kGouraud
                                       : mode == "phong"   ? render::ShadingMode::kPhong
                                                         : throw InvalidInput("shading must be flat, gouraud or phong");
        const std::size_t k = n_pixels ? std::size_t(attributes.size()) / n_pixels : 0;
        if (m_ != render::ShadingMode::kFlat && std::size_t(attributes.size()) != n_pixels * k)
          throw InvalidInput("attributes must have shape (H, W, k)");
        render::FlatFaces flat;
        if (m_ == render::ShadingMode::kFlat) {
          flat.face_normals = face_normals.data();
          flat.n_faces = std::size_t(face_normals.size() / 3);
          flat.vertices = vertices.data();
          flat.n_vertices = std::size_t(vertices.size() / 3);
          flat.offsets = offsets.data();
          flat.indices = indices.data();
          flat.vertex_base = vertex_base.data();
          flat.base_stride = vertex_base.size() == 3 ? 0 : 3;
          if (std::size_t(offsets.size()) != flat.n_faces + 1)
            throw InvalidInput("flat shading: offsets must have n_faces + 1 entries");
          if (flat.base_stride && std::size_t(vertex_base.size()) != 3 * flat.n_vertices)
            throw InvalidInput("flat shading: vertex colours must have shape (n_vertices, 3) or (3,)");
          flat.n_indices = std::size_t(indices.size());  // corners are checked as the faces that show are shaded
        }
        if (background.size() != 3) throw InvalidInput("background must be an RGB triple");
        std::vector<std::uint8_t> out8(as_float ? 0 : 3 * n_pixels);
        std::vector<float> outf(as_float ? 3 * n_pixels : 0);
        without_gil([&] {
          render::shade_image(s, m_, n_pixels, face.data(), attributes.data(), k, flat, background.data(),
                              as_float ? nullptr : out8.data(), as_float ? outf.data() : nullptr);
        });
        if (as_float) return py::object(to_numpy(std::move(outf), {H, W, py::ssize_t{3}}));
        return py::object(to_numpy(std::move(out8), {H, W, py::ssize_t{3}}));
      },
      py::arg("mode"), py::arg("face"), py::arg("attributes"), py::arg("face_normals"), py::arg("vertices"),
      py::arg("offsets"), py::arg("indices"), py::arg("vertex_base"), py::arg("background"), py::arg("as_float"),
      py::arg("ambient"), py::arg("diffuse"), py::arg("specular"), py::arg("shininess"), py::arg("eye"),
      py::arg("forward"), py::arg("light_kind"), py::arg("light_vector"), py::arg("light_rgb"),
      py::arg("specular_model") = "blinn",
      "An (H, W, 3) image shaded from the face-id and attribute buffers (uint8, or float32 with as_float).");

  m.def(
      "visible_surface",
      [](const std::string& algorithm, const PointArray& clip, const IndexArray& triangles, py::object face_id,
         py::object attributes, int width, int height, bool cull_backfaces, py::object quads) {
        IndexArray face_keep;
        FloatArray attr_keep;
        const ClipInput in = borrow_clip(clip, triangles, face_id, attributes, face_keep, attr_keep);
        const auto options = make_options(width, height, cull_backfaces, true, false);
        // quads: (face_quad (F,) int32, corners (q, 4, 3) float64, rgba (q, 4, 4) float32), A-buffer only.
        IndexArray face_quad;
        PointArray quad_corners;
        FloatArray quad_values;
        render::BilinearQuads bilinear;
        if (!quads.is_none()) {
          if (algorithm != "abuffer") throw InvalidInput("bilinear quads are shaded by the A-buffer only");
          const auto parts = quads.cast<py::tuple>();
          if (parts.size() != 3) throw InvalidInput("quads must be (face_quad, corners, rgba)");
          face_quad = parts[0].cast<IndexArray>();
          quad_corners = parts[1].cast<PointArray>();
          quad_values = parts[2].cast<FloatArray>();
          const auto q = quad_corners.ndim() == 3 ? quad_corners.shape(0) : -1;
          if (face_quad.ndim() != 1 || q < 0 || quad_corners.shape(1) != 4 || quad_corners.shape(2) != 3 ||
              quad_values.ndim() != 3 || quad_values.shape(0) != q || quad_values.shape(1) != 4 ||
              quad_values.shape(2) != 4)
            throw InvalidInput("quads must be face_quad (F,), corners (q, 4, 3) and rgba (q, 4, 4)");
          bilinear = {face_quad.data(),    std::size_t(face_quad.size()),
                      quad_corners.data(), quad_values.data(),
                      std::size_t(q),      4};
        }
        render::RasterStats stats;
        auto s = without_gil([&] {
          return render::clip_to_screen(in.clip, in.n_vertices, in.triangles, in.n_triangles, in.face_id, in.attributes,
                                        in.k, width, height, &stats, cull_backfaces);
        });
        stats.input_triangles = std::int64_t(in.n_triangles);
        return run_visible_surface(algorithm, s, options, stats, quads.is_none() ? nullptr : &bilinear);
      },
      py::arg("algorithm"), py::arg("clip"), py::arg("triangles"), py::arg("face_id").none(true),
      py::arg("attributes").none(true), py::arg("width"), py::arg("height"), py::arg("cull_backfaces") = true,
      py::arg("quads") = py::none(),
      "Clip and project triangles given in clip space, then decide visibility with `algorithm` ('zbuffer', "
      "'scanline', 'warnock', 'painter' or 'abuffer'; the A-buffer wants attributes r, g, b, opacity first).");

  py::class_<render::BspTree>(m, "BspTree")
      .def(py::init([](const PointArray& vertices, const IndexArray& triangles) {
             if (vertices.ndim() != 2 || vertices.shape(1) != 3) throw InvalidInput("vertices must have shape (n, 3)");
             if (triangles.ndim() != 2 || triangles.shape(1) != 3)
               throw InvalidInput("triangles must have shape (m, 3)");
             const double* v = vertices.data();
             const Index* t = triangles.data();
             const auto nv = std::size_t(vertices.shape(0)), nt = std::size_t(triangles.shape(0));
             return without_gil([&] { return std::make_unique<render::BspTree>(v, nv, t, nt); });
           }),
           py::arg("vertices"), py::arg("triangles"))
      .def_property_readonly("n_pieces", &render::BspTree::n_pieces)
      .def_property_readonly("n_nodes", &render::BspTree::n_nodes)
      .def_property_readonly("splits", &render::BspTree::splits)
      .def_property_readonly("depth", &render::BspTree::depth)
      .def(
          "back_to_front",
          [](const render::BspTree& tree, py::object eye) {
            const auto e = as_eye(eye);
            return to_numpy(without_gil([&] { return tree.back_to_front(e.data()); }));
          },
          py::arg("eye"), "Piece indices back to front seen from eye.")
      .def(
          "render",
          [](const render::BspTree& tree, const PointArray& clip_matrix, py::object eye, py::object face_id,
             py::object attributes, int width, int height, bool cull_backfaces) {
            if (clip_matrix.size() != 16) throw InvalidInput("clip_matrix must be 4 x 4");
            const auto e = as_eye(eye);
            IndexArray face_keep;
            FloatArray attr_keep;
            const Index* fid = nullptr;
            const float* attr = nullptr;
            std::size_t k = 0;
            if (!face_id.is_none()) {
              face_keep = face_id.cast<IndexArray>();
              if (std::size_t(face_keep.size()) != tree.n_triangles())
                throw InvalidInput("face_id needs one id per triangle");
              fid = face_keep.data();
            }
            if (!attributes.is_none()) {
              attr_keep = attributes.cast<FloatArray>();
              if (attr_keep.ndim() != 2) throw InvalidInput("attributes must have shape (n_vertices, k)");
              k = std::size_t(attr_keep.shape(1));
              attr = attr_keep.data();
            }
            const auto options = make_options(width, height, cull_backfaces, false, false);
            const double* M = clip_matrix.data();
            auto r = without_gil([&] { return tree.render(M, e.data(), fid, attr, k, options); });
            return to_buffers(std::move(r), width, height, k);
          },
          py::arg("clip_matrix"), py::arg("eye"), py::arg("face_id").none(true), py::arg("attributes").none(true),
          py::arg("width"), py::arg("height"), py::arg("cull_backfaces") = true,
          "Paint the pieces back to front through clip_matrix (world -> clip, 4 x 4).");

  m.def(
      "rasterize",
      [](const PointArray& clip, const IndexArray& triangles, py::object face_id, py::object attributes, int width,
         int height, bool cull_backfaces, bool depth_test, bool count_coverage) {
        IndexArray face_keep;
        FloatArray attr_keep;
        const ClipInput in = borrow_clip(clip, triangles, face_id, attributes, face_keep, attr_keep);
        const auto options = make_options(width, height, cull_backfaces, depth_test, count_coverage);
        auto r = without_gil([&] {
          return render::rasterize_clip(in.clip, in.n_vertices, in.triangles, in.n_triangles, in.face_id, in.attributes,
                                        in.k, options);
        });
        return to_buffers(std::move(r), width, height, in.k);
      },
      py::arg("clip"), py::arg("triangles"), py::arg("face_id").none(true), py::arg("attributes").none(true),
      py::arg("width"), py::arg("height"), py::arg("cull_backfaces") = true, py::arg("depth_test") = true,
      py::arg("count_coverage") = false,
      "Clip (near plane, guard band), project and z-buffer triangles given in clip space.");

  m.def(
      "clip_to_screen",
      [](const PointArray& clip, const IndexArray& triangles, py::object face_id, py::object attributes, int width,
         int height) {
        IndexArray face_keep;
        FloatArray attr_keep;
        const ClipInput in = borrow_clip(clip, triangles, face_id, attributes, face_keep, attr_keep);
        render::RasterStats stats;
        auto s = without_gil([&] {
          return render::clip_to_screen(in.clip, in.n_vertices, in.triangles, in.n_triangles, in.face_id, in.attributes,
                                        in.k, width, height, &stats);
        });
        const auto m_tris = static_cast<py::ssize_t>(s.size());
        return py::make_tuple(
            to_numpy(std::move(s.corners), {m_tris, py::ssize_t{3}, py::ssize_t{4}}),
            to_numpy(std::move(s.attributes), {m_tris, py::ssize_t{3}, static_cast<py::ssize_t>(in.k)}),
            to_numpy(std::move(s.face_id)), stats.clipped_away, stats.clipped_pieces);
      },
      py::arg("clip"), py::arg("triangles"), py::arg("face_id").none(true), py::arg("attributes").none(true),
      py::arg("width"), py::arg("height"),
      "Clip triangles in homogeneous space and map them to screen space: (corners (m,3,4) [x_px, y_px, z_ndc, 1/w], "
      "attributes (m,3,k), face_id (m,), clipped_away, clipped_pieces).");

  m.def(
      "rasterize_screen",
      [](const PointArray& corners, py::object attributes, py::object face_id, int width, int height,
         bool cull_backfaces, bool depth_test, bool count_coverage) {
        if (corners.ndim() != 3 || corners.shape(1) != 3 || corners.shape(2) != 4)
          throw InvalidInput("screen corners must have shape (m, 3, 4): x_px, y_px, z_ndc, 1/w");
        render::ScreenTriangles s;
        const auto n = static_cast<std::size_t>(corners.shape(0));
        s.corners.assign(corners.data(), corners.data() + n * 12);
        if (!attributes.is_none()) {
          FloatArray a = attributes.cast<FloatArray>();
          if (a.ndim() != 3 || static_cast<std::size_t>(a.shape(0)) != n || a.shape(1) != 3)
            throw InvalidInput("screen attributes must have shape (m, 3, k)");
          s.n_attributes = static_cast<std::size_t>(a.shape(2));
          s.attributes.assign(a.data(), a.data() + n * 3 * s.n_attributes);
        }
        if (!face_id.is_none()) {
          IndexArray f = face_id.cast<IndexArray>();
          if (f.ndim() != 1 || static_cast<std::size_t>(f.shape(0)) != n)
            throw InvalidInput("face_id must have shape (m,)");
          s.face_id.assign(f.data(), f.data() + n);
        } else {
          s.face_id.resize(n);
          for (std::size_t i = 0; i < n; ++i) s.face_id[i] = static_cast<Index>(i);
        }
        const auto options = make_options(width, height, cull_backfaces, depth_test, count_coverage);
        const std::size_t k = s.n_attributes;
        auto r = without_gil([&] { return render::rasterize_screen(s, options); });
        r.stats.input_triangles = static_cast<std::int64_t>(n);
        return to_buffers(std::move(r), width, height, k);
      },
      py::arg("corners"), py::arg("attributes").none(true), py::arg("face_id").none(true), py::arg("width"),
      py::arg("height"), py::arg("cull_backfaces") = false, py::arg("depth_test") = true,
      py::arg("count_coverage") = false,
      "Z-buffer triangles already in screen space (corners (m,3,4): x_px, y_px, z_ndc, 1/w).");
}

}  // namespace shapekit::bindings
