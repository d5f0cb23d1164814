// Bindings of the 2D raster algorithms (shapekit::raster): they paint numpy images in place.
// An image is a C-contiguous, writeable (H, W) or (H, W, C) array of any integer, float or bool
// dtype; the colour arrives as C values of the image's dtype (the facade converts it).
#include "shapekit/raster.hpp"

#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <string>

#include "bindings.hpp"
#include "numpy_util.hpp"

namespace shapekit::bindings {

namespace {

using namespace shapekit::raster;
using Int64Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

struct ImageShape {
  std::int64_t height, width, channels;
};

ImageShape image_shape(const py::array& image) {
  if (image.ndim() != 2 && image.ndim() != 3)
    throw InvalidInput("image must have shape (H, W) or (H, W, C), got ndim " + std::to_string(image.ndim()));
  if (!(image.flags() & py::array::c_style))
    throw InvalidInput("image must be C-contiguous (use np.ascontiguousarray)");
  if (!image.writeable()) throw InvalidInput("image is read-only; it is painted in place");
  const ImageShape s{image.shape(0), image.shape(1), image.ndim() == 3 ? image.shape(2) : 1};
  if (s.height == 0 || s.width == 0 || s.channels == 0)
    throw InvalidInput("image has a zero-size dimension: shape (" + std::to_string(s.height) + ", " +
                       std::to_string(s.width) + ", " + std::to_string(s.channels) + ")");
  return s;
}

// Calls fn(ImageView<T>, const T* color) for the image's dtype.
template <class Fn>
auto with_image(py::array& image, const py::array& color, Fn&& fn) {
  const ImageShape s = image_shape(image);
  if (color.size() != s.channels)
    throw InvalidInput("colour has " + std::to_string(color.size()) + " values for " + std::to_string(s.channels) +
                       " channels");
  if (!color.dtype().is(image.dtype())) throw InvalidInput("colour dtype differs from the image's");
  auto run = [&](auto tag) {
    using T = decltype(tag);
    ImageView<T> view{static_cast<T*>(image.mutable_data()), s.height, s.width, s.channels};
    const T* c = static_cast<const T*>(color.data());
    return fn(view, c);
  };
  const py::dtype d = image.dtype();
  if (d.is(py::dtype::of<std::uint8_t>())) return run(std::uint8_t{});
  if (d.is(py::dtype::of<std::int8_t>())) return run(std::int8_t{});
  if (d.is(py::dtype::of<std::uint16_t>())) return run(std::uint16_t{});
  if (d.is(py::dtype::of<std::int16_t>())) return run(std::int16_t{});
  if (d.is(py::dtype::of<std::uint32_t>())) return run(std::uint32_t{});
  if (d.is(py::dtype::of<std::int32_t>())) return run(std::int32_t{});
  if (d.is(py::dtype::of<std::uint64_t>())) return run(std::uint64_t{});
  if (d.is(py::dtype::of<std::int64_t>())) return run(std::int64_t{});
  if (d.is(py::dtype::of<float>())) return run(float{});
  if (d.is(py::dtype::of<double>())) return run(double{});
  if (d.is(py::dtype::of<bool>())) return run(bool{});
  throw InvalidInput("image dtype " + std::string(py::str(d)) + " is not supported (integers, float32/64, bool)");
}

py::array_t<std::int32_t> pixels_to_numpy(Pixels&& p) { return to_numpy_rows(std::move(p), 2); }

py::array_t<std::int32_t> spans_to_numpy(std::vector<Span>&& spans) {
  std::vector<std::int32_t> flat;
  flat.reserve(3 * spans.size());
  for (const Span& s : spans) flat.insert(flat.end(), {s.y, s.x0, s.x1});
  return to_numpy_rows(std::move(flat), 3);
}

Pixels line_pixels(const std::string& algorithm, std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1,
                   const Bounds* b) {
  if (algorithm == "bresenham") return bresenham_line(x0, y0, x1, y1, b);
  if (algorithm == "dda") return dda_line(x0, y0, x1, y1, b);
  throw InvalidInput("line algorithm must be 'bresenham' or 'dda', got '" + algorithm + "'");
}

FillRule fill_rule(const std::string& rule) {
  if (rule == "even-odd") return FillRule::EvenOdd;
  if (rule == "non-zero") return FillRule::NonZero;
  throw InvalidInput("fill rule must be 'even-odd' or 'non-zero', got '" + rule + "'");
}

struct PolygonInput {
  PointArray points;
  Int64Array offsets;
};

PolygonInput polygon_input(const PointArray& points, const Int64Array& offsets) {
  if (points.ndim() != 2 || points.shape(1) != 2) throw InvalidInput("polygon points must have shape (n, 2)");
  if (offsets.ndim() != 1 || offsets.size() < 1) throw InvalidInput("ring offsets must be 1-D with at least one entry");
  return {points, offsets};
}

}  // namespace

void bind_raster(py::module_& parent) {
  py::module_ m =
      parent.def_submodule("raster", "2D rasterization: lines, conics, polygons and fills (shapekit.raster).");
  m.def(
      "line_pixels",
      [](std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const std::string& algorithm) {
        return pixels_to_numpy(without_gil([&] { return line_pixels(algorithm, x0, y0, x1, y1, nullptr); }));
      },
      py::arg("x0"), py::arg("y0"), py::arg("x1"), py::arg("y1"), py::arg("algorithm"),
      "Every (x, y) pixel of the line, unclipped.");
  m.def(
      "draw_line",
      [](py::array image, std::int64_t x0, std::int64_t y0, std::int64_t x1, std::int64_t y1, const py::array& color,
         const std::string& algorithm) {
        return pixels_to_numpy(with_image(image, color, [&](auto view, auto c) {
          return without_gil([&] {
            const Bounds b = view.bounds();
            Pixels p = line_pixels(algorithm, x0, y0, x1, y1, &b);
            paint_pixels(view, p, c);
            return p;
          });
        }));
      },
      py::arg("image"), py::arg("x0"), py::arg("y0"), py::arg("x1"), py::arg("y1"), py::arg("color"),
      py::arg("algorithm"), "Draws a line; returns the (x, y) pixels painted.");
  m.def(
      "draw_lines",
      [](py::array image, const Int64Array& segments, const py::array& color, const std::string& algorithm) {
        if (segments.ndim() != 2 || segments.shape(1) != 4)
          throw InvalidInput("segments must have shape (n, 4): x0, y0, x1, y1");
        return with_image(image, color, [&](auto view, auto c) {
          return without_gil([&] {
            const Bounds b = view.bounds();
            const std::int64_t* s = segments.data();
            std::int64_t painted = 0;
            const bool bresenham = algorithm == "bresenham";
            if (!bresenham) line_pixels(algorithm, 0, 0, 0, 0, nullptr);  // names a bad algorithm
            Pixels p;
            for (py::ssize_t i = 0; i < segments.shape(0); ++i, s += 4) {
              p.clear();
              if (bresenham)
                bresenham_line_into(s[0], s[1], s[2], s[3], &b, p);
              else
                dda_line_into(s[0], s[1], s[2], s[3], &b, p);
              paint_pixels(view, p, c);
              painted += static_cast<std::int64_t>(p.size() / 2);
            }
            return painted;
          });
        });
      },
      py::arg("image"), py::arg("segments"), py::arg("color"), py::arg("algorithm"),
      "Draws n lines; returns the number of pixels painted (with repeats).");
  m.def(
      "wu_line",
      [](py::array image, double x0, double y0, double x1, double y1, const py::array& color,
         const std::vector<double>& color_values) {
        return with_image(image, color, [&](auto view, auto) {
          if (static_cast<std::int64_t>(color_values.size()) != view.channels) throw InvalidInput("colour size");
          WeightedPixels wp = without_gil([&] {
            WeightedPixels w = wu_line(x0, y0, x1, y1, view.bounds());
            blend_pixels(view, w, color_values.data());
            return w;
          });
          return py::make_tuple(pixels_to_numpy(std::move(wp.pixels)), to_numpy(std::move(wp.weights)));
        });
      },
      py::arg("image"), py::arg("x0"), py::arg("y0"), py::arg("x1"), py::arg("y1"), py::arg("color"),
      py::arg("color_values"), "Blends Wu's anti-aliased line; returns ((n, 2) pixels, (n,) weights).");
  m.def(
      "conic_pixels",
      [](std::int64_t xc, std::int64_t yc, std::int64_t rx, std::int64_t ry, bool circle) {
        return pixels_to_numpy(without_gil(
            [&] { return circle ? circle_outline(xc, yc, rx, nullptr) : ellipse_outline(xc, yc, rx, ry, nullptr); }));
      },
      py::arg("xc"), py::arg("yc"), py::arg("rx"), py::arg("ry"), py::arg("circle"),
      "Every (x, y) outline pixel of a midpoint circle (rx = radius) or ellipse, unclipped.");
  m.def(
      "draw_conic",
      [](py::array image, std::int64_t xc, std::int64_t yc, std::int64_t rx, std::int64_t ry, bool circle, bool filled,
         const py::array& color) {
        return with_image(image, color, [&](auto view, auto c) -> py::object {
          if (filled) {
            auto spans = without_gil([&] {
              auto s = circle ? circle_spans(xc, yc, rx, view.bounds()) : ellipse_spans(xc, yc, rx, ry, view.bounds());
              paint_spans(view, s, c);
              return s;
            });
            return spans_to_numpy(std::move(spans));
          }
          auto pixels = without_gil([&] {
            const Bounds b = view.bounds();
            Pixels p = circle ? circle_outline(xc, yc, rx, &b) : ellipse_outline(xc, yc, rx, ry, &b);
            paint_pixels(view, p, c);
            return p;
          });
          return pixels_to_numpy(std::move(pixels));
        });
      },
      py::arg("image"), py::arg("xc"), py::arg("yc"), py::arg("rx"), py::arg("ry"), py::arg("circle"),
      py::arg("filled"), py::arg("color"),
      "Draws a midpoint circle or ellipse; returns the outline pixels (n, 2) or the filled spans (n, 3): y, x0, x1.");
  m.def(
      "polygon_spans",
      [](std::int64_t height, std::int64_t width, const PointArray& points, const Int64Array& offsets,
         const std::string& rule) {
        const PolygonInput in = polygon_input(points, offsets);
        if (height <= 0 || width <= 0) throw InvalidInput("image size must be positive");
        const FillRule r = fill_rule(rule);
        return spans_to_numpy(without_gil([&] {
          return polygon_spans(in.points.data(), in.points.shape(0), in.offsets.data(), in.offsets.size() - 1, r,
                               Bounds{width, height});
        }));
      },
      py::arg("height"), py::arg("width"), py::arg("points"), py::arg("offsets"), py::arg("rule"),
      "Scan-line spans (n, 3): y, x0, x1 of the polygon's pixels in an image of the given size.");
  m.def(
      "draw_polygon",
      [](py::array image, const PointArray& points, const Int64Array& offsets, const std::string& rule,
         const py::array& color) {
        const PolygonInput in = polygon_input(points, offsets);
        const FillRule r = fill_rule(rule);
        return with_image(image, color, [&](auto view, auto c) {
          return without_gil([&] {
            const auto spans = polygon_spans(in.points.data(), in.points.shape(0), in.offsets.data(),
                                             in.offsets.size() - 1, r, view.bounds());
            paint_spans(view, spans, c);
            std::int64_t n = 0;
            for (const Span& s : spans) n += s.x1 - s.x0 + 1;
            return n;
          });
        });
      },
      py::arg("image"), py::arg("points"), py::arg("offsets"), py::arg("rule"), py::arg("color"),
      "Scan-line fills the polygon; returns the number of pixels painted.");
  m.def(
      "fill",
      [](py::array image, std::int64_t seed_x, std::int64_t seed_y, const py::array& color, int connectivity,
         const std::string& method, py::object boundary, bool paint) {
        if (connectivity != 4 && connectivity != 8)
          throw InvalidInput("connectivity must be 4 or 8, got " + std::to_string(connectivity));
        if (method != "span" && method != "queue")
          throw InvalidInput("fill method must be 'span' or 'queue', got '" + method + "'");
        const Connectivity conn = connectivity == 4 ? Connectivity::Four : Connectivity::Eight;
        const FillMethod fm = method == "span" ? FillMethod::Span : FillMethod::Queue;
        py::array boundary_color;
        if (!boundary.is_none()) boundary_color = boundary.cast<py::array>();
        return with_image(image, color, [&](auto view, auto c) {
          using T = std::remove_const_t<std::remove_pointer_t<decltype(c)>>;
          if (!boundary.is_none() &&
              (boundary_color.size() != view.channels || !boundary_color.dtype().is(image.dtype())))
            throw InvalidInput("boundary colour must have one value per channel in the image's dtype");
          const T* edge = boundary.is_none() ? nullptr : static_cast<const T*>(boundary_color.data());
          std::vector<std::uint8_t> mask;
          const std::int64_t n = without_gil([&] {
            const Bounds b = view.bounds();
            std::int64_t count = 0;
            // One pass over the image marks the candidate pixels (a tight loop, one byte each),
            // so the fill itself tests a byte per pixel whatever the dtype and channel count.
            std::vector<std::uint8_t> candidate(static_cast<std::size_t>(b.width * b.height));
            const std::int64_t C = view.channels;
            if (edge) {
              // Boundary fill: stops at the boundary colour and, as the classic test does, at the fill colour.
              for (std::int64_t i = 0; i < b.width * b.height; ++i) {
                const T* p = view.data + i * C;
                candidate[i] = !same_color(p, edge, C) && !same_color(p, c, C);
              }
            } else if (b.inside(seed_x, seed_y)) {
              std::unique_ptr<T[]> target(new T[C]);  // not std::vector: bool images
              std::copy(view.at(seed_x, seed_y), view.at(seed_x, seed_y) + C, target.get());
              if (C == 1) {
                const T t = target[0];
                for (std::int64_t i = 0; i < b.width * b.height; ++i) candidate[i] = view.data[i] == t;
              } else {
                for (std::int64_t i = 0; i < b.width * b.height; ++i)
                  candidate[i] = same_color(view.data + i * C, target.get(), C);
              }
            }
            const std::uint8_t* cand = candidate.data();
            const std::int64_t W = b.width;
            count = fill_region(
                b, seed_x, seed_y, conn, fm, [cand, W](std::int64_t x, std::int64_t y) { return cand[y * W + x] != 0; },
                mask);
            if (paint)
              for (std::int64_t i = 0; i < b.width * b.height; ++i)
                if (mask[i]) std::copy(c, c + view.channels, view.data + i * view.channels);
            return count;
          });
          const py::ssize_t H = view.height, W = view.width;
          return py::make_tuple(n, to_numpy(std::move(mask), {H, W}));
        });
      },
      py::arg("image"), py::arg("seed_x"), py::arg("seed_y"), py::arg("color"), py::arg("connectivity"),
      py::arg("method"), py::arg("boundary"), py::arg("paint"),
      "Flood fill (boundary None) or boundary fill from a seed; returns (count, (H, W) uint8 mask).");
}

}  // namespace shapekit::bindings
