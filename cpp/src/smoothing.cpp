// Laplacian and Taubin smoothing with uniform or cotangent weights: Jacobi steps over CSR
// one-rings, parallel over vertices. O(iterations * E).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "processing_detail.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/processing.hpp"

namespace shapekit::processing {

namespace {

// Per vertex, its outgoing half-edges in CSR form (the one-ring with the edge to each neighbour).
struct OneRings {
  std::vector<Index> offsets, halfedges, neighbours;
};

OneRings one_rings(const PolyMesh& mesh) {
  OneRings r;
  r.offsets.assign(mesh.n_vertices() + 1, 0);
  for (const auto v : mesh.vertices())
    r.offsets[v.idx() + 1] = r.offsets[v.idx()] + static_cast<Index>(mesh.valence(v));
  r.halfedges.resize(r.offsets.back());
  r.neighbours.resize(r.offsets.back());
  tbb::parallel_for(std::size_t{0}, mesh.n_vertices(), [&](std::size_t i) {
    const PolyMesh::VertexHandle v(static_cast<int>(i));
    Index k = r.offsets[i];
    for (const auto h : mesh.voh_range(v)) {
      r.halfedges[k] = h.idx();
      r.neighbours[k++] = mesh.to_vertex_handle(h).idx();
    }
  });
  return r;
}

// cot of the angle opposite half-edge h in its face (0 for boundary half-edges), for every h.
void halfedge_cotangents(const PolyMesh& mesh, const std::vector<double>& p, std::vector<double>& cot) {
  tbb::parallel_for(std::size_t{0}, mesh.n_faces(), [&](std::size_t f) {
    const auto h0 = mesh.halfedge_handle(PolyMesh::FaceHandle(static_cast<int>(f)));
    const PolyMesh::HalfedgeHandle hs[3] = {h0, mesh.next_halfedge_handle(h0),
                                            mesh.next_halfedge_handle(mesh.next_halfedge_handle(h0))};
    for (int k = 0; k < 3; ++k) {
      // The corner opposite hs[k] is the vertex hs[k + 1] points to.
      const auto h = hs[k];
      const int a = mesh.from_vertex_handle(h).idx(), b = mesh.to_vertex_handle(h).idx();
      const int c = mesh.to_vertex_handle(hs[(k + 1) % 3]).idx();
      double u[3], w[3];
      for (int d = 0; d < 3; ++d) {
        u[d] = p[3 * a + d] - p[3 * c + d];
        w[d] = p[3 * b + d] - p[3 * c + d];
      }
      const double dot = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
      const double cx = u[1] * w[2] - u[2] * w[1], cy = u[2] * w[0] - u[0] * w[2], cz = u[0] * w[1] - u[1] * w[0];
      const double sine = std::sqrt(cx * cx + cy * cy + cz * cz);
      cot[h.idx()] = sine > 0 ? dot / sine : 0.0;
    }
  });
}

}  // namespace

std::vector<double> smooth(const HalfEdgeMesh& mesh, const SmoothOptions& options) {
  if (options.iterations < 0) throw InvalidInput("iterations must be >= 0, got " + std::to_string(options.iterations));
  if (!std::isfinite(options.lambda) || !std::isfinite(options.mu)) throw InvalidInput("lambda and mu must be finite");
  const bool cotangent = options.weights == LaplacianWeights::Cotangent;
  if (cotangent) detail::require_triangles(mesh, "cotangent smoothing");
  const PolyMesh& pm = mesh.polymesh();
  const std::size_t n = mesh.n_vertices();
  const OneRings rings = one_rings(pm);
  std::vector<char> fixed(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    const PolyMesh::VertexHandle vh(static_cast<int>(v));
    fixed[v] = (options.fix_boundary && pm.is_boundary(vh)) || rings.offsets[v] == rings.offsets[v + 1];
  }
  std::vector<double> current(mesh.points(), mesh.points() + 3 * n), next(current);
  std::vector<double> cot(cotangent ? mesh.n_halfedges() : 0);

  auto step = [&](double amount) {
    if (cotangent) halfedge_cotangents(pm, current, cot);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t v) {
      if (v % 1024 == 0) interruption_point();
      if (fixed[v]) return;
      double sum[3] = {0, 0, 0}, total = 0;
      for (int pass = 0; pass < 2 && total <= 0; ++pass) {  // pass 1: uniform where every weight is 0
        for (Index k = rings.offsets[v]; k < rings.offsets[v + 1]; ++k) {
          double w = 1.0;
          if (cotangent && pass == 0) {
            const Index h = rings.halfedges[k];
            w = std::max(0.0, 0.5 * (cot[h] + cot[h ^ 1]));
          }
          const Index j = rings.neighbours[k];
          for (int d = 0; d < 3; ++d) sum[d] += w * (current[3 * j + d] - current[3 * v + d]);
          total += w;
        }
        if (total <= 0) sum[0] = sum[1] = sum[2] = 0;
      }
      for (int d = 0; d < 3; ++d) next[3 * v + d] = current[3 * v + d] + amount * sum[d] / total;
    });
    current.swap(next);
  };
  for (int i = 0; i < options.iterations; ++i) {
    report_progress(static_cast<std::size_t>(i), static_cast<std::size_t>(options.iterations));
    interruption_point();
    step(options.lambda);
    if (options.mu != 0.0) step(options.mu);
  }
  return current;
}

}  // namespace shapekit::processing
