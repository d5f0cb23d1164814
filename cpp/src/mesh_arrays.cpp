#include "shapekit/mesh_arrays.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "compensated_sum.hpp"
#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"

namespace shapekit {
namespace {

using Vec = std::array<double, 3>;

Vec point(const MeshArrays& mesh, Index v) {
  const double* p = mesh.points + 3 * static_cast<std::size_t>(v);
  return {p[0], p[1], p[2]};
}
Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec& a) { return std::sqrt(dot(a, a)); }

// A face's Newell vector computed on its corners relative to the first and divided by the
// face's extent `scale` (the largest coordinate difference), so that neither 1e300 nor 1e-300
// coordinates overflow or underflow. The true vector area is vector * scale^2 / 2.
struct ScaledArea {
  Vec vector{0, 0, 0};
  double scale = 0;
};

ScaledArea scaled_area(const MeshArrays& mesh, std::size_t f) {
  const Index first = mesh.faces.offsets[f], last = mesh.faces.offsets[f + 1];
  const Vec origin = point(mesh, mesh.faces.indices[first]);
  if (last - first == 3) {
    // A triangle at ordinary scales needs no scaling: one cross product.
    const Vec n = cross(sub(point(mesh, mesh.faces.indices[first + 1]), origin),
                        sub(point(mesh, mesh.faces.indices[first + 2]), origin));
    const double squared = dot(n, n);
    if (squared > 1e-280 && squared < 1e280) return {n, 1.0};
  }
  ScaledArea out;
  for (Index c = first + 1; c < last; ++c) {
    const Vec d = sub(point(mesh, mesh.faces.indices[c]), origin);
    out.scale = std::max({out.scale, std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
  }
  if (!(out.scale > 0) || !std::isfinite(out.scale)) return {};
  const double inverse = 1.0 / out.scale;
  Vec previous{0, 0, 0};
  for (Index c = first + 1; c < last; ++c) {
    Vec q = sub(point(mesh, mesh.faces.indices[c]), origin);
    for (double& x : q) x *= inverse;
    const Vec term = cross(previous, q);
    for (int k = 0; k < 3; ++k) out.vector[k] += term[k];
    previous = q;
  }
  return out;
}

// Scaled by a power of two (exact) before the length is taken, so that a vector of 1e-300 or
// 1e300 does not underflow or overflow to a zero or infinite length.
Vec unit(Vec v) {
  const double largest = std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
  int exponent = 0;
  if (largest > 0 && std::isfinite(largest)) std::frexp(largest, &exponent);
  for (double& x : v) x = std::ldexp(x, -exponent);
  const double length = norm(v);
  if (!(length > 0)) return v;
  for (double& x : v) x /= length;
  return v;
}

// unit(v), by one square root where the squared length is within the normal range (the scaling
// by a power of two only outside it).
Vec unit_quickly(Vec v) {
  const double squared = dot(v, v);
  if (!(squared > 1e-280 && squared < 1e280)) return unit(v);
  const double inverse = 1.0 / std::sqrt(squared);
  for (double& x : v) x *= inverse;
  return v;
}

// Adds the weighted normals of faces [begin, end) to the sums of their corners' vertices.
void accumulate_vertex_normals(const MeshArrays& mesh, const std::vector<ScaledArea>& areas, double largest,
                               NormalWeighting weighting, std::size_t begin, std::size_t end, std::vector<Vec>& sums) {
  const FaceListView& faces = mesh.faces;
  for (std::size_t f = begin; f < end; ++f) {
    // unit() rather than a division by norm(): a face spanning 1e-300 to 1e300 has a scaled
    // Newell vector near 1e-296, whose squared length underflows although its direction is sound.
    const Vec direction = unit(areas[f].vector);
    if (direction == Vec{0, 0, 0}) continue;
    const double relative = areas[f].scale / largest;
    Vec weighted = areas[f].vector;
    for (double& x : weighted) x *= relative * relative;
    const Index first = faces.offsets[f], last = faces.offsets[f + 1];
    for (Index c = first; c < last; ++c) {
      const Index v = faces.indices[c];
      Vec add = weighting == NormalWeighting::Area ? weighted : direction;
      if (weighting == NormalWeighting::Angle) {
        const Vec p = point(mesh, v);
        Vec a = sub(point(mesh, faces.indices[c + 1 == last ? first : c + 1]), p);
        Vec b = sub(point(mesh, faces.indices[c == first ? last - 1 : c - 1]), p);
        for (int k = 0; k < 3; ++k) a[k] /= areas[f].scale, b[k] /= areas[f].scale;
        const double angle = std::atan2(norm(cross(a, b)), dot(a, b));
        for (double& x : add) x *= angle;
      }
      for (int k = 0; k < 3; ++k) sums[v][k] += add[k];
    }
  }
}

// The common case in one pass: triangles at ordinary scales under area weighting, where each
// face's cross product is added to its corners' sums as soon as it is computed (the same sums,
// bit for bit, as the general path, whose weights are all 1 here). Returns false, leaving the
// sums partial, at the first face that needs the general path.
bool accumulate_triangle_areas(const MeshArrays& mesh, std::size_t begin, std::size_t end, std::vector<Vec>& sums) {
  const FaceListView& faces = mesh.faces;
  for (std::size_t f = begin; f < end; ++f) {
    const Index first = faces.offsets[f];
    if (faces.offsets[f + 1] - first != 3) return false;
    const Index* v = faces.indices + first;
    const Vec origin = point(mesh, v[0]);
    const Vec n = cross(sub(point(mesh, v[1]), origin), sub(point(mesh, v[2]), origin));
    const double squared = dot(n, n);
    if (!(squared > 1e-280 && squared < 1e280)) return false;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) sums[v[c]][k] += n[k];
  }
  return true;
}

}  // namespace

void validate_mesh(const MeshArrays& mesh) {
  const std::size_t n_values = 3 * mesh.n_vertices;
  const bool finite = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n_values, 1 << 16), true,
      [&](const tbb::blocked_range<std::size_t>& range, bool ok) {
        for (std::size_t i = range.begin(); ok && i != range.end(); ++i) ok = std::isfinite(mesh.points[i]);
        return ok;
      },
      [](bool a, bool b) { return a && b; });
  if (!finite) validate_points(mesh.points, mesh.n_vertices);  // names the first bad vertex
  validate_faces(mesh.faces, mesh.n_vertices);
}

