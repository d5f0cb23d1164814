// Uniform subdivision with OpenSubdiv Far called directly: TopologyRefiner from a face list,
// RefineUniform to the level asked, PrimvarRefiner interpolating double-precision positions
// level by level, and the last level's faces copied out as CSR arrays -- the same work
// shapekit.subdivision.subdivide_arrays does, without Python. Prints the best of 5 runs in ms:
// the figure benchmarks/cases_subdivision.py compares the Python call with.
//   osd_direct [mesh.obj|torus] [catmull-clark|loop|bilinear] [levels]
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace OpenSubdiv;

struct Point {
  double p[3];
  void Clear() { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const Point& src, double w) {
    p[0] += w * src.p[0];
    p[1] += w * src.p[1];
    p[2] += w * src.p[2];
  }
};

struct Polygons {
  std::vector<double> points;
  std::vector<int> sizes, corners;
};

static Polygons load_obj(const char* path) {
  Polygons m;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      double x, y, z;
      s >> x >> y >> z;
      m.points.insert(m.points.end(), {x, y, z});
    } else if (tag == "f") {
      std::string c;
      int n = 0;
      while (s >> c) {
        m.corners.push_back(std::stoi(c.substr(0, c.find('/'))) - 1);
        ++n;
      }
      m.sizes.push_back(n);
    }
  }
  return m;
}

// The 100k-quad torus of benchmarks/cases_subdivision.py (500 x 200).
static Polygons torus(int nu, int nv) {
  Polygons m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, w = 2 * M_PI * j / nv;
      m.points.insert(m.points.end(), {(2 + std::cos(w)) * std::cos(u), (2 + std::cos(w)) * std::sin(u), std::sin(w)});
    }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.corners.insert(m.corners.end(), {i * nv + j, ((i + 1) % nu) * nv + j, ((i + 1) % nu) * nv + (j + 1) % nv,
                                         i * nv + (j + 1) % nv});
      m.sizes.push_back(4);
    }
  return m;
}

static std::size_t subdivide(const Polygons& m, Sdc::SchemeType scheme, int levels, std::vector<int>& offsets,
                             std::vector<int>& indices, std::vector<Point>& out) {
  Far::TopologyDescriptor desc;
  desc.numVertices = static_cast<int>(m.points.size() / 3);
  desc.numFaces = static_cast<int>(m.sizes.size());
  desc.numVertsPerFace = m.sizes.data();
  desc.vertIndicesPerFace = m.corners.data();
  Sdc::Options options;
  options.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  Far::TopologyRefiner* refiner = Factory::Create(desc, Factory::Options(scheme, options));
  Far::TopologyRefiner::UniformOptions uniform(levels);
  uniform.fullTopologyInLastLevel = false;  // face-vertices suffice in the last level
  refiner->RefineUniform(uniform);

  std::vector<Point> current(desc.numVertices);
  std::memcpy(current.data(), m.points.data(), m.points.size() * sizeof(double));
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  for (int level = 1; level <= levels; ++level) {
    std::vector<Point> next(refiner->GetLevel(level).GetNumVertices());
    primvar.Interpolate(level, current, next);
    current.swap(next);
  }
  const Far::TopologyLevel& last = refiner->GetLevel(levels);
  offsets.assign(1, 0);
  offsets.reserve(last.GetNumFaces() + 1);
  indices.clear();
  indices.reserve(last.GetNumFaceVertices());
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const Far::ConstIndexArray fv = last.GetFaceVertices(f);
    for (int k = 0; k < fv.size(); ++k) indices.push_back(fv[k]);
    offsets.push_back(static_cast<int>(indices.size()));
  }
  out.swap(current);
  delete refiner;
  return offsets.size() - 1;
}

int main(int argc, char** argv) {
  const char* source = argc > 1 ? argv[1] : "torus";
  const std::string scheme_name = argc > 2 ? argv[2] : "catmull-clark";
  const int levels = argc > 3 ? std::atoi(argv[3]) : 3;
  const Polygons mesh = std::strcmp(source, "torus") == 0 ? torus(500, 200) : load_obj(source);
  const Sdc::SchemeType scheme = scheme_name == "loop"       ? Sdc::SCHEME_LOOP
                                 : scheme_name == "bilinear" ? Sdc::SCHEME_BILINEAR
                                                             : Sdc::SCHEME_CATMARK;
  std::vector<int> offsets, indices;
  std::vector<Point> points;
  double best = 1e300;
  std::size_t faces = 0;
  for (int run = 0; run < 5; ++run) {
    const auto start = std::chrono::steady_clock::now();
    faces = subdivide(mesh, scheme, levels, offsets, indices, points);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    best = ms < best ? ms : best;
  }
  std::printf("%s %s x%d: %zu -> %zu faces, %zu vertices: %.1f ms\n", source, scheme_name.c_str(), levels,
              mesh.sizes.size(), faces, points.size(), best);
  return 0;
}
