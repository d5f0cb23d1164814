#pragma once
// The half-edge polygon mesh: OpenMesh's PolyMesh with double-precision points, built from CSR
// arrays. Input the half-edge structure cannot hold (an edge with three or more faces, two faces
// wound against each other across an edge, two fans meeting at one vertex, a face repeating a
// vertex) is made representable by giving the offending corners their own vertex copies; the
// SplitReport says exactly which. Nothing is ever dropped: face f of the input is face f here.
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <vector>

#include "shapekit/mesh_arrays.hpp"
#include "shapekit/types.hpp"

namespace shapekit {

struct MeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<MeshTraits>;

struct EdgeIncidence;

enum class NonManifoldPolicy { Split, Raise };

// What the builder changed to fit the input into the half-edge structure.
struct SplitReport {
  // Vertex n_stored_vertices + i copies stored vertex source_vertex[i].
  std::vector<Index> source_vertex;
  // Stored edges (lo, hi pairs, flattened) that could not be shared by their faces: edges with
  // more than two faces and edges whose two faces run along them in the same direction.
  std::vector<Index> cut_edges;
  // Faces given a private copy of every corner vertex: faces that repeat a vertex, and faces
  // still joined around both ends of a bad edge after the split (a Moebius seam, say).
  std::vector<Index> detached_faces;

  bool empty() const { return source_vertex.empty(); }
};

// Which builder may run. Auto tries the direct manifold builder first and falls back to the
// general (splitting) one; General always runs the latter (to check that both agree).
enum class BuildPath { Auto, General };

// Whether the constructor validates its input (validate_mesh) or trusts a caller that already did.
enum class InputCheck { Validate, Trusted };

class HalfEdgeMesh {
 public:
  // points: n_vertices x 3 doubles (row-major). Throws InvalidInput for bad indices or
  // non-finite points, NonManifoldError under NonManifoldPolicy::Raise if a split is needed.
  // Input that needs no split is built directly, O(V + C) in parallel; anything else (or
  // BuildPath::General) by the splitting builder, which gives the same mesh where both apply.
  HalfEdgeMesh(const double* points, std::size_t n_vertices, FaceListView faces,
               NonManifoldPolicy policy = NonManifoldPolicy::Split, BuildPath path = BuildPath::Auto,
               InputCheck check = InputCheck::Validate);

  const PolyMesh& polymesh() const { return mesh_; }
  PolyMesh& polymesh() { return mesh_; }
  std::size_t n_vertices() const { return mesh_.n_vertices(); }
  std::size_t n_faces() const { return mesh_.n_faces(); }
  std::size_t n_edges() const { return mesh_.n_edges(); }
  std::size_t n_halfedges() const { return mesh_.n_halfedges(); }
  std::size_t n_stored_vertices() const { return n_stored_vertices_; }
  const SplitReport& split_report() const { return split_; }
  // Whether the direct manifold builder made this mesh (the general builder otherwise).
  bool built_directly() const { return built_directly_; }

  // Contiguous n_vertices x 3 doubles: OpenMesh's own point storage (null without vertices:
  // OpenMesh's points() is then a null Point*, which must not be dereferenced).
  double* points() { return mesh_.n_vertices() ? const_cast<double*>(mesh_.points()->data()) : nullptr; }
  const double* points() const { return mesh_.n_vertices() ? mesh_.points()->data() : nullptr; }
  // Overwrites every point from n_vertices x 3 doubles (the arrays a Mesh edits in place).
  void set_points(const double* points);

  // The faces of the half-edge mesh, and the same faces in the caller's (stored) numbering.
  const Csr& faces() const { return faces_; }
  Csr stored_faces() const;
  // The stored vertex each half-edge-mesh vertex stands for (identity unless split).
  Index stored_vertex(Index v) const;

  // Half-edge arrays, one entry per half-edge h (h and h ^ 1 are opposite; edge = h / 2).
  struct HalfedgeArrays {
    std::vector<Index> to_vertex, from_vertex, next, prev, face;  // face is -1 on the boundary
  };
  HalfedgeArrays halfedge_arrays() const;
  std::vector<Index> edge_vertices() const;             // 2 per edge: from, to of halfedge 2e
  std::vector<Index> edge_faces() const;                // 2 per edge, -1 where absent
  Csr face_edges() const;                               // the face table: face -> its edges
  std::vector<Index> vertex_outgoing_halfedge() const;  // -1 for isolated vertices

  // Adjacency in CSR form. Rings are in OpenMesh's circulation order (counter-clockwise
  // around the vertex for outward-facing meshes); O(sum of valences).
  Csr vertex_vertices() const;
  Csr vertex_faces() const;
  Csr face_faces() const;            // faces across each edge, in winding order
  Csr vertex_ring(int rings) const;  // every vertex within `rings` edges, by BFS layer
  std::vector<Index> valence() const;

 private:
  bool build_manifold(const double* points, FaceListView faces);
  void build_connectivity(const double* points, FaceListView faces, const std::vector<Index>& corner_vertex,
                          const EdgeIncidence& incidence);

  PolyMesh mesh_;
  std::size_t n_stored_vertices_ = 0;
  SplitReport split_;
  Csr faces_;
  bool built_directly_ = false;
};

}  // namespace shapekit
