// OpenMesh's decimaters (DecimaterT, McDecimaterT) with its quadric, normal-flipping, aspect-ratio
// and Hausdorff modules on a TriMesh copy of the input: half-edge collapses, so every surviving
// vertex stays where it was. O(F log F) for the heap decimater.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/McDecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModHausdorffT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <cmath>

#include "processing_detail.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/processing.hpp"

namespace shapekit::processing {

namespace {

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

// The input's connectivity copied kernel to kernel (no add_face searches): a triangulated
// PolyMesh and a TriMesh share OpenMesh's ArrayKernel layout.
void copy_to_trimesh(const HalfEdgeMesh& source, TriMesh& target) {
  static_cast<OpenMesh::ArrayKernel&>(target).assign_connectivity(source.polymesh());
  const double* p = source.points();
  for (std::size_t v = 0; v < source.n_vertices(); ++v)
    target.set_point(TriMesh::VertexHandle(static_cast<int>(v)), OpenMesh::Vec3d(p[3 * v], p[3 * v + 1], p[3 * v + 2]));
}

// Marks edges whose dihedral angle exceeds the threshold, and their vertices, as features.
void mark_features(TriMesh& mesh, double feature_angle_degrees) {
  const double cos_limit = std::cos(feature_angle_degrees * M_PI / 180.0);
  for (const auto e : mesh.edges()) {
    if (mesh.is_boundary(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const auto n0 = mesh.calc_face_normal(mesh.face_handle(h));
    const auto n1 = mesh.calc_face_normal(mesh.opposite_face_handle(h));
    if (OpenMesh::dot(n0, n1) < cos_limit) {
      mesh.status(e).set_feature(true);
      mesh.status(mesh.to_vertex_handle(h)).set_feature(true);
      mesh.status(mesh.from_vertex_handle(h)).set_feature(true);
    }
  }
}

// The decimated mesh after garbage collection (compact numbering); source holds each vertex's
// input index, carried through collections as a vertex property. O(V + F).
DecimatedLevel snapshot(const TriMesh& mesh, OpenMesh::VPropHandleT<Index> source) {
  DecimatedLevel level;
  level.points.reserve(3 * mesh.n_vertices());
  level.source_vertex.reserve(mesh.n_vertices());
  for (const auto v : mesh.vertices()) {
    level.source_vertex.push_back(mesh.property(source, v));
    const auto& p = mesh.point(v);
    level.points.insert(level.points.end(), {p[0], p[1], p[2]});
  }
  level.triangles.reserve(3 * mesh.n_faces());
  for (const auto f : mesh.faces())
    for (const auto v : mesh.fv_range(f)) level.triangles.push_back(v.idx());
  return level;
}

// A binary decimating module that allows every collapse and is asked about each candidate: the
// OpenMesh decimaters' only hook inside decimate_to_faces, so Ctrl-C can stop them.
template <class MeshT>
class ModInterruptT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModInterruptT, MeshT, Interrupt);
  explicit ModInterruptT(MeshT& mesh) : Base(mesh, true) {}
  float collapse_priority(const CollapseInfo&) override {
    if (++calls_ % 1024 == 0) interruption_point();
    return Base::LEGAL_COLLAPSE;
  }
  // Counts the faces each collapse removes, reported as progress towards removing from - to.
  void postprocess_collapse(const CollapseInfo& ci) override {
    removed_ += static_cast<std::size_t>(ci.fl.is_valid()) + static_cast<std::size_t>(ci.fr.is_valid());
    if (from_ > to_ && ++collapses_ % 256 == 0) report_progress(std::min(removed_, from_ - to_), from_ - to_);
  }
  void set_progress(std::size_t from, std::size_t to) {
    from_ = from;
    to_ = to;
  }

 private:
  std::size_t calls_ = 0, collapses_ = 0, removed_ = 0, from_ = 0, to_ = 0;
};

// Decimates towards `target` faces. The multiple-choice decimater samples among all half-edges,
// deleted ones included, and gives up after 20 fruitless rounds, so it runs in halving steps
// with a garbage collection after each; the heap decimater needs one call. Either way the mesh
// is collected on return, so that n_faces() counts live faces again.
template <class Decimater>
void decimate_to(TriMesh& mesh, Decimater& decimater, std::size_t target, bool multiple_choice) {
  while (mesh.n_faces() > target) {
    interruption_point();
    const std::size_t before = mesh.n_faces();
    const std::size_t step = multiple_choice ? std::max(target, before / 2) : target;
    decimater.decimate_to_faces(0, step);
    mesh.garbage_collection();
    if (mesh.n_faces() == before || !multiple_choice) break;  // no legal collapse left
  }
}

template <class Decimater>
std::vector<DecimatedLevel> run_decimater(TriMesh& mesh, Decimater& decimater, const std::vector<std::size_t>& targets,
                                          const DecimateOptions& options, OpenMesh::VPropHandleT<Index> source) {
  typename OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  typename ModInterruptT<TriMesh>::Handle interrupt;
  decimater.add(interrupt);
  typename OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle normal_flipping;
  if (options.max_normal_deviation > 0) {
    decimater.add(normal_flipping);
    decimater.module(normal_flipping).set_max_normal_deviation(options.max_normal_deviation);
  }
  typename OpenMesh::Decimater::ModAspectRatioT<TriMesh>::Handle aspect;
  if (options.min_aspect_ratio > 0) {
    decimater.add(aspect);
    decimater.module(aspect).set_aspect_ratio(static_cast<float>(options.min_aspect_ratio));
    decimater.module(aspect).set_binary(true);
  }
  typename OpenMesh::Decimater::ModHausdorffT<TriMesh>::Handle hausdorff;
  if (options.max_error >= 0) {
    decimater.add(hausdorff);
    decimater.module(hausdorff).set_tolerance(options.max_error);
    decimater.module(hausdorff).set_binary(true);
  }
  if (!decimater.initialize()) throw InvalidInput("OpenMesh's decimater refused the mesh");
  if (!targets.empty())
    decimater.module(interrupt).set_progress(mesh.n_faces(), std::max<std::size_t>(targets.back(), 1));

  std::vector<DecimatedLevel> levels;
  // Quadrics are vertex properties: they survive the garbage collections and carry on from
  // level to level.
  for (const std::size_t target : targets) {
    decimate_to(mesh, decimater, std::max<std::size_t>(target, 1), options.kind == DecimaterKind::MultipleChoice);
    levels.push_back(snapshot(mesh, source));
    levels.back().reached_target = target == 0 || mesh.n_faces() <= target;
  }
  return levels;
}

}  // namespace

std::vector<DecimatedLevel> detail::openmesh_decimate_levels(const HalfEdgeMesh& mesh,
                                                             const std::vector<std::size_t>& face_targets,
                                                             const DecimateOptions& options) {
  TriMesh tri;
  copy_to_trimesh(mesh, tri);
  tri.request_vertex_status();
  tri.request_edge_status();
  tri.request_halfedge_status();
  tri.request_face_status();
  tri.request_face_normals();
  tri.update_face_normals();
  if (options.lock_boundary)
    for (const auto v : tri.vertices())
      if (tri.is_boundary(v)) tri.status(v).set_locked(true);
  if (options.feature_angle >= 0) mark_features(tri, options.feature_angle);
  OpenMesh::VPropHandleT<Index> source;
  tri.add_property(source);
  for (const auto v : tri.vertices()) tri.property(source, v) = v.idx();

  if (options.kind == DecimaterKind::MultipleChoice) {
    OpenMesh::Decimater::McDecimaterT<TriMesh> decimater(tri);
    decimater.set_samples(options.random_samples);
    return run_decimater(tri, decimater, face_targets, options, source);
  }
  OpenMesh::Decimater::DecimaterT<TriMesh> decimater(tri);
  return run_decimater(tri, decimater, face_targets, options, source);
}

}  // namespace shapekit::processing
