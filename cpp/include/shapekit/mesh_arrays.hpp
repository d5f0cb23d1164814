#pragma once
// What a polygon mesh computes from its arrays alone (points and CSR faces), without the
// half-edge structure: validation, normals, plane equations, connected components. A mesh is
// held as arrays first; these are the queries that never need OpenMesh.
#include <array>
#include <cstddef>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {

// A mesh borrowed as arrays: n_vertices x 3 row-major doubles and CSR faces.
struct MeshArrays {
  const double* points = nullptr;
  std::size_t n_vertices = 0;
  FaceListView faces;
};

// The one validation of a mesh given as arrays: every coordinate finite, offsets starting at 0
// with at least 3 corners per face, every index in [0, n_vertices). Throws InvalidInput naming
// the first offending vertex or face. O(V + C), parallel.
void validate_mesh(const MeshArrays& mesh);

enum class NormalWeighting { Unweighted, Area, Angle };

// Unit face normals (Newell's method, exact for planar polygons); zero for degenerate faces.
// Each face is measured relative to its first corner and scaled by its own extent, so that
// coordinates near the limits of double (1e300, 1e-300) give the same unit normals as at 1.
// 3 doubles per face; O(C), parallel.
std::vector<double> face_normals(const MeshArrays& mesh);

// Unit vertex normals: the average of the unit normals of the faces around each vertex
// (Unweighted), their area vectors (Area) or unit normals weighted by the corner angle (Angle).
// Zero for isolated vertices. 3 doubles per vertex; O(V + C).
std::vector<double> vertex_normals(const MeshArrays& mesh, NormalWeighting weighting);

// Normals split at creases, one unit normal per face corner (3 doubles each, in CSR corner order):
// the corner of face f at vertex v gets the area-weighted mean of the normals of the faces around
// v (each of its corners at v counted) whose unit normal is within `feature_angle` degrees of f's,
// or f's own unit normal where those weigh nothing. 180 gives the area-weighted vertex normal at
// every corner, 0 the face normals (of faces with distinct normals). Throws InvalidInput for an
// angle outside [0, 180]. O(sum of squared valences), parallel over vertices. `split`, when
// given, is set to whether some corner's normal differs from its vertex's (area-weighted over all
// its faces) by more than 1e-9 in a component: where it is false, the vertex normals would do.
std::vector<double> corner_normals(const MeshArrays& mesh, double feature_angle, bool* split = nullptr);

// Plane equations a x + b y + c z + d = 0 with (a, b, c) the unit face normal and the plane
// through the face's corner centroid; 4 doubles per face.
std::vector<double> face_planes(const MeshArrays& mesh);

// Which faces belong together: faces sharing a vertex (SharedVertex, as the topology report counts
// components) or sharing an edge (SharedEdge). Labels are 0, 1, ... in order of each component's
// first face. O(V + C) for C corners.
// Area, signed volume (the divergence theorem: the sum of p0 . (p1 x p2) / 6 over the fan
// triangles (p0, p1, p2) of every face, the enclosed volume of a closed mesh) and, unless skipped,
// the area-weighted centroid of the fan triangles (zero for a mesh without area). Compensated sums
// over fixed chunks of faces, so the bits do not depend on the thread count. O(C), parallel.
enum class SurfaceCentroid { Compute, Skip };
struct SurfaceMeasures {
  double area = 0, signed_volume = 0;
  std::array<double, 3> centroid{0, 0, 0};
};
SurfaceMeasures surface_measures(const MeshArrays& mesh, SurfaceCentroid centroid = SurfaceCentroid::Compute);

enum class FaceAdjacency { SharedVertex, SharedEdge };
std::vector<Index> face_components(const MeshArrays& mesh, FaceAdjacency adjacency);

// Appends one face to CSR faces: the index of each corner (each element of `corners` converted by
// `index`, by default a cast to Index), then the new end offset. For building a face list from a
// library's own faces (a CGAL surface mesh, an OpenMesh or OpenSubdiv level, triangle arrays).
struct AsIndex {
  template <class T>
  Index operator()(const T& corner) const {
    return static_cast<Index>(corner);
  }
};
template <class Corners, class ToIndex = AsIndex>
void append_face(Csr& faces, const Corners& corners, ToIndex&& index = ToIndex()) {
  for (const auto& corner : corners) faces.indices.push_back(index(corner));
  faces.offsets.push_back(static_cast<Index>(faces.indices.size()));
}

}  // namespace shapekit
