#pragma once
// Snapping nearly coplanar faces of two Boolean operands onto common planes (GPL-3.0-or-later,
// as the rest of this area). Two faces that should lie in one plane rarely do once their
// points are rounded to double (a box and a shifted copy under one rotation: their shared face
// planes end up ulps apart, at a slight angle). An exact Boolean then keeps walls and wedges a
// few 1e-16 thick between them, which no rounding of the result can represent: rounded to
// double they turn into degenerate triangles crossing each other. Moving each such face's
// points onto one exact plane first makes the faces exactly coplanar, which corefinement and
// Nef decide exactly, so the thin walls never arise.
#include <cstddef>
#include <vector>

#include "exact.hpp"

namespace shapekit::csg {

// A point of operand `operand` (0: a, 1: b) to be moved onto the planes of its faces' groups.
struct CoplanarSnap {
  int operand;
  ExactMesh::Vertex_index vertex;
  ExactPoint point;
};

// The snaps that make the nearly coplanar faces of closed triangle meshes a and b exactly
// coplanar. Faces are nearly coplanar when each one's corners lie within the tolerance,
// `relative_tolerance` times the diagonal of the operands' joint box, of the other's plane. Pairs across the operands
// that overlap in their plane by more than the tolerance, and then the nearly coplanar neighbours of those faces within
// each operand, form groups; only faces of flat regions and large faces are considered (see paired_faces). A group
// moves its points if one of its pairs is not exactly coplanar, onto a plane near that of its largest face (short
// coefficients, kPlaneBits): a point in the faces of one such group goes onto its plane, in two onto their line, in
// three onto their common point (the first three with independent normals); a point that would move farther than 4 x
// tolerance stays. Empty when nothing is to move, the common case. O(n) expected for n faces
// (a hash of the faces' planes), plus exact constructions for the moved points only.
std::vector<CoplanarSnap> coplanar_snaps(const ExactMesh& a, const ExactMesh& b, double relative_tolerance);

}  // namespace shapekit::csg
