#pragma once
// Array types shared by every area: polygons and adjacency are stored in compressed sparse
// row (CSR) form, the layout numpy callers hand over without a copy.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace shapekit {

using Index = std::int32_t;  // vertex, face, edge and half-edge indices

// Row r holds indices[offsets[r] .. offsets[r + 1]); offsets has n_rows + 1 entries.
struct Csr {
  std::vector<Index> offsets{0};
  std::vector<Index> indices;

  std::size_t n_rows() const { return offsets.size() - 1; }
};

// A borrowed, read-only polygon list in CSR form (face f's corners are
// indices[offsets[f] .. offsets[f + 1]) in winding order).
struct FaceListView {
  const Index* offsets = nullptr;
  const Index* indices = nullptr;
  std::size_t n_faces = 0;

  FaceListView() = default;
  FaceListView(const Index* offsets_, const Index* indices_, std::size_t n_faces_)
      : offsets(offsets_), indices(indices_), n_faces(n_faces_) {}
  explicit FaceListView(const Csr& csr)
      : offsets(csr.offsets.data()), indices(csr.indices.data()), n_faces(csr.n_rows()) {}

  std::size_t n_corners() const { return n_faces ? static_cast<std::size_t>(offsets[n_faces]) : 0; }
  Index size(std::size_t f) const { return offsets[f + 1] - offsets[f]; }
  // The corner after corner c of face f, wrapping around the polygon.
  Index next_corner(std::size_t f, Index c) const { return c + 1 == offsets[f + 1] ? offsets[f] : c + 1; }
};

// Checks offsets (start at 0, every face has >= 3 corners) and that every index is in
// [0, n_vertices). Throws InvalidInput naming the first offending face and corner.
void validate_faces(FaceListView faces, std::size_t n_vertices);

// Checks that every coordinate is finite. Throws InvalidInput naming the first bad vertex.
void validate_points(const double* xyz, std::size_t n_vertices);

// Checks that every value of an x-major dense dims[0] x dims[1] x dims[2] array is finite.
// Throws InvalidInput naming the [x, y, z] index of the first bad value.
void validate_dense(const float* values, const std::array<std::int64_t, 3>& dims);

}  // namespace shapekit
