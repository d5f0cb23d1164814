// Subdivision on OpenSubdiv Far, in double precision throughout.
#include "shapekit/subdivision.hpp"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/ModifiedButterFlyT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/Sqrt3T.hh>

#include "shapekit/edges.hpp"
#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/interrupt_thread.hpp"
#include "shapekit/mesh.hpp"
#include "shapekit/mesh_arrays.hpp"

namespace shapekit {

namespace {

using namespace OpenSubdiv;
using Refiner = Far::TopologyRefiner;
using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
using PrimvarRefiner = Far::PrimvarRefinerReal<double>;

// OpenSubdiv reports problems through a global callback; the messages of the current thread's
// call are collected here and put into the exception.
thread_local std::string osd_messages;

void collect_message(Far::ErrorType, const char* message) {
  if (!osd_messages.empty()) osd_messages += "; ";
  osd_messages += message;
}

void collect_warning(const char* message) { collect_message(Far::FAR_RUNTIME_ERROR, message); }

void install_callbacks() {
  static std::once_flag once;
  std::call_once(once, [] {
    Far::SetErrorCallback(collect_message);
    Far::SetWarningCallback(collect_warning);
  });
}

// The fraction of the work done after `done` of `levels` levels, each refining about `growth`
// times the faces of the one before (4 for the quad and triangle splits, 3 for sqrt3).
double level_fraction(int done, int levels, double growth = 4.0) {
  return levels > 0 ? (std::pow(growth, done) - 1.0) / (std::pow(growth, levels) - 1.0) : 1.0;
}

// Far's interpolation clears each value it computes once, before summing into it: polling for
// Ctrl-C at every 4096th clear splits a level's passes (and the limit) into sub-millisecond stretches.
void count_cleared_value() {
  thread_local unsigned cleared = 0;
  if (++cleared % 4096 == 0) interruption_point();
}

// A row of `width` doubles inside an interleaved buffer: the primvar type Far interpolates.
struct Row {
  double* p;
  int width;
  void Clear() {
    count_cleared_value();
    std::fill(p, p + width, 0.0);
  }
  void AddWithWeight(const Row& src, double weight) {
    for (int i = 0; i < width; ++i) p[i] += weight * src.p[i];
  }
};

struct Rows {
  double* data;
  int width;
  int stride;
  Row operator[](int i) const { return Row{data + static_cast<std::size_t>(i) * stride, width}; }
};

struct Point3 {  // layout-compatible with 3 consecutive doubles
  double x[3];
  void Clear() {
    count_cleared_value();
    x[0] = x[1] = x[2] = 0.0;
  }
  void AddWithWeight(const Point3& src, double weight) {
    x[0] += weight * src.x[0];
    x[1] += weight * src.x[1];
    x[2] += weight * src.x[2];
  }
};

Sdc::SchemeType scheme_type(SubdivisionScheme s) {
  switch (s) {
    case SubdivisionScheme::Loop: return Sdc::SCHEME_LOOP;
    case SubdivisionScheme::Bilinear: return Sdc::SCHEME_BILINEAR;
    default: return Sdc::SCHEME_CATMARK;
  }
}

Sdc::Options sdc_options(const SubdivisionOptions& o) {
  Sdc::Options sdc;
  switch (o.boundary) {
    case BoundaryRule::None: sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE); break;
    case BoundaryRule::EdgeOnly: sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY); break;
    case BoundaryRule::EdgeAndCorner:
      sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
      break;
  }
  static const Sdc::Options::FVarLinearInterpolation fvar[] = {
      Sdc::Options::FVAR_LINEAR_NONE,          Sdc::Options::FVAR_LINEAR_CORNERS_ONLY,
      Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1, Sdc::Options::FVAR_LINEAR_CORNERS_PLUS2,
      Sdc::Options::FVAR_LINEAR_BOUNDARIES,    Sdc::Options::FVAR_LINEAR_ALL};
  sdc.SetFVarLinearInterpolation(fvar[static_cast<int>(o.face_varying)]);
  sdc.SetCreasingMethod(o.crease_method == CreaseMethod::Chaikin ? Sdc::Options::CREASE_CHAIKIN
                                                                 : Sdc::Options::CREASE_UNIFORM);
  sdc.SetTriangleSubdivision(o.triangle_rule == TriangleRule::Smooth ? Sdc::Options::TRI_SUB_SMOOTH
                                                                     : Sdc::Options::TRI_SUB_CATMARK);
  return sdc;
}

