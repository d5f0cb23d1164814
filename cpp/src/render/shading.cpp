// Phong/Blinn shading of pixels and points (see shading.hpp).
#include "shapekit/shading.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "shapekit/error.hpp"

namespace shapekit::render {

namespace {
inline double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline void normalize(double* v) {
  const double len = std::max(std::sqrt(dot(v, v)), 1e-300);
  v[0] /= len, v[1] /= len, v[2] /= len;
}
}  // namespace

void Shading::shade(const double n[3], const double p[3], const double base[3], const std::uint8_t* visible,
                    double out[3]) const {
  for (int c = 0; c < 3; ++c) out[c] = ambient * base[c];
  double V[3];
  if (orthographic) {
    V[0] = -forward[0], V[1] = -forward[1], V[2] = -forward[2];
  } else {
    V[0] = eye[0] - p[0], V[1] = eye[1] - p[1], V[2] = eye[2] - p[2];
  }
  normalize(V);
  for (std::size_t l = 0; l < lights.size(); ++l) {
    const Light& light = lights[l];
    if (visible && !visible[l]) continue;
    double L[3];
    if (light.point) {
      L[0] = light.vec[0] - p[0], L[1] = light.vec[1] - p[1], L[2] = light.vec[2] - p[2];
      const double len = std::sqrt(dot(L, L));
      const double inv = len > 0 ? 1.0 / len : 1.0;
      L[0] *= inv, L[1] *= inv, L[2] *= inv;
    } else {
      L[0] = light.vec[0], L[1] = light.vec[1], L[2] = light.vec[2];
    }
    const double ndl = dot(n, L);
    const double lit = std::max(ndl, 0.0);
    double spec = 0.0;
    if (specular != 0.0 && ndl > 0) {
      double s_dot;
      if (reflection) {
        const double R[3] = {2 * ndl * n[0] - L[0], 2 * ndl * n[1] - L[1], 2 * ndl * n[2] - L[2]};
        s_dot = dot(R, V);
      } else {
        double H[3] = {L[0] + V[0], L[1] + V[1], L[2] + V[2]};
        normalize(H);
        s_dot = dot(n, H);
      }
      spec = specular * std::pow(std::max(s_dot, 0.0), shininess);
    }
    for (int c = 0; c < 3; ++c) out[c] += (diffuse * base[c] * lit + spec) * light.rgb[c];
  }
}

void shade_points(const Shading& s, std::size_t n, const double* normals, const double* points, const double* base,
                  std::size_t base_stride, const std::uint8_t* visibility, double* rgb) {
  const std::size_t n_lights = s.lights.size();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    std::vector<std::uint8_t> vis(n_lights);
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (visibility)
        for (std::size_t l = 0; l < n_lights; ++l) vis[l] = visibility[l * n + i];
      s.shade(normals + 3 * i, points + 3 * i, base + base_stride * i, visibility ? vis.data() : nullptr, rgb + 3 * i);
    }
  });
}

namespace {
// The flat colour of face f, lit at its centroid (corner sums in corner order / corner count).
void flat_colour(const Shading& s, const FlatFaces& flat, std::size_t f, double c[3]) {
  double centre[3] = {0, 0, 0}, base[3] = {0, 0, 0};
  const Index begin = flat.offsets[f], end = flat.offsets[f + 1];
  if (begin < 0 || end < begin || std::size_t(end) > flat.n_indices)
    throw InvalidInput("flat shading: face " + std::to_string(f) + " has invalid corner offsets");
  for (Index i = begin; i < end; ++i) {
    const Index v = flat.indices[i];
    if (v < 0 || std::size_t(v) >= flat.n_vertices)
      throw InvalidInput("flat shading: face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                         " out of range");
    for (int d = 0; d < 3; ++d) {
      centre[d] += flat.vertices[3 * std::size_t(v) + d];
      base[d] += flat.vertex_base[flat.base_stride * std::size_t(v) + d];
    }
  }
  const double corners = double(std::max<Index>(end - begin, 1));
  for (int d = 0; d < 3; ++d) centre[d] /= corners, base[d] /= corners;
  if (!flat.base_stride)
    for (int d = 0; d < 3; ++d) base[d] = flat.vertex_base[d];
  s.shade(flat.face_normals + 3 * f, centre, base, nullptr, c);
}
}  // namespace

void shade_image(const Shading& s, ShadingMode mode, std::size_t n_pixels, const Index* face, const float* attributes,
                 std::size_t k, const FlatFaces& flat, const double background[3], std::uint8_t* rgb8, float* rgbf) {
  if (mode == ShadingMode::kGouraud && k < 3) throw InvalidInput("Gouraud shading needs 3 colour attributes per pixel");
  if (mode == ShadingMode::kPhong && k < 9)
    throw InvalidInput("Phong shading needs 9 attributes per pixel (normal, position, base colour)");
  // Flat: each face that shows is shaded once (a face covers many pixels, and a million-face
  // mesh shows only part of its faces), then the pixels gather their face's colour.
  std::vector<std::atomic<std::uint8_t>> shown(mode == ShadingMode::kFlat ? flat.n_faces : 0);
  std::vector<float> face_rgb;
  if (mode == ShadingMode::kFlat) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_pixels, 16384),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t p = r.begin(); p != r.end(); ++p) {
                          const Index f = face[p];
                          if (f < 0) continue;
                          if (std::size_t(f) >= flat.n_faces)
                            throw InvalidInput("face id " + std::to_string(f) + " out of range (" +
                                               std::to_string(flat.n_faces) + " faces)");
                          shown[std::size_t(f)].store(1, std::memory_order_relaxed);
                        }
                      });
    face_rgb.resize(3 * flat.n_faces);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, flat.n_faces, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t f = r.begin(); f != r.end(); ++f) {
                          if (!shown[f].load(std::memory_order_relaxed)) continue;
                          double c[3];
                          flat_colour(s, flat, f, c);
                          for (int i = 0; i < 3; ++i) face_rgb[3 * f + i] = float(std::clamp(c[i], 0.0, 1.0));
                        }
                      });
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_pixels, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t p = r.begin(); p != r.end(); ++p) {
      double c[3];
      const Index f = face[p];
      if (f < 0) {
        c[0] = background[0], c[1] = background[1], c[2] = background[2];
      } else if (mode == ShadingMode::kFlat) {
        const float* fc = &face_rgb[3 * std::size_t(f)];
        c[0] = fc[0], c[1] = fc[1], c[2] = fc[2];
      } else if (mode == ShadingMode::kGouraud) {
        const float* a = attributes + p * k;
        c[0] = a[0], c[1] = a[1], c[2] = a[2];
      } else {
        const float* a = attributes + p * k;
        double n[3] = {a[0], a[1], a[2]}, q[3] = {a[3], a[4], a[5]}, b[3] = {a[6], a[7], a[8]};
        normalize(n);
        s.shade(n, q, b, nullptr, c);
      }
      for (int i = 0; i < 3; ++i) {
        const double v = std::clamp(c[i], 0.0, 1.0);
        if (rgb8) rgb8[3 * p + i] = static_cast<std::uint8_t>(std::floor(v * 255.0 + 0.5));
        if (rgbf) rgbf[3 * p + i] = static_cast<float>(v);
      }
    }
  });
}

}  // namespace shapekit::render
