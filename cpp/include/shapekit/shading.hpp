#pragma once
// Phong reflection, for the renderer's pixels, vertices and ray hits:
//   c = ambient * base + sum over lights of rgb_l * visible_l *
//       (diffuse * base * max(0, N.L) + specular * [N.L > 0] max(0, S)^shininess),
// L the unit vector to the light, V the unit vector to the eye (or -forward for a parallel
// projection), and S = N.H with Blinn's half vector H = normalize(L + V) (the default), or
// Phong's own S = R.V with R = 2 (N.L) N - L, L mirrored about N (reflection = true). The same
// arithmetic as shapekit.reference.rendering.shade.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit::render {

struct Light {
  bool point = false;  // false: directional
  double vec[3];       // directional: unit vector towards the light; point: its position
  double rgb[3];       // colour * intensity
};

struct Shading {
  double ambient = 0.15, diffuse = 0.85, specular = 0.0, shininess = 32.0;
  bool reflection = false;  // true: Phong's (R.V)^n; false: Blinn's (N.H)^n
  bool orthographic = false;
  double eye[3] = {0, 0, 0};
  double forward[3] = {0, 0, -1};
  std::vector<Light> lights;

  // visible: one byte per light (1 lit, 0 shadowed), or null for all lit.
  void shade(const double n[3], const double p[3], const double base[3], const std::uint8_t* visible,
             double out[3]) const;
};

// n points: normals, positions, base colours (base_stride 0: one colour for all), visibility
// (n_lights x n bytes, or null) -> rgb (n x 3). Threaded.
void shade_points(const Shading& s, std::size_t n, const double* normals, const double* points, const double* base,
                  std::size_t base_stride, const std::uint8_t* visibility, double* rgb);

enum class ShadingMode { kFlat, kGouraud, kPhong };

// An image from the rasterizer's buffers (face: H*W ids, -1 empty; attributes: H*W*k):
//  flat: per pixel the face's colour, lit at the face's centroid (the mean of its corners in
//        vertices, a CSR face list offsets / indices) with face_normals (F x 3) and the mean of
//        its corners' vertex_base colours (base_stride 0: one colour) - so every pixel of a
//        face gets the same value, and only faces that show are ever evaluated;
//  gouraud: attributes 0..2 are the interpolated colour;
//  phong: attributes 0..2 the normal (renormalised), 3..5 the position, 6..8 the base colour.
// Colours are clamped to [0, 1]; into rgb8 (H*W*3, rounded) or rgbf (H*W*3 floats), whichever is
// not null. Background where face < 0.
struct FlatFaces {
  const double* face_normals = nullptr;  // F x 3
  std::size_t n_faces = 0;
  const double* vertices = nullptr;  // n x 3
  std::size_t n_vertices = 0;
  const Index* offsets = nullptr;  // F + 1
  const Index* indices = nullptr;
  std::size_t n_indices = 0;
  const double* vertex_base = nullptr;  // n x 3, or one colour when base_stride == 0
  std::size_t base_stride = 0;
};
void shade_image(const Shading& s, ShadingMode mode, std::size_t n_pixels, const Index* face, const float* attributes,
                 std::size_t k, const FlatFaces& flat, const double background[3], std::uint8_t* rgb8, float* rgbf);

}  // namespace shapekit::render