void validate(const SubdivisionInput& in, const SubdivisionOptions& o) {
  if (o.levels < 0) throw InvalidInput("levels must be >= 0, got " + std::to_string(o.levels));
  if (o.levels > 15) throw InvalidInput("OpenSubdiv refines at most 15 levels, got " + std::to_string(o.levels));
  validate_faces(in.faces, in.n_vertices);
  validate_points(in.points, in.n_vertices);
  if (o.scheme == SubdivisionScheme::Loop) {
    for (std::size_t f = 0; f < in.faces.n_faces; ++f)
      if (in.faces.size(f) != 3)
        throw InvalidInput("Loop subdivision needs triangles, but face " + std::to_string(f) + " has " +
                           std::to_string(in.faces.size(f)) + " corners (triangulate it first)");
  }
  const auto n = static_cast<Index>(in.n_vertices);
  for (std::size_t i = 0; i < 2 * o.n_creases; ++i)
    if (o.crease_vertices[i] < 0 || o.crease_vertices[i] >= n)
      throw InvalidInput("crease " + std::to_string(i / 2) + " names vertex " + std::to_string(o.crease_vertices[i]) +
                         ", not in [0, " + std::to_string(n) + ")");
  for (std::size_t i = 0; i < o.n_creases; ++i)
    if (!(o.crease_sharpness[i] >= 0.0f))
      throw InvalidInput("crease " + std::to_string(i) + " has sharpness " + std::to_string(o.crease_sharpness[i]) +
                         " (must be >= 0)");
  for (std::size_t i = 0; i < o.n_corners; ++i) {
    if (o.corner_vertices[i] < 0 || o.corner_vertices[i] >= n)
      throw InvalidInput("corner " + std::to_string(i) + " names vertex " + std::to_string(o.corner_vertices[i]) +
                         ", not in [0, " + std::to_string(n) + ")");
    if (!(o.corner_sharpness[i] >= 0.0f))
      throw InvalidInput("corner " + std::to_string(i) + " has sharpness " + std::to_string(o.corner_sharpness[i]) +
                         " (must be >= 0)");
  }
  for (std::size_t i = 0; i < o.n_holes; ++i)
    if (o.holes[i] < 0 || static_cast<std::size_t>(o.holes[i]) >= in.faces.n_faces)
      throw InvalidInput("hole " + std::to_string(i) + " names face " + std::to_string(o.holes[i]) + ", not in [0, " +
                         std::to_string(in.faces.n_faces) + ")");
  if (in.fvar_indices) {
    const std::size_t corners = in.faces.n_corners();
    for (std::size_t c = 0; c < corners; ++c)
      if (in.fvar_indices[c] < 0 || static_cast<std::size_t>(in.fvar_indices[c]) >= in.n_fvar_values)
        throw InvalidInput("face-varying index " + std::to_string(in.fvar_indices[c]) + " of corner " +
                           std::to_string(c) + " is not in [0, " + std::to_string(in.n_fvar_values) + ")");
  }
}

