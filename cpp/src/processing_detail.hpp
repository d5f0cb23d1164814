#pragma once
// Internal to the processing area (not installed): what its sources share. decimation.cpp checks
// the targets against the topology and hands them to our quadric decimator
// (quadric_decimation.cpp) or to OpenMesh's decimaters (openmesh_decimation.cpp); smoothing.cpp
// stands alone.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "shapekit/error.hpp"
#include "shapekit/processing.hpp"

namespace shapekit::processing::detail {

// Throws InvalidInput naming the first face that is not a triangle. O(F).
inline void require_triangles(const HalfEdgeMesh& mesh, const char* what) {
  const Csr& faces = mesh.faces();
  for (std::size_t f = 0; f < faces.n_rows(); ++f) {
    const Index corners = faces.offsets[f + 1] - faces.offsets[f];
    if (corners != 3)
      throw InvalidInput(std::string(what) + " needs triangles, but face " + std::to_string(f) + " has " +
                         std::to_string(corners) + " corners (triangulate first)");
  }
}

// Our Garland-Heckbert edge collapses on flat arrays (quadric_decimation.cpp). Set-up O(V log V +
// F) (a Morton renumbering, face lists, quadrics and the candidate heap); run() to decreasing
// targets, O(F log F) over all of them; snapshot() the live mesh, O(V + F). The mesh must outlive
// it (snapshot() reads the input points).
class QuadricDecimation {
 public:
  QuadricDecimation(const HalfEdgeMesh& mesh, const DecimateOptions& options);
  ~QuadricDecimation();
  QuadricDecimation(const QuadricDecimation&) = delete;
  QuadricDecimation& operator=(const QuadricDecimation&) = delete;
  // Collapses down to `target` faces (or as far as legal collapses and max_error allow); returns
  // whether the target was met.
  bool run(std::size_t target);
  // Progress reports (shapekit/interrupt.hpp) count the faces removed from `from` down to `to`.
  void set_progress(std::size_t from, std::size_t to);
  DecimatedLevel snapshot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// OpenMesh's DecimaterT (DecimaterKind::Heap) or McDecimaterT (MultipleChoice) through the
// targets, which decimate_levels has checked (openmesh_decimation.cpp). O(F log F) for the heap.
std::vector<DecimatedLevel> openmesh_decimate_levels(const HalfEdgeMesh& mesh,
                                                     const std::vector<std::size_t>& face_targets,
                                                     const DecimateOptions& options);

}  // namespace shapekit::processing::detail
