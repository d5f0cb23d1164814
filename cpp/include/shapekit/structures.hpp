#pragma once
// The textbook mesh data structures (Botsch et al., Polygon Mesh Processing, ch. 2) as
// conversions from the half-edge mesh: face set (triangle soup), shared vertex (indexed face
// set), extended shared vertex, winged edge, Rossignac's corner table, triangle strips and
// triangle fans, plus the storage OpenMesh itself uses. Every result is in the half-edge
// mesh's numbering (vertices, faces, and edge e = half-edges 2e, 2e + 1), so the arrays are
// interchangeable with the rest of the core.
#include <string>
#include <utility>
#include <vector>

#include "shapekit/mesh.hpp"
#include "shapekit/types.hpp"

namespace shapekit {

// Fan triangulation of every face: face f with corners c0 .. c(k-1) gives the triangles
// (c0, ci, ci+1) for i = 1 .. k-2, in face order. Triangles are vertex indices, 3 per triangle.
struct Triangulation {
  std::vector<Index> triangles;         // 3 per triangle
  std::vector<Index> face_of_triangle;  // the face each triangle comes from
};
Triangulation fan_triangulation(const Csr& faces);

// The face set (STL's representation): 3 corner positions per triangle, 9 doubles each.
// Polygon faces are fan-triangulated (see fan_triangulation); face_of_triangle is then filled,
// and is empty for a triangle mesh (where triangle t is face t).
struct TriangleSoup {
  std::vector<double> corners;          // 9 per triangle
  std::vector<Index> face_of_triangle;  // empty for triangle meshes
};
TriangleSoup triangle_soup(const HalfEdgeMesh& mesh);

// Extended shared vertex: for every corner c of face f (in the faces' CSR layout) the face on
// the other side of the side from corner c + 1 to corner c + 2 (cyclically): in a triangle,
// the side opposite corner c. -1 on the boundary.
std::vector<Index> face_neighbors(const HalfEdgeMesh& mesh);
// Per vertex, the smallest-numbered face using it (-1 for an isolated vertex): the one
// adjacent face the extended shared vertex keeps for each vertex.
std::vector<Index> vertex_first_faces(const HalfEdgeMesh& mesh);

// Baumgart's winged edge with counter-clockwise face traversal. Edge e runs from
// vertex_start = from(2e) to vertex_end = to(2e) (as Mesh.edges); face_left is the face that
// traverses it start -> end (the face of half-edge 2e), face_right the face that traverses it
// end -> start (half-edge 2e + 1). edge_left_prev / edge_left_next are the edges before and
// after e in face_left's counter-clockwise traversal, edge_right_prev / edge_right_next the
// same in face_right's. Where a face is absent (boundary) it and its two wings are -1.
struct WingedEdge {
  enum Column { Start, End, FaceLeft, FaceRight, LeftPrev, LeftNext, RightPrev, RightNext, Width };
  std::vector<Index> edges;        // Width per edge
  std::vector<Index> vertex_edge;  // one edge at each vertex (a boundary one if any), -1 if isolated
  std::vector<Index> face_edge;    // per face: the edge from its corner 0 to its corner 1
};
WingedEdge winged_edge(const HalfEdgeMesh& mesh);

// Guibas and Stolfi's quad-edge: edge e has four quarter-edges q = 4e + r, r = 0..3, each a
// rotation by 90 degrees of the previous (rot(q) = 4e + (r + 1) % 4, sym = rot^2). r = 0 is the
// primal edge from(2e) -> to(2e) (as Mesh.edges), r = 2 its reverse; r = 1 and r = 3 are the
// dual edges, from the face on the right of the primal r = 0 to the one on its left, and back.
// onext[q]: the next quarter-edge counter-clockwise around q's origin (a vertex for even r, a
// face for odd r); data[q]: that origin (vertex index, or face index, -1 for a hole, whose
// boundary loop acts as one face). Then lnext(q) = rot(onext(rot^3(q))) walks a face.
struct QuadEdge {
  std::vector<Index> onext;        // 4 per edge
  std::vector<Index> data;         // 4 per edge
  std::vector<Index> vertex_edge;  // per vertex: a primal quarter-edge leaving it (a boundary one if any), -1 isolated
  std::vector<Index> face_edge;    // per face: the primal quarter-edge from its corner 0 to its corner 1
};
QuadEdge quad_edge(const HalfEdgeMesh& mesh);

// Rossignac's corner table of a triangle mesh: corner c = 3f + k is corner k of face f,
// V[c] its vertex, O[c] the opposite corner (the corner facing c across the edge
// next(c)-prev(c) in the neighbouring triangle), -1 on the boundary.
// next(c) = 3 (c / 3) + (c + 1) % 3. Throws InvalidInput naming the first non-triangle face.
struct CornerTable {
  std::vector<Index> V, O;
};
CornerTable corner_table(const HalfEdgeMesh& mesh);

// OpenMesh's StripifierT on a private copy of the mesh (polygon meshes: on their fan
// triangulation). Each strip s0 s1 s2 ... decodes to the triangles (s(i), s(i+1), s(i+2)) for even
// i and (s(i+1), s(i), s(i+2)) for odd i, skipping degenerate ones (the stripifier repeats the
// first vertex to fix the parity of a strip grown backwards).
Csr triangle_strips(const HalfEdgeMesh& mesh);

// Greedy fan cover: repeatedly take the vertex with the most triangles not yet covered (the
// smallest index on ties) and emit each maximal run of consecutive uncovered triangles around
// it as a fan: centre, then the rim r0 r1 ... rk, decoding to the triangles (centre, ri, ri+1).
// A full ring around an interior vertex closes with rk = r0. Polygon meshes: their fan
// triangulation.
Csr triangle_fans(const HalfEdgeMesh& mesh);

// Quad strips of a quad mesh: a strip r0 r1 r2 r3 ... is a ladder of rungs (r0, r1), (r2, r3),
// ..., quad i being (r(2i), r(2i+1), r(2i+3), r(2i+2)) counter-clockwise (OpenGL's
// GL_QUAD_STRIP order). Greedy: the lowest-numbered quad not yet covered seeds a strip, which
// grows backwards and then forwards across opposite sides while the next face is an uncovered
// quad. Throws InvalidInput naming the first face that is not a quad.
Csr quad_strips(const HalfEdgeMesh& mesh);

// What OpenMesh's ArrayKernel actually stores for this mesh, in bytes: the connectivity
// arrays (sizeof of its Vertex, Edge (= two Halfedges) and Face items times their counts) and
// every property's storage as OpenMesh reports it (the points, and any requested attribute).
struct KernelStorage {
  std::size_t vertex_item = 0, halfedge_item = 0, edge_item = 0, face_item = 0;  // sizeof each item
  std::size_t connectivity_bytes = 0;
  std::vector<std::pair<std::string, std::size_t>> properties;  // name, bytes
  std::size_t total_bytes = 0;
};
KernelStorage kernel_storage(const HalfEdgeMesh& mesh);

}  // namespace shapekit