std::unique_ptr<Refiner> make_refiner(const SubdivisionInput& in, const SubdivisionOptions& o, bool with_fvar) {
  install_callbacks();
  validate(in, o);
  std::vector<int> sizes(in.faces.n_faces);
  for (std::size_t f = 0; f < in.faces.n_faces; ++f) sizes[f] = in.faces.size(f);

  Far::TopologyDescriptor desc;
  desc.numVertices = static_cast<int>(in.n_vertices);
  desc.numFaces = static_cast<int>(in.faces.n_faces);
  desc.numVertsPerFace = sizes.data();
  desc.vertIndicesPerFace = in.faces.indices + (in.faces.n_faces ? in.faces.offsets[0] : 0);
  desc.numCreases = static_cast<int>(o.n_creases);
  desc.creaseVertexIndexPairs = o.crease_vertices;
  desc.creaseWeights = o.crease_sharpness;
  desc.numCorners = static_cast<int>(o.n_corners);
  desc.cornerVertexIndices = o.corner_vertices;
  desc.cornerWeights = o.corner_sharpness;
  desc.numHoles = static_cast<int>(o.n_holes);
  desc.holeIndices = o.holes;
  Far::TopologyDescriptor::FVarChannel channel;
  if (with_fvar && in.fvar_indices) {
    channel.numValues = static_cast<int>(in.n_fvar_values);
    channel.valueIndices = in.fvar_indices;
    desc.numFVarChannels = 1;
    desc.fvarChannels = &channel;
  }
  osd_messages.clear();
  std::unique_ptr<Refiner> refiner(Factory::Create(desc, Factory::Options(scheme_type(o.scheme), sdc_options(o))));
  if (!refiner)
    throw InvalidInput("OpenSubdiv cannot subdivide this mesh: " +
                       (osd_messages.empty() ? std::string("topology refused") : osd_messages));
  return refiner;
}

// Interleaved [x y z data...] rows of the base mesh.
std::vector<double> base_rows(const SubdivisionInput& in, int width) {
  std::vector<double> rows(in.n_vertices * width);
  for (std::size_t v = 0; v < in.n_vertices; ++v) {
    double* r = rows.data() + v * width;
    std::copy(in.points + 3 * v, in.points + 3 * v + 3, r);
    if (in.vertex_width)
      std::copy(in.vertex_data + v * in.vertex_width, in.vertex_data + (v + 1) * in.vertex_width, r + 3);
  }
  return rows;
}