std::vector<double> face_normals(const MeshArrays& mesh) {
  std::vector<double> out(3 * mesh.faces.n_faces);
  tbb::parallel_for(std::size_t{0}, mesh.faces.n_faces, [&](std::size_t f) {
    const Vec n = unit(scaled_area(mesh, f).vector);
    std::copy(n.begin(), n.end(), out.begin() + 3 * f);
  });
  return out;
}

std::vector<double> vertex_normals(const MeshArrays& mesh, NormalWeighting weighting) {
  const FaceListView& faces = mesh.faces;
  // A few fixed chunks of faces scatter into sums of their own, added in chunk order at the
  // end: parallel without atomics, and the same bits whatever the thread count.
  const std::size_t n_chunks = std::clamp<std::size_t>(faces.n_faces / 32768, 1, 4);
  const auto chunk_begin = [&](std::size_t chunk) { return chunk * faces.n_faces / n_chunks; };
  std::vector<std::vector<Vec>> partial(n_chunks);
  std::vector<char> fast(n_chunks, 0);
  if (weighting == NormalWeighting::Area)
    tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t chunk) {
      partial[chunk].assign(mesh.n_vertices, Vec{0, 0, 0});
      fast[chunk] = accumulate_triangle_areas(mesh, chunk_begin(chunk), chunk_begin(chunk + 1), partial[chunk]);
    });
  if (std::count(fast.begin(), fast.end(), 1) != static_cast<std::ptrdiff_t>(n_chunks)) {
    std::vector<ScaledArea> areas(faces.n_faces);
    tbb::parallel_for(std::size_t{0}, faces.n_faces, [&](std::size_t f) { areas[f] = scaled_area(mesh, f); });
    // Area weights relative to the largest face's scale: the ratios are what matter, and they
    // stay representable where the areas themselves would overflow.
    double largest = 0;
    for (const ScaledArea& a : areas) largest = std::max(largest, a.scale);
    tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t chunk) {
      partial[chunk].assign(mesh.n_vertices, Vec{0, 0, 0});
      accumulate_vertex_normals(mesh, areas, largest, weighting, chunk_begin(chunk), chunk_begin(chunk + 1),
                                partial[chunk]);
    });
  }
  std::vector<double> out(3 * mesh.n_vertices);
  tbb::parallel_for(std::size_t{0}, mesh.n_vertices, [&](std::size_t v) {
    Vec sum{0, 0, 0};
    for (const std::vector<Vec>& sums : partial)
      for (int k = 0; k < 3; ++k) sum[k] += sums[v][k];
    const Vec n = unit(sum);
    std::copy(n.begin(), n.end(), out.begin() + 3 * v);
  });
  return out;
}

