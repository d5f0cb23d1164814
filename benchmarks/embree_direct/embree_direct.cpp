// 1M random and 1M camera rays against a mesh with Embree 3 called directly: rtcIntersect1M /
// rtcOccluded1M streams (random) and rtcIntersect16 / rtcOccluded16 packets (camera) over blocks
// of 256 rays in tbb::parallel_for, float32 in and out, no Python. Prints wall ms, Mrays/s and CPU
// ms (all threads; benchmarks/cases_rays.py --cpu runs it beside shapekit): the figure
// shapekit.RayScene is measured against (benchmarks/cases_rays.py uses the same ray sets).
//   embree_direct [mesh.obj|torus] [n_rays] [robust,filter] [rays.f32]   (a 1M-triangle torus without a file)
// rays.f32: the rays to trace instead of drawing them, 2 n_rays rows of float32 origin and
// direction (the random rays, then the camera rays), as benchmarks/cases_rays.py writes them.
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using Vec = std::array<float, 3>;

static void load_obj(const char* path, std::vector<float>& v, std::vector<unsigned>& f) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      float x, y, z;
      s >> x >> y >> z;
      v.insert(v.end(), {x, y, z});
    } else if (tag == "f") {
      std::vector<unsigned> poly;
      std::string c;
      while (s >> c) poly.push_back(static_cast<unsigned>(std::stol(c.substr(0, c.find('/'))) - 1));
      for (std::size_t k = 1; k + 1 < poly.size(); ++k) f.insert(f.end(), {poly[0], poly[k], poly[k + 1]});
    }
  }
}

static void torus(int nu, int nv, std::vector<float>& v, std::vector<unsigned>& f) {
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, w = 2 * M_PI * j / nv;
      v.insert(v.end(),
               {float((2 + std::cos(w)) * std::cos(u)), float((2 + std::cos(w)) * std::sin(u)), float(std::sin(w))});
    }
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const unsigned a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                     d = i * nv + (j + 1) % nv;
      f.insert(f.end(), {a, b, c, a, c, d});
    }
}

// The best wall time and the best CPU time (all threads, std::clock) of `repeats` calls after
// one warm-up, in ms: on a shared machine the CPU time moves less with the load.
struct Timing {
  double ms, cpu_ms;
};

template <class Fn>
static Timing best_ms(Fn fn, int repeats = 5) {
  fn();
  Timing best{1e30, 1e30};
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    fn();
    const double cpu = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC;
    best.ms =
        std::min(best.ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    best.cpu_ms = std::min(best.cpu_ms, cpu);
  }
  return best;
}