SubdivisionResult run(const SubdivisionInput& in, const SubdivisionOptions& o, bool limit) {
  const bool fvar = in.fvar_indices && in.fvar_width > 0;
  const std::shared_ptr<Refiner> refiner = make_refiner(in, o, fvar);
  Refiner::UniformOptions uniform(o.levels);
  uniform.fullTopologyInLastLevel = limit;
  interruption_point();
  // Far's topology refinement has no point to stop at, and a level of millions of faces takes
  // seconds; on a stop it finishes in the background, freeing the refiner it shares.
  if (o.levels > 0) run_interruptibly([refiner, uniform] { refiner->RefineUniform(uniform); });
  const int levels = refiner->GetMaxLevel();
  report_progress(0.4);  // the topology; then the positions 0.4 - 0.8, the faces 0.8 - 1

  const int width = 3 + static_cast<int>(in.vertex_width);
  std::vector<double> src = base_rows(in, width), dst;
  PrimvarRefiner primvar(*refiner);
  for (int level = 1; level <= levels; ++level) {
    report_progress(0.4 + 0.4 * level_fraction(level - 1, levels));
    interruption_point();
    dst.assign(static_cast<std::size_t>(refiner->GetLevel(level).GetNumVertices()) * width, 0.0);
    if (width == 3) {  // positions only: the fixed-size primvar lets the compiler unroll
      Point3* s = reinterpret_cast<Point3*>(src.data());
      Point3* d = reinterpret_cast<Point3*>(dst.data());
      primvar.Interpolate(level, s, d);
    } else {
      Rows s{src.data(), width, width}, d{dst.data(), width, width};
      primvar.Interpolate(level, s, d);
    }
    src.swap(dst);
  }

  std::vector<double> fv;
  const int fw = static_cast<int>(in.fvar_width);
  if (fvar) {
    fv.assign(in.fvar_values, in.fvar_values + in.n_fvar_values * in.fvar_width);
    std::vector<double> next;
    for (int level = 1; level <= levels; ++level) {
      next.assign(static_cast<std::size_t>(refiner->GetLevel(level).GetNumFVarValues(0)) * fw, 0.0);
      Rows s{fv.data(), fw, fw}, d{next.data(), fw, fw};
      primvar.InterpolateFaceVarying(level, s, d, 0);
      fv.swap(next);
    }
  }

  const Far::TopologyLevel& last = refiner->GetLevel(levels);
  const int n_vertices = last.GetNumVertices();
  SubdivisionResult out;

  std::vector<double> lim, du, dv;
  if (limit) {
    lim.assign(static_cast<std::size_t>(n_vertices) * 3, 0.0);
    du = lim;
    dv = lim;
    Rows s{src.data(), 3, width}, p{lim.data(), 3, 3}, t1{du.data(), 3, 3}, t2{dv.data(), 3, 3};
    if (o.scheme == SubdivisionScheme::Bilinear) {
      // The bilinear limit surface is the refined mesh itself; its tangents are not defined
      // by a vertex mask, so they are left at zero.
      for (int v = 0; v < n_vertices; ++v) std::copy(src.data() + v * width, src.data() + v * width + 3, &lim[3 * v]);
    } else {
      primvar.Limit(s, p, t1, t2);
    }
  }

  // Faces of the last level, hole faces dropped; vertices compacted when there are holes.
  std::vector<Index> remap;
  const bool holes = o.n_holes > 0;
  if (holes) remap.assign(n_vertices, -1);
  out.faces.offsets.reserve(last.GetNumFaces() + 1);
  out.faces.indices.reserve(static_cast<std::size_t>(last.GetNumFaceVertices()));
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    if (f % 65536 == 0) {
      report_progress(0.8 + 0.2 * f / last.GetNumFaces());
      interruption_point();
    }
    if (holes && last.IsFaceHole(f)) continue;
    Far::ConstIndexArray verts = last.GetFaceVertices(f);
    append_face(out.faces, verts);
    if (holes)
      for (int k = 0; k < verts.size(); ++k) remap[verts[k]] = 0;
    if (fvar) {
      Far::ConstIndexArray values = last.GetFaceFVarValues(f, 0);
      for (int k = 0; k < values.size(); ++k) out.fvar_indices.push_back(values[k]);
    }
  }
  Index kept = 0;
  if (holes) {
    for (auto& r : remap)
      if (r == 0) r = kept++;
    for (auto& i : out.faces.indices) i = remap[i];
  } else {
    kept = n_vertices;
  }
  auto keep_rows = [&](const std::vector<double>& from, int stride, int offset, int w) {
    std::vector<double> to(static_cast<std::size_t>(kept) * w);
    for (int v = 0; v < n_vertices; ++v) {
      const Index t = holes ? remap[v] : v;
      if (t < 0) continue;
      std::copy(from.data() + static_cast<std::size_t>(v) * stride + offset,
                from.data() + static_cast<std::size_t>(v) * stride + offset + w,
                to.data() + static_cast<std::size_t>(t) * w);
    }
    return to;
  };
  out.points = keep_rows(src, width, 0, 3);
  if (in.vertex_width) out.vertex_data = keep_rows(src, width, 3, static_cast<int>(in.vertex_width));
  if (fvar) out.fvar_values = std::move(fv);
  if (limit) {
    out.limit_points = keep_rows(lim, 3, 0, 3);
    out.limit_du = keep_rows(du, 3, 0, 3);
    out.limit_dv = keep_rows(dv, 3, 0, 3);
  }
  return out;
}

}  // namespace

std::size_t estimate_subdivided_faces(FaceListView faces, SubdivisionScheme scheme, int levels) {
  if (levels <= 0) return faces.n_faces;
  double n = scheme == SubdivisionScheme::Loop ? 4.0 * faces.n_faces : static_cast<double>(faces.n_corners());
  for (int l = 1; l < levels; ++l) n *= 4.0;
  return n > 1e18 ? static_cast<std::size_t>(1e18) : static_cast<std::size_t>(n);
}