std::vector<double> corner_normals(const MeshArrays& mesh, double feature_angle, bool* split) {
  if (!(feature_angle >= 0 && feature_angle <= 180))
    throw InvalidInput("feature_angle must be in [0, 180] degrees, got " + std::to_string(feature_angle));
  const FaceListView& faces = mesh.faces;
  const std::size_t n_corners = faces.n_faces ? static_cast<std::size_t>(faces.offsets[faces.n_faces]) : 0;
  std::vector<ScaledArea> areas(faces.n_faces);
  std::vector<Vec> unit_normal(faces.n_faces);
  std::vector<Index> face_of(n_corners);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.n_faces, 4096), [&](const auto& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      areas[f] = scaled_area(mesh, f);
      unit_normal[f] = unit_quickly(areas[f].vector);
      std::fill(face_of.begin() + faces.offsets[f], face_of.begin() + faces.offsets[f + 1], static_cast<Index>(f));
    }
  });
  // Area vectors relative to the largest face's scale (in place), as in vertex_normals.
  double largest = 0;
  for (const ScaledArea& a : areas) largest = std::max(largest, a.scale);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.n_faces, 4096), [&](const auto& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const double relative = largest > 0 ? areas[f].scale / largest : 0.0;
      for (double& x : areas[f].vector) x *= relative * relative;
    }
  });
  // The corners at each vertex, in corner order (a counting sort).
  std::vector<Index> first(mesh.n_vertices + 1, 0), at_vertex(n_corners);
  for (std::size_t c = 0; c < n_corners; ++c) ++first[static_cast<std::size_t>(faces.indices[c]) + 1];
  for (std::size_t v = 0; v < mesh.n_vertices; ++v) first[v + 1] += first[v];
  std::vector<Index> filled(first.begin(), first.end() - 1);
  for (std::size_t c = 0; c < n_corners; ++c)
    at_vertex[static_cast<std::size_t>(filled[static_cast<std::size_t>(faces.indices[c])]++)] = static_cast<Index>(c);
  // A hair below the cosine, so that faces exactly at the angle count as within it.
  const double cos_limit = std::cos(feature_angle * M_PI / 180.0) - 1e-12;
  const double cos_half_limit = std::cos(feature_angle * M_PI / 360.0) + 1e-12;
  std::vector<double> out(3 * n_corners);
  std::atomic<bool> any_split{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.n_vertices, 2048), [&](const auto& range) {
    // The faces around one vertex (a face once per corner there), gathered once for its pairs.
    std::vector<std::pair<Vec, Vec>> around;  // (unit normal, weighted area vector)
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      around.clear();
      for (Index i = first[v]; i < first[v + 1]; ++i) {
        const auto f =
            static_cast<std::size_t>(face_of[static_cast<std::size_t>(at_vertex[static_cast<std::size_t>(i)])]);
        around.emplace_back(unit_normal[f], areas[f].vector);
      }
      // Where every face normal lies within half the angle of the vertex's mean direction, every
      // pair lies within the angle: each corner's sum is the whole sum, O(valence). (The margin
      // keeps the test on the safe side of rounding.)
      Vec sum{0, 0, 0};
      for (const auto& entry : around)
        for (int k = 0; k < 3; ++k) sum[k] += entry.second[k];
      const Vec mean = unit_quickly(sum);
      const bool smooth = mean != Vec{0, 0, 0} && std::all_of(around.begin(), around.end(), [&](const auto& entry) {
                            return dot(entry.first, mean) >= cos_half_limit;
                          });
      for (std::size_t i = 0; i < around.size(); ++i) {
        const auto a = static_cast<std::size_t>(at_vertex[static_cast<std::size_t>(first[v]) + i]);
        if (smooth) {
          std::copy(mean.begin(), mean.end(), out.begin() + 3 * a);
          continue;
        }
        const Vec& own = around[i].first;
        Vec total{0, 0, 0};
        for (const auto& [normal, area] : around)
          if (dot(own, normal) >= cos_limit)
            for (int k = 0; k < 3; ++k) total[k] += area[k];
        Vec n = unit_quickly(total);
        if (n == Vec{0, 0, 0}) n = own;  // a neighbourhood without area keeps its face's normal
        std::copy(n.begin(), n.end(), out.begin() + 3 * a);
        for (int k = 0; k < 3; ++k)
          if (!(std::abs(n[k] - mean[k]) <= 1e-9)) any_split.store(true, std::memory_order_relaxed);
      }
    }
  });
  if (split) *split = any_split.load();
  return out;
}

std::vector<double> face_planes(const MeshArrays& mesh) {
  const FaceListView& faces = mesh.faces;
  std::vector<double> out(4 * faces.n_faces);
  tbb::parallel_for(std::size_t{0}, faces.n_faces, [&](std::size_t f) {
    const Vec n = unit(scaled_area(mesh, f).vector);
    Vec centroid{0, 0, 0};
    for (Index c = faces.offsets[f]; c < faces.offsets[f + 1]; ++c) {
      const Vec p = point(mesh, faces.indices[c]);
      for (int k = 0; k < 3; ++k) centroid[k] += p[k];
    }
    for (double& x : centroid) x /= static_cast<double>(faces.size(f));
    std::copy(n.begin(), n.end(), out.begin() + 4 * f);
    out[4 * f + 3] = -dot(n, centroid);
  });
  return out;
}

