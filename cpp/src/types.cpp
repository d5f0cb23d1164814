#include "shapekit/types.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "shapekit/error.hpp"

namespace shapekit {

void validate_faces(FaceListView faces, std::size_t n_vertices) {
  if (faces.n_faces == 0) return;
  if (faces.offsets[0] != 0)
    throw InvalidInput("face offsets must start at 0, got " + std::to_string(faces.offsets[0]));
  // Branch-free passes the compiler vectorises; the face-by-face loop below only runs to name
  // the first face that is wrong.
  bool ok = true;
  for (std::size_t f = 0; f < faces.n_faces; ++f) ok &= faces.offsets[f + 1] - faces.offsets[f] >= 3;
  using Unsigned = std::make_unsigned_t<Index>;
  const Unsigned n = static_cast<Unsigned>(std::min<std::size_t>(n_vertices, std::numeric_limits<Unsigned>::max()));
  for (Index c = 0; c < faces.offsets[faces.n_faces]; ++c) ok &= static_cast<Unsigned>(faces.indices[c]) < n;
  if (ok) return;
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const Index k = faces.size(f);
    if (k < 3)
      throw InvalidInput("face " + std::to_string(f) + " has " + std::to_string(k) +
                         " corners; a face needs at least 3");
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
      const Index v = faces.indices[c];
      if (v < 0 || static_cast<std::size_t>(v) >= n_vertices)
        throw InvalidInput("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                           " but there are only " + std::to_string(n_vertices) + " vertices");
    }
  }
}

void validate_points(const double* xyz, std::size_t n_vertices) {
  for (std::size_t i = 0; i < 3 * n_vertices; ++i)
    if (!std::isfinite(xyz[i]))
      throw InvalidInput("vertex " + std::to_string(i / 3) + " has a non-finite coordinate " + std::to_string(xyz[i]));
}

void validate_dense(const float* values, const std::array<std::int64_t, 3>& dims) {
  const std::size_t n = std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]);
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(values[i])) {
      const std::size_t x = i / std::size_t(dims[1] * dims[2]), y = (i / std::size_t(dims[2])) % std::size_t(dims[1]),
                        z = i % std::size_t(dims[2]);
      throw InvalidInput("the dense array holds a non-finite value at [" + std::to_string(x) + ", " +
                         std::to_string(y) + ", " + std::to_string(z) + "]");
    }
}

}  // namespace shapekit