SubdivisionResult subdivide(const SubdivisionInput& input, const SubdivisionOptions& options) {
  return run(input, options, false);
}

SubdivisionResult subdivide_limit(const SubdivisionInput& input, const SubdivisionOptions& options) {
  return run(input, options, true);
}

LimitEvaluation evaluate_limit(const SubdivisionInput& input, const SubdivisionOptions& options, const Index* faces,
                               const Index* subfaces, const double* uv, std::size_t n_queries, int isolation_level) {
  const bool loop = options.scheme == SubdivisionScheme::Loop;
  for (std::size_t i = 0; i < n_queries; ++i) {
    const Index f = faces[i];
    if (f < 0 || static_cast<std::size_t>(f) >= input.faces.n_faces)
      throw InvalidInput("query " + std::to_string(i) + " names face " + std::to_string(f) + ", not in [0, " +
                         std::to_string(input.faces.n_faces) + ")");
    const Index n = static_cast<Index>(input.faces.size(f));
    if (loop && n != 3)
      throw InvalidInput("Loop's limit surface needs triangles, but face " + std::to_string(f) + " has " +
                         std::to_string(n) + " corners");
    // Catmull-Clark parametrises an n-gon (n != 4) by n quads, one at each corner (ptex faces).
    const Index sub = subfaces ? subfaces[i] : 0;
    if (!loop && n != 4 && !subfaces)
      throw InvalidInput("face " + std::to_string(f) + " has " + std::to_string(n) +
                         " corners: name the corner's sub-quad of each query (subfaces)");
    if (sub < 0 || sub >= (loop || n == 4 ? 1 : n))
      throw InvalidInput("query " + std::to_string(i) + " names sub-face " + std::to_string(sub) + " of face " +
                         std::to_string(f) + ", which has " + std::to_string(loop || n == 4 ? 1 : n) + " (0-based)");
    const double u = uv[2 * i], v = uv[2 * i + 1];
    if (!(u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0) || (loop && u + v > 1.0 + 1e-12))
      throw InvalidInput("query " + std::to_string(i) + " has (u, v) = (" + std::to_string(u) + ", " +
                         std::to_string(v) + ") outside the face's parameter domain");
  }
  if (isolation_level < 1 || isolation_level > 10)
    throw InvalidInput("isolation_level must be in [1, 10], got " + std::to_string(isolation_level));
  SubdivisionOptions o = options;
  o.levels = 0;
  std::unique_ptr<Refiner> refiner = make_refiner(input, o, false);

  Far::PatchTableFactory::Options po(isolation_level);
  po.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
  po.SetPatchPrecision<double>();
  po.useInfSharpPatch = true;
  refiner->RefineAdaptive(po.GetRefineAdaptiveOptions());
  std::unique_ptr<Far::PatchTable> table(Far::PatchTableFactory::Create(*refiner, po));

  const int n_refined = refiner->GetNumVerticesTotal();
  const int n_local = table->GetNumLocalPoints();
  std::vector<Point3> verts(static_cast<std::size_t>(n_refined) + n_local);
  for (std::size_t v = 0; v < input.n_vertices; ++v)
    for (int k = 0; k < 3; ++k) verts[v].x[k] = input.points[3 * v + k];
  PrimvarRefiner primvar(*refiner);
  Point3* src = verts.data();
  for (int level = 1; level <= refiner->GetMaxLevel(); ++level) {
    Point3* dst = src + refiner->GetLevel(level - 1).GetNumVertices();
    primvar.Interpolate(level, src, dst);
    src = dst;
  }
  if (n_local) {
    const Far::StencilTableReal<double>* stencils = table->GetLocalPointStencilTable<double>();
    if (stencils) stencils->UpdateValues(verts.data(), verts.data() + n_refined);
  }

  Far::PatchMap map(*table);
  Far::PtexIndices ptex(*refiner);
  LimitEvaluation out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.points.assign(3 * n_queries, nan);
  out.du.assign(3 * n_queries, nan);
  out.dv.assign(3 * n_queries, nan);
  // The patch table and map are read-only from here: queries run in parallel.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_queries, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    double wp[20], wu[20], wv[20];
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const double u = uv[2 * i], v = uv[2 * i + 1];
      const int first = ptex.GetFaceId(faces[i]);
      const Far::PatchTable::PatchHandle* handle = map.FindPatch(first + (subfaces ? subfaces[i] : 0), u, v);
      if (!handle) continue;
      table->EvaluateBasis(*handle, u, v, wp, wu, wv);
      Far::ConstIndexArray cvs = table->GetPatchVertices(*handle);
      double p[3] = {0, 0, 0}, a[3] = {0, 0, 0}, b[3] = {0, 0, 0};
      for (int c = 0; c < cvs.size(); ++c) {
        const Point3& q = verts[cvs[c]];
        for (int k = 0; k < 3; ++k) {
          p[k] += wp[c] * q.x[k];
          a[k] += wu[c] * q.x[k];
          b[k] += wv[c] * q.x[k];
        }
      }
      for (int k = 0; k < 3; ++k) {
        out.points[3 * i + k] = p[k];
        out.du[3 * i + k] = a[k];
        out.dv[3 * i + k] = b[k];
      }
    }
  });
  return out;
}