SurfaceMeasures surface_measures(const MeshArrays& mesh, SurfaceCentroid centroid) {
  const FaceListView& faces = mesh.faces;
  constexpr std::size_t kFacesPerChunk = 4096;  // fixed: the sums do not depend on the thread count
  const std::size_t n_chunks = (faces.n_faces + kFacesPerChunk - 1) / kFacesPerChunk;
  struct Sums {
    CompensatedSum area, volume, moment[3];
  };
  std::vector<Sums> chunks(n_chunks);
  const bool with_centroid = centroid == SurfaceCentroid::Compute;
  // The volume is summed about a corner of the mesh rather than the origin: for a closed surface
  // it is the same in exact arithmetic, and far from the origin the differences stay exact where
  // the products of raw coordinates would cancel catastrophically.
  const Vec apex = faces.n_faces > 0 ? point(mesh, faces.indices[0]) : Vec{0.0, 0.0, 0.0};
  tbb::parallel_for(std::size_t{0}, n_chunks, [&](std::size_t chunk) {
    Sums& sums = chunks[chunk];
    const std::size_t last = std::min(faces.n_faces, (chunk + 1) * kFacesPerChunk);
    for (std::size_t f = chunk * kFacesPerChunk; f < last; ++f) {
      const Index first = faces.offsets[f], end = faces.offsets[f + 1];
      const Vec p0 = point(mesh, faces.indices[first]);
      for (Index c = first + 1; c + 1 < end; ++c) {
        const Vec p1 = point(mesh, faces.indices[c]), p2 = point(mesh, faces.indices[c + 1]);
        sums.volume.add(dot(sub(p0, apex), cross(sub(p1, apex), sub(p2, apex))));  // as the reference does
        const double twice_area = norm(cross(sub(p1, p0), sub(p2, p0)));
        sums.area.add(twice_area);
        if (with_centroid)
          for (int k = 0; k < 3; ++k) sums.moment[k].add(twice_area * (p0[k] + p1[k] + p2[k]));
      }
    }
  });
  Sums total;
  for (const Sums& sums : chunks) {
    total.area.add(sums.area.value());
    total.volume.add(sums.volume.value());
    for (int k = 0; k < 3; ++k) total.moment[k].add(sums.moment[k].value());
  }
  SurfaceMeasures out;
  out.area = 0.5 * total.area.value();
  out.signed_volume = total.volume.value() / 6.0;
  if (with_centroid && total.area.value() > 0)
    for (int k = 0; k < 3; ++k) out.centroid[k] = total.moment[k].value() / (3.0 * total.area.value());
  return out;
}

std::vector<Index> face_components(const MeshArrays& mesh, FaceAdjacency adjacency) {
  const FaceListView& faces = mesh.faces;
  std::vector<Index> root(faces.n_faces);
  if (adjacency == FaceAdjacency::SharedVertex) {
    UnionFind sets(mesh.n_vertices);
    for (std::size_t f = 0; f < faces.n_faces; ++f)
      for (Index c = faces.offsets[f] + 1; c < faces.offsets[f + 1]; ++c)
        sets.unite(faces.indices[faces.offsets[f]], faces.indices[c]);
    for (std::size_t f = 0; f < faces.n_faces; ++f) root[f] = sets.find(faces.indices[faces.offsets[f]]);
  } else {
    const EdgeIncidence incidence = edge_incidence(faces, mesh.n_vertices);
    UnionFind sets(faces.n_faces);
    for (std::size_t e = 0; e < incidence.n_edges(); ++e)
      for (Index c = incidence.corners.offsets[e] + 1; c < incidence.corners.offsets[e + 1]; ++c)
        sets.unite(incidence.corner_face[incidence.corners.indices[incidence.corners.offsets[e]]],
                   incidence.corner_face[incidence.corners.indices[c]]);
    for (std::size_t f = 0; f < faces.n_faces; ++f) root[f] = sets.find(static_cast<Index>(f));
  }
  // Relabel roots 0, 1, ... in order of each component's first face.
  std::vector<Index> label_of_root(adjacency == FaceAdjacency::SharedVertex ? mesh.n_vertices : faces.n_faces, -1);
  Index next = 0;
  for (Index& r : root) {
    Index& label = label_of_root[r];
    if (label < 0) label = next++;
    r = label;
  }
  return root;
}

}  // namespace shapekit