int main(int argc, char** argv) {
  std::vector<float> verts;
  std::vector<unsigned> tris;
  if (argc > 1 && std::string(argv[1]) != "torus")
    load_obj(argv[1], verts, tris);
  else
    torus(1000, 500, verts, tris);
  const std::size_t n = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 1000000;
  const std::size_t nv = verts.size() / 3, nt = tris.size() / 3;
  if (nt == 0) {
    std::fprintf(stderr, "no triangles read from %s\n", argc > 1 ? argv[1] : "the torus");
    return 1;
  }

  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  // Optional third argument: scene flags as shapekit sets them ("robust", "filter", "robust,filter").
  const std::string flags = argc > 3 ? argv[3] : "";
  rtcSetSceneFlags(scene,
                   static_cast<RTCSceneFlags>(
                       (flags.find("robust") != std::string::npos ? RTC_SCENE_FLAG_ROBUST : 0) |
                       (flags.find("filter") != std::string::npos ? RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION : 0)));
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  std::copy(verts.begin(), verts.end(),
            static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, nv)));
  std::copy(tris.begin(), tris.end(),
            static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, nt)));
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcCommitScene(scene);

  Vec lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], verts[3 * i + k]), hi[k] = std::max(hi[k], verts[3 * i + k]);
  Vec c;
  float r = 0;
  for (int k = 0; k < 3; ++k) c[k] = (lo[k] + hi[k]) / 2, r += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  r = std::sqrt(r);

  // Random rays: origins on a sphere of radius r around the box centre, aimed into the box.
  std::mt19937 rng(0);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> uniform;
  std::vector<float> ro(3 * n), rd(3 * n), co(3 * n), cd(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    Vec g3{normal(rng), normal(rng), normal(rng)};
    const float len = std::sqrt(g3[0] * g3[0] + g3[1] * g3[1] + g3[2] * g3[2]);
    for (int k = 0; k < 3; ++k) {
      ro[3 * i + k] = c[k] + g3[k] / len * r;
      rd[3 * i + k] = lo[k] + uniform(rng) * (hi[k] - lo[k]) - ro[3 * i + k];
    }
  }
  // Camera rays: one eye above the box, a side x side grid of directions.
  const std::size_t side = static_cast<std::size_t>(std::sqrt(double(n)));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t y = std::min(i / side, side - 1), x = i % side;
    co[3 * i] = c[0], co[3 * i + 1] = c[1], co[3 * i + 2] = c[2] + 1.5f * r;
    cd[3 * i] = -0.5f + float(x) / (side - 1), cd[3 * i + 1] = -0.5f + float(y) / (side - 1), cd[3 * i + 2] = -1;
  }
  if (argc > 4) {
    std::ifstream in(argv[4], std::ios::binary);
    std::vector<float> rows(12 * n);
    in.read(reinterpret_cast<char*>(rows.data()), static_cast<std::streamsize>(rows.size() * sizeof(float)));
    if (!in || in.peek() != std::char_traits<char>::eof()) {
      std::fprintf(stderr, "%s: expected %zu rows of 6 float32\n", argv[4], 2 * n);
      return 1;
    }
    for (std::size_t i = 0; i < 2 * n; ++i) {
      std::vector<float>& o = i < n ? ro : co;
      std::vector<float>& d = i < n ? rd : cd;
      for (int k = 0; k < 3; ++k) o[3 * (i % n) + k] = rows[6 * i + k], d[3 * (i % n) + k] = rows[6 * i + 3 + k];
    }
  }
  std::vector<float> t(n);
  std::vector<unsigned> prim(n);
  std::vector<unsigned char> occ(n);

  auto stream = [&](const std::vector<float>& o, const std::vector<float>& d, bool occlusion) {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 256),
        [&](const tbb::blocked_range<std::size_t>& b) {
          RTCIntersectContext ctx;
          rtcInitIntersectContext(&ctx);
          RTCRayHit rays[256];
          const std::size_t m = b.size();
          for (std::size_t k = 0; k < m; ++k) {
            const std::size_t i = b.begin() + k;
            RTCRay& ray = rays[k].ray;
            ray.org_x = o[3 * i], ray.org_y = o[3 * i + 1], ray.org_z = o[3 * i + 2];
            ray.dir_x = d[3 * i], ray.dir_y = d[3 * i + 1], ray.dir_z = d[3 * i + 2];
            ray.tnear = 0, ray.tfar = INFINITY, ray.time = 0, ray.mask = ~0u, ray.id = k, ray.flags = 0;
            rays[k].hit.geomID = RTC_INVALID_GEOMETRY_ID;
          }
          if (occlusion) {
            rtcOccluded1M(scene, &ctx, &rays[0].ray, unsigned(m), sizeof(RTCRayHit));
            for (std::size_t k = 0; k < m; ++k) occ[b.begin() + k] = rays[k].ray.tfar < 0;
          } else {
            rtcIntersect1M(scene, &ctx, rays, unsigned(m), sizeof(RTCRayHit));
            for (std::size_t k = 0; k < m; ++k)
              t[b.begin() + k] = rays[k].ray.tfar, prim[b.begin() + k] = rays[k].hit.primID;
          }
        },
        tbb::simple_partitioner());
  };
  auto packets = [&](const std::vector<float>& o, const std::vector<float>& d, bool occlusion) {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 256),
        [&](const tbb::blocked_range<std::size_t>& b) {
          RTCIntersectContext ctx;
          rtcInitIntersectContext(&ctx);
          ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          for (std::size_t s = b.begin(); s < b.end(); s += 16) {
            alignas(64) RTCRayHit16 rh;
            alignas(64) int valid[16];
            for (std::size_t k = 0; k < 16; ++k) {
              const std::size_t i = std::min(s + k, b.end() - 1);
              valid[k] = s + k < b.end() ? -1 : 0;
              rh.ray.org_x[k] = o[3 * i], rh.ray.org_y[k] = o[3 * i + 1], rh.ray.org_z[k] = o[3 * i + 2];
              rh.ray.dir_x[k] = d[3 * i], rh.ray.dir_y[k] = d[3 * i + 1], rh.ray.dir_z[k] = d[3 * i + 2];
              rh.ray.tnear[k] = 0, rh.ray.tfar[k] = INFINITY, rh.ray.time[k] = 0, rh.ray.mask[k] = ~0u,
              rh.ray.flags[k] = 0;
              rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            }
            if (occlusion) {
              rtcOccluded16(valid, scene, &ctx, &rh.ray);
              for (std::size_t k = 0; k < 16 && s + k < b.end(); ++k) occ[s + k] = rh.ray.tfar[k] < 0;
            } else {
              rtcIntersect16(valid, scene, &ctx, &rh);
              for (std::size_t k = 0; k < 16 && s + k < b.end(); ++k)
                t[s + k] = rh.ray.tfar[k], prim[s + k] = rh.hit.primID[k];
            }
          }
        },
        tbb::simple_partitioner());
  };
  std::printf("%zu triangles, %zu rays\n", nt, n);
  struct Case {
    const char* name;
    Timing time;
  };
  const Case cases[] = {
      {"first hit, random rays (rtcIntersect1M)", best_ms([&] { stream(ro, rd, false); })},
      {"occlusion, random rays (rtcOccluded1M)", best_ms([&] { stream(ro, rd, true); })},
      {"first hit, camera rays (rtcIntersect16)", best_ms([&] { packets(co, cd, false); })},
      {"occlusion, camera rays (rtcOccluded16)", best_ms([&] { packets(co, cd, true); })},
  };
  for (const Case& k : cases)
    std::printf("%-44s %8.1f ms  %6.1f Mrays/s  %8.1f ms CPU\n", k.name, k.time.ms, n / k.time.ms / 1e3, k.time.cpu_ms);
  rtcReleaseGeometry(g);
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return 0;
}