// ------------------------------------------------------------------ schemes outside OpenSubdiv

namespace {

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

void require_triangles(FaceListView faces, const char* scheme) {
  for (std::size_t f = 0; f < faces.n_faces; ++f)
    if (faces.size(f) != 3)
      throw InvalidInput(std::string(scheme) + " subdivision needs triangles, but face " + std::to_string(f) + " has " +
                         std::to_string(faces.size(f)) + " corners (triangulate it first)");
}

// O(V + C) for the edge table (edges.hpp), then two independent parallel passes.
SubdivisionResult midpoint_step(const std::vector<double>& points, const Csr& faces) {
  const std::size_t n = points.size() / 3;
  const FaceListView view(faces);
  const EdgeIncidence inc = edge_incidence(view, n);
  for (std::size_t c = 0; c < inc.corner_edge.size(); ++c)
    if (inc.corner_edge[c] < 0)
      throw InvalidInput("face " + std::to_string(inc.corner_face[c]) +
                         " repeats a vertex; remove degenerate faces first");
  SubdivisionResult out;
  out.points.resize(3 * (n + inc.n_edges()));
  std::copy(points.begin(), points.end(), out.points.begin());
  const double* p = points.data();
  const Index* ends = inc.vertices.data();
  double* mid = out.points.data() + 3 * n;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, inc.n_edges(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t e = r.begin(); e < r.end(); ++e)
                        for (int k = 0; k < 3; ++k)
                          mid[3 * e + k] = 0.5 * (p[3 * ends[2 * e] + k] + p[3 * ends[2 * e + 1] + k]);
                    });
  out.faces.offsets.resize(4 * view.n_faces + 1);
  out.faces.indices.resize(12 * view.n_faces);
  Index* offsets = out.faces.offsets.data();
  Index* tri = out.faces.indices.data();
  const Index* edge_of = inc.corner_edge.data();
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, view.n_faces, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t f = r.begin(); f < r.end(); ++f) {
          const Index c = view.offsets[f];
          const Index* v = view.indices + c;
          const Index e0 = static_cast<Index>(n) + edge_of[c], e1 = static_cast<Index>(n) + edge_of[c + 1],
                      e2 = static_cast<Index>(n) + edge_of[c + 2];
          const Index four[12] = {v[0], e0, e2, v[1], e1, e0, v[2], e2, e1, e0, e1, e2};
          std::copy(four, four + 12, tri + 12 * f);
          for (int k = 0; k < 4; ++k) offsets[4 * f + k] = static_cast<Index>(12 * f + 3 * k);
        }
      });
  offsets[4 * view.n_faces] = static_cast<Index>(12 * view.n_faces);
  return out;
}

