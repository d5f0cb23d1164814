// Decimation's entry points: the smallest face count each component's topology allows, the
// checks of the targets against it, and the dispatch to the quadric decimator or OpenMesh's.
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "processing_detail.hpp"
#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/processing.hpp"

namespace shapekit::processing {

namespace {

struct ComponentCounts {
  std::size_t vertices = 0, edges = 0, faces = 0, boundary_vertices = 0, boundary_loops = 0;
};

// A poll for Ctrl-C every 65,536 elements of a pass: the counts run beside the decimator's set-up
// (parallel_invoke waits for both before an interruption propagates), about a second of passes
// over a mesh of millions of faces.
inline void poll(int i) {
  if ((i & 0xFFFF) == 0) interruption_point();
}

// Per connected component (faces joined across edges), the counts Euler's formula needs: faces
// united across every edge (union-find, no circulators), then each edge, vertex and boundary
// loop counted once where it lies. O((V + E + F) alpha).
std::vector<ComponentCounts> component_counts(const PolyMesh& mesh) {
  UnionFind sets(mesh.n_faces());
  auto face_of_edge = [&](int e) -> PolyMesh::FaceHandle {
    const auto h = mesh.halfedge_handle(PolyMesh::EdgeHandle(e), 0);
    const PolyMesh::FaceHandle f = mesh.face_handle(h);
    return f.is_valid() ? f : PolyMesh::FaceHandle(mesh.opposite_face_handle(h));
  };
  for (int e = 0; e < static_cast<int>(mesh.n_edges()); ++e) {
    poll(e);
    const auto h = mesh.halfedge_handle(PolyMesh::EdgeHandle(e), 0);
    const PolyMesh::FaceHandle f0 = mesh.face_handle(h), f1 = mesh.opposite_face_handle(h);
    if (f0.is_valid() && f1.is_valid()) sets.unite(f0.idx(), f1.idx());
  }
  std::vector<Index> component(mesh.n_faces(), -1), root_id(mesh.n_faces(), -1);
  std::vector<ComponentCounts> counts;
  for (int f = 0; f < static_cast<int>(mesh.n_faces()); ++f) {
    poll(f);
    const Index root = sets.find(f);
    if (root_id[root] < 0) {
      root_id[root] = static_cast<Index>(counts.size());
      counts.emplace_back();
    }
    component[f] = root_id[root];
    ++counts[component[f]].faces;
  }
  for (int e = 0; e < static_cast<int>(mesh.n_edges()); ++e) {
    poll(e);
    const auto f = face_of_edge(e);
    if (f.is_valid()) ++counts[component[f.idx()]].edges;
  }
  for (const auto v : mesh.vertices()) {
    poll(v.idx());
    // OpenMesh keeps a boundary vertex's half-edge on the boundary: one look decides both.
    const auto h = mesh.halfedge_handle(v);
    if (!h.is_valid()) continue;  // isolated
    const bool boundary = !mesh.face_handle(h).is_valid();
    const PolyMesh::FaceHandle f = boundary ? PolyMesh::FaceHandle(mesh.opposite_face_handle(h)) : mesh.face_handle(h);
    if (!f.is_valid()) continue;
    ++counts[component[f.idx()]].vertices;
    if (boundary) ++counts[component[f.idx()]].boundary_vertices;
  }
  std::vector<char> seen(mesh.n_halfedges(), 0);
  for (const auto h : mesh.halfedges()) {
    poll(h.idx());
    if (!mesh.is_boundary(h) || seen[h.idx()]) continue;
    ++counts[component[mesh.opposite_face_handle(h).idx()]].boundary_loops;
    for (auto walk = h; !seen[walk.idx()]; walk = mesh.next_halfedge_handle(walk)) seen[walk.idx()] = 1;
  }
  return counts;
}

std::size_t heawood_vertices(std::size_t genus) {
  return static_cast<std::size_t>(std::ceil((7.0 + std::sqrt(1.0 + 48.0 * static_cast<double>(genus))) / 2.0));
}

// True when every collapse removes exactly two faces, so the face count keeps its parity.
bool parity_fixed(const PolyMesh& mesh, bool lock_boundary) {
  if (lock_boundary) return true;
  for (const auto h : mesh.halfedges()) {
    poll(h.idx());
    if (mesh.is_boundary(h)) return false;
  }
  return true;
}

}  // namespace

std::size_t minimum_face_count(const HalfEdgeMesh& mesh, bool lock_boundary) {
  std::size_t minimum = 0;
  for (const ComponentCounts& c : component_counts(mesh.polymesh())) {
    const long chi = static_cast<long>(c.vertices) - static_cast<long>(c.edges) + static_cast<long>(c.faces);
    const long genus = std::max(0L, (2 - chi - static_cast<long>(c.boundary_loops)) / 2);
    std::size_t m;
    if (c.boundary_loops == 0) {
      m = 2 * (heawood_vertices(static_cast<std::size_t>(genus)) - 2 + 2 * static_cast<std::size_t>(genus));
    } else {
      const long kept_boundary =
          lock_boundary ? static_cast<long>(c.boundary_vertices) : 3L * static_cast<long>(c.boundary_loops);
      m = static_cast<std::size_t>(
          std::max(1L, kept_boundary - 4 + 4 * genus + 2 * static_cast<long>(c.boundary_loops)));
    }
    minimum += std::min(m, c.faces);  // a component already below the bound stays as it is
  }
  return minimum;
}

std::vector<DecimatedLevel> decimate_levels(const HalfEdgeMesh& mesh, const std::vector<std::size_t>& face_targets,
                                            const DecimateOptions& options, std::size_t* minimum_faces) {
  detail::require_triangles(mesh, "decimation");
  const std::size_t n_faces = mesh.n_faces();
  std::size_t minimum = 0;
  bool same_parity = true;
  auto count_limits = [&] {
    minimum = minimum_face_count(mesh, options.lock_boundary);
    same_parity = parity_fixed(mesh.polymesh(), options.lock_boundary);
  };
  // The quadric decimator's set-up runs beside the (sequential) counts; the targets are checked
  // once both are done.
  std::unique_ptr<detail::QuadricDecimation> decimator;
  if (options.kind == DecimaterKind::Quadric && options.min_aspect_ratio <= 0)
    tbb::parallel_invoke(count_limits, [&] { decimator = std::make_unique<detail::QuadricDecimation>(mesh, options); });
  else
    count_limits();
  if (minimum_faces) *minimum_faces = minimum;
  for (std::size_t i = 0; i < face_targets.size(); ++i) {
    const std::size_t t = face_targets[i];
    const bool bound_only = t == 0 && options.max_error >= 0;
    if (t > n_faces)
      throw InvalidInput("target of " + std::to_string(t) + " faces is above the mesh's " + std::to_string(n_faces));
    if (i > 0 && t > face_targets[i - 1])
      throw InvalidInput("face targets must decrease, but target " + std::to_string(i) + " (" + std::to_string(t) +
                         ") is above the one before (" + std::to_string(face_targets[i - 1]) + ")");
    if (!bound_only && t < minimum)
      throw InvalidInput("target of " + std::to_string(t) + " faces is below the minimum of " +
                         std::to_string(minimum) + " faces this mesh's topology allows (genus, boundary loops" +
                         (options.lock_boundary ? std::string(" and locked boundary vertices") : std::string()) +
                         " kept per component)");
    if (!bound_only && same_parity && (n_faces - t) % 2 != 0)
      throw InvalidInput("target of " + std::to_string(t) +
                         " faces cannot be met exactly: every collapse on this mesh "
                         "removes two faces (it is closed" +
                         std::string(options.lock_boundary ? " or its boundary is locked" : "") +
                         "), so reachable counts are " + std::to_string(t - 1) + " and " + std::to_string(t + 1));
  }
  if (options.kind == DecimaterKind::MultipleChoice && options.random_samples == 0)
    throw InvalidInput("random_samples must be at least 1");
  if (options.kind == DecimaterKind::Quadric) {
    if (options.min_aspect_ratio > 0)
      throw InvalidInput("min_aspect_ratio is an option of the OpenMesh decimaters only, not of the quadric one");
    std::vector<DecimatedLevel> levels;
    // Set-up 10% of the work, the collapses the rest.
    ProgressStage collapses(0.1, 1.0);
    if (!face_targets.empty()) decimator->set_progress(n_faces, face_targets.back() ? face_targets.back() : minimum);
    for (const std::size_t target : face_targets) {
      const bool reached = decimator->run(target);
      levels.push_back(decimator->snapshot());
      levels.back().reached_target = target == 0 || reached;
    }
    return levels;
  }
  return detail::openmesh_decimate_levels(mesh, face_targets, options);
}

}  // namespace shapekit::processing
