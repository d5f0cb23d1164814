#pragma once
// Subdivision surfaces on OpenSubdiv Far: uniform refinement (Catmull-Clark, Loop, bilinear)
// with creases, corners, holes and face-varying data, exact limit positions and tangents of the
// refined vertices, and limit evaluation at arbitrary (face, u, v) through a patch table.
// Everything is computed in double precision (PrimvarRefinerReal<double>, double patches).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {

enum class SubdivisionScheme { CatmullClark, Loop, Bilinear };
enum class BoundaryRule { None, EdgeOnly, EdgeAndCorner };
// OpenSubdiv's face-varying linear interpolation (Sdc::Options::FVarLinearInterpolation).
enum class FaceVaryingRule { None, CornersOnly, CornersPlus1, CornersPlus2, Boundaries, All };
enum class TriangleRule { Catmark, Smooth };
enum class CreaseMethod { Uniform, Chaikin };

struct SubdivisionOptions {
  SubdivisionScheme scheme = SubdivisionScheme::CatmullClark;
  int levels = 1;
  BoundaryRule boundary = BoundaryRule::EdgeAndCorner;
  FaceVaryingRule face_varying = FaceVaryingRule::CornersPlus1;
  TriangleRule triangle_rule = TriangleRule::Catmark;
  CreaseMethod crease_method = CreaseMethod::Uniform;
  // Borrowed tags: crease edges (2 vertices each) with sharpness, corner vertices with sharpness,
  // hole faces. Sharpness >= 10 is infinitely sharp (OpenSubdiv's SHARPNESS_INFINITE).
  const Index* crease_vertices = nullptr;
  const float* crease_sharpness = nullptr;
  std::size_t n_creases = 0;
  const Index* corner_vertices = nullptr;
  const float* corner_sharpness = nullptr;
  std::size_t n_corners = 0;
  const Index* holes = nullptr;
  std::size_t n_holes = 0;
};

// Borrowed control mesh and the data that follows the refinement.
struct SubdivisionInput {
  const double* points = nullptr;  // n_vertices x 3
  std::size_t n_vertices = 0;
  FaceListView faces;
  // Optional per-vertex data, n_vertices x vertex_width (interpolated like the positions).
  const double* vertex_data = nullptr;
  std::size_t vertex_width = 0;
  // Optional face-varying channel: one value index per face corner into fvar_values
  // (n_fvar_values x fvar_width).
  const Index* fvar_indices = nullptr;
  const double* fvar_values = nullptr;
  std::size_t n_fvar_values = 0;
  std::size_t fvar_width = 0;
};

struct SubdivisionResult {
  Csr faces;                        // the last level's faces (hole faces dropped)
  std::vector<double> points;       // n x 3
  std::vector<double> vertex_data;  // n x vertex_width
  std::vector<Index> fvar_indices;  // per corner of `faces`
  std::vector<double> fvar_values;  // n_values x fvar_width
  // Exact limit positions and the two limit tangents of the refined vertices (only filled by
  // subdivide_limit); n x 3 each.
  std::vector<double> limit_points, limit_du, limit_dv;
};

// The number of faces `levels` levels of uniform refinement produce (before holes are dropped).
std::size_t estimate_subdivided_faces(FaceListView faces, SubdivisionScheme scheme, int levels);

// Uniform refinement to options.levels. Throws InvalidInput for bad options, a bad mesh, or
// topology OpenSubdiv refuses (with OpenSubdiv's own message).
SubdivisionResult subdivide(const SubdivisionInput& input, const SubdivisionOptions& options);

// As subdivide(), and also the exact limit positions and tangents of the refined vertices.
SubdivisionResult subdivide_limit(const SubdivisionInput& input, const SubdivisionOptions& options);

struct LimitEvaluation {
  std::vector<double> points, du, dv;  // n_queries x 3; NaN where the location has no patch (holes)
};

// The limit surface (and its two parametric derivatives) at base face `faces[i]`, parameters
// (uv[2i], uv[2i+1]) in [0, 1]^2 (quads: u along corner 0 -> 1, v along corner 0 -> 3;
// triangles: barycentric-style u, v with u + v <= 1). Loop needs triangles. Catmull-Clark and
// bilinear take quads directly and any other n-gon through its n corner sub-quads (OpenSubdiv's
// ptex faces): subfaces[i] = k names the quad at corner k, with (0, 0) at corner k, u towards
// the midpoint of edge k -> k+1, v towards that of edge k-1 -> k and (1, 1) at the face centre
// (subfaces may be null when every queried face is a quad). Feature-adaptive refinement to
// isolation_level and a double-precision patch table with Gregory end caps; queries threaded.
LimitEvaluation evaluate_limit(const SubdivisionInput& input, const SubdivisionOptions& options, const Index* faces,
                               const Index* subfaces, const double* uv, std::size_t n_queries, int isolation_level = 6);

// Schemes outside OpenSubdiv, on triangle meshes unless noted; positions only (vertex data
// and face-varying data are not carried):
//   midpoint   linear 1-to-4 split of triangles at the edge midpoints (our own)
//   sqrt3      Kobbelt's sqrt(3) subdivision (OpenMesh Sqrt3T; two steps triple the face count
//              twice and rotate the mesh back)
//   butterfly  Zorin, Schroeder & Sweldens' modified butterfly, interpolating (OpenMesh
//              ModifiedButterflyT)
//   doo-sabin  Doo & Sabin's dual scheme on any polygon mesh, on the half-edge mesh (our own):
//              a corner point per face corner with the Doo-Sabin weights, then F-, E- and
//              V-faces; boundary edges and boundary vertices make no E- or V-face, so open
//              boundaries recede (as in the original scheme without boundary rules).
// Throws InvalidInput for non-triangles (except doo-sabin) and for input the half-edge mesh
// cannot hold as given (non-manifold).
enum class ExtraScheme { Midpoint, Sqrt3, Butterfly, DooSabin };
SubdivisionResult subdivide_extra(const double* points, std::size_t n_vertices, FaceListView faces, ExtraScheme scheme,
                                  int levels);

}  // namespace shapekit