TriMesh build_trimesh(const double* points, std::size_t n, FaceListView faces) {
  TriMesh m;
  m.reserve(n, 3 * faces.n_faces / 2 + 3, faces.n_faces);
  for (std::size_t v = 0; v < n; ++v) m.add_vertex(TriMesh::Point(points[3 * v], points[3 * v + 1], points[3 * v + 2]));
  for (std::size_t f = 0; f < faces.n_faces; ++f) {
    const Index* c = faces.indices + faces.offsets[f];
    if (!m.add_face(TriMesh::VertexHandle(c[0]), TriMesh::VertexHandle(c[1]), TriMesh::VertexHandle(c[2])).is_valid())
      throw InvalidInput("face " + std::to_string(f) +
                         " makes the mesh non-manifold; OpenMesh's subdividers need a manifold triangle mesh");
  }
  return m;
}

// OpenMesh's butterfly stencil needs at least 3 neighbours at both ends of an interior edge, and
// sqrt3's edge flips fail where two triangles share all three edges: in a manifold mesh both
// happen exactly at an interior vertex with 2 neighbours, whose two faces are glued along all
// their edges (a closed, zero-volume "pillow"). Refused here, before the subdivider asserts.
void refuse_valence_two(const TriMesh& m, const char* scheme) {
  for (auto vh : m.vertices()) {
    if (m.is_boundary(vh) || m.is_isolated(vh) || m.valence(vh) >= 3) continue;
    std::string around;
    for (auto fh : m.vf_range(vh)) around += (around.empty() ? "" : " and ") + std::to_string(fh.idx());
    throw InvalidInput(std::string(scheme) + " subdivision cannot refine this mesh: vertex " +
                       std::to_string(vh.idx()) + " is an interior vertex with only " + std::to_string(m.valence(vh)) +
                       " neighbours (faces " + around +
                       " are glued along all their edges and enclose no volume); remove such faces first");
  }
}

template <class Subdivider>
SubdivisionResult openmesh_subdivide(const double* points, std::size_t n, FaceListView faces, int levels,
                                     const char* scheme, double growth) {
  TriMesh m = build_trimesh(points, n, faces);
  if (levels > 0) refuse_valence_two(m, scheme);
  m.request_vertex_status();
  m.request_edge_status();
  m.request_face_status();
  m.request_halfedge_status();
  if (levels > 0) {
    Subdivider sub;
    sub.attach(m);
    for (int level = 0; level < levels; ++level) {  // one at a time: a cancellation point between levels
      report_progress(level_fraction(level, levels, growth));
      interruption_point();
      sub(1);
    }
    sub.detach();
  }
  m.garbage_collection();
  SubdivisionResult out;
  out.points.resize(3 * m.n_vertices());
  for (auto vh : m.vertices()) {
    const auto& p = m.point(vh);
    for (int k = 0; k < 3; ++k) out.points[3 * vh.idx() + k] = p[k];
  }
  out.faces.offsets.reserve(m.n_faces() + 1);
  out.faces.indices.reserve(3 * m.n_faces());
  for (auto fh : m.faces()) append_face(out.faces, m.fv_range(fh), [](auto vh) { return vh.idx(); });
  return out;
}

SubdivisionResult doo_sabin_step(const double* points, std::size_t n, FaceListView faces) {
  HalfEdgeMesh he(points, n, faces, NonManifoldPolicy::Raise);
  const PolyMesh& m = he.polymesh();
  SubdivisionResult out;
  std::vector<Index> id(m.n_halfedges(), -1);
  std::vector<OpenMesh::Vec3d> ring;
  std::vector<PolyMesh::HalfedgeHandle> hs;
  out.points.reserve(3 * faces.n_corners());
  // F-faces: one corner point per face corner, with the Doo-Sabin weights.
  for (auto fh : m.faces()) {
    ring.clear();
    hs.clear();
    for (auto h : m.fh_range(fh)) {
      hs.push_back(h);
      ring.push_back(m.point(m.to_vertex_handle(h)));
    }
    const int k = static_cast<int>(ring.size());
    for (int i = 0; i < k; ++i) {
      OpenMesh::Vec3d p(0, 0, 0);
      for (int j = 0; j < k; ++j) {
        const double w = i == j ? (k + 5.0) / (4.0 * k) : (3.0 + 2.0 * std::cos(2.0 * M_PI * (i - j) / k)) / (4.0 * k);
        p += w * ring[j];
      }
      id[hs[i].idx()] = static_cast<Index>(out.points.size() / 3);
      out.points.insert(out.points.end(), {p[0], p[1], p[2]});
      out.faces.indices.push_back(id[hs[i].idx()]);
    }
    out.faces.offsets.push_back(static_cast<Index>(out.faces.indices.size()));
  }
  // E-faces: a quad across every interior edge.
  for (auto eh : m.edges()) {
    if (m.is_boundary(eh)) continue;
    const auto h0 = m.halfedge_handle(eh, 0), h1 = m.halfedge_handle(eh, 1);
    const std::array<PolyMesh::HalfedgeHandle, 4> quad{h0, m.prev_halfedge_handle(h0), h1, m.prev_halfedge_handle(h1)};
    append_face(out.faces, quad, [&](auto h) { return id[h.idx()]; });
  }
  // V-faces: a polygon around every interior vertex.
  for (auto vh : m.vertices()) {
    if (m.is_boundary(vh) || m.is_isolated(vh)) continue;
    const auto start = m.opposite_halfedge_handle(m.halfedge_handle(vh));
    auto h = start;
    do {
      out.faces.indices.push_back(id[h.idx()]);
      h = m.prev_halfedge_handle(m.opposite_halfedge_handle(h));
    } while (h != start);
    out.faces.offsets.push_back(static_cast<Index>(out.faces.indices.size()));
  }
  return out;
}

}  // namespace

SubdivisionResult subdivide_extra(const double* points, std::size_t n_vertices, FaceListView faces, ExtraScheme scheme,
                                  int levels) {
  if (levels < 0) throw InvalidInput("levels must be >= 0, got " + std::to_string(levels));
  validate_faces(faces, n_vertices);
  validate_points(points, n_vertices);
  switch (scheme) {
    case ExtraScheme::Sqrt3:
      require_triangles(faces, "sqrt3");
      return openmesh_subdivide<OpenMesh::Subdivider::Uniform::Sqrt3T<TriMesh>>(points, n_vertices, faces, levels,
                                                                                "sqrt3", 3.0);
    case ExtraScheme::Butterfly:
      require_triangles(faces, "butterfly");
      return openmesh_subdivide<OpenMesh::Subdivider::Uniform::ModifiedButterflyT<TriMesh>>(points, n_vertices, faces,
                                                                                            levels, "butterfly", 4.0);
    default: break;
  }
  SubdivisionResult cur;
  cur.points.assign(points, points + 3 * n_vertices);
  cur.faces.offsets.assign(faces.offsets, faces.offsets + faces.n_faces + 1);
  const Index base = faces.offsets[0];
  for (auto& o : cur.faces.offsets) o -= base;
  cur.faces.indices.assign(faces.indices + base, faces.indices + base + faces.n_corners() - base);
  if (scheme == ExtraScheme::Midpoint) require_triangles(faces, "midpoint");
  for (int level = 0; level < levels; ++level) {
    report_progress(level_fraction(level, levels));
    interruption_point();
    if (scheme == ExtraScheme::Midpoint)
      cur = midpoint_step(cur.points, cur.faces);
    else
      cur = doo_sabin_step(cur.points.data(), cur.points.size() / 3, FaceListView(cur.faces));
  }
  return cur;
}

}  // namespace shapekit
