// The sanitizer run's driver (built by tests/sanitize/CMakeLists.txt with ASan + UBSan).
//
//   sanitize_driver [--mutations N] [--seed S] [--no-core] [--max-core-faces F] PATH...
//
// Every file under PATH (folders recursively) is parsed by the reader its extension names and,
// as a corrupt input for the other readers, by each of them; then N deterministic mutations
// of it (bit flips, truncations, inserted tokens, deleted and duplicated runs, overwritten
// 32-bit words) are parsed by its reader. The only acceptable outcomes are a valid MeshData or a
// FormatError / InvalidInput; anything else, and every sanitizer report, fails the run. Files
// that parse (up to F faces) also go through the core: half-edge build, topology, normals,
// repair, data structures, subdivision, ray queries, level sets, rasterization, write and
// re-read. Built with clang and -DSHAPEKIT_LIBFUZZER, the same file is a libFuzzer target.
#include <shapekit/error.hpp>
#include <shapekit/io.hpp>
#include <shapekit/mesh.hpp>
#include <shapekit/rays.hpp>
#include <shapekit/render.hpp>
#include <shapekit/repair.hpp>
#include <shapekit/structures.hpp>
#include <shapekit/subdivision.hpp>
#include <shapekit/topology.hpp>
#include <shapekit/volume.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using shapekit::FaceListView;
using shapekit::Index;
using shapekit::MeshData;

namespace {

const char* const kFormats[] = {"obj", "off", "stl", "ply"};
const char* const kTokens[] = {" ",
                               "\n",
                               "\r\n",
                               "#",
                               "\\\n",
                               "/",
                               "//",
                               "-",
                               "-1",
                               "0",
                               "3",
                               "nan",
                               "inf",
                               "1e309",
                               "2147483647",
                               "2147483648",
                               "4294967295",
                               "99999999999999999999",
                               "v",
                               "vt",
                               "vn",
                               "f",
                               "t",
                               "OFF",
                               "solid",
                               "facet normal",
                               "endsolid",
                               "ply",
                               "end_header\n",
                               "element vertex 1000000000\n",
                               "element face 2147483647\n",
                               "property list uchar int vertex_indices\n",
                               "format binary_big_endian 1.0\n",
                               "\xff\xff\xff\xff",
                               "\xff\xff\xff\x7f",
                               "\x00\x00\xc0\x7f"};

struct Counts {
  long parsed = 0, rejected = 0, core_runs = 0, failures = 0;
};

// Fails loudly: a MeshData the reader accepted must be valid.
void check_mesh_data(const MeshData& m, const std::string& name, Counts& counts) {
  try {
    shapekit::validate_mesh_data(m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL %s: the reader returned invalid data: %s\n", name.c_str(), e.what());
    ++counts.failures;
  }
}

// The core operations on a parsed mesh; expected rejections (InvalidInput) are fine.
template <class F>
void expect_ok_or_invalid(const char* what, const std::string& name, Counts& counts, F&& f) {
  try {
    f();
  } catch (const shapekit::InvalidInput&) {
  } catch (const shapekit::NonManifoldError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL %s [%s]: unexpected %s\n", name.c_str(), what, e.what());
    ++counts.failures;
  }
}

void run_core(const MeshData& m, const std::string& name, Counts& counts) {
  ++counts.core_runs;
  const double* points = m.points.data();
  const std::size_t n = m.n_vertices();
  const FaceListView faces(m.faces);
  expect_ok_or_invalid("topology", name, counts, [&] { shapekit::compute_topology(points, n, faces); });
  expect_ok_or_invalid("half-edge", name, counts, [&] {
    const shapekit::HalfEdgeMesh mesh(points, n, faces);
    const shapekit::MeshArrays arrays{mesh.points(), mesh.n_vertices(), FaceListView(mesh.faces())};
    shapekit::face_normals(arrays);
    shapekit::face_planes(arrays);
    shapekit::face_components(arrays, shapekit::FaceAdjacency::SharedEdge);
    for (auto w :
         {shapekit::NormalWeighting::Unweighted, shapekit::NormalWeighting::Area, shapekit::NormalWeighting::Angle})
      shapekit::vertex_normals(arrays, w);
    for (const double angle : {0.0, 30.0, 180.0}) shapekit::corner_normals(arrays, angle);
    mesh.valence();
    mesh.vertex_faces();
    mesh.face_faces();
    shapekit::triangle_soup(mesh);
    shapekit::winged_edge(mesh);
    shapekit::triangle_strips(mesh);
    shapekit::triangle_fans(mesh);
  });
  expect_ok_or_invalid("repair", name, counts, [&] {
    shapekit::orient_consistently(faces, n);
    shapekit::orient_outward(points, n, faces);
    shapekit::weld_vertices(points, n, faces, 1e-6, true);
    shapekit::remove_unreferenced_vertices(points, n, faces);
    shapekit::remove_degenerate_faces(points, n, faces, 0.0);
    const auto tri = shapekit::triangulate(points, n, faces, shapekit::TriangulationMethod::Ear);
    // Rasterize the triangulation, orthographically projected into [-1, 1]^2.
    std::vector<double> clip(4 * n, 1.0);
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        lo[k] = std::min(lo[k], points[3 * i + k]), hi[k] = std::max(hi[k], points[3 * i + k]);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        const double extent = hi[k] > lo[k] ? hi[k] - lo[k] : 1.0;
        clip[4 * i + k] = 1.8 * (points[3 * i + k] - lo[k]) / extent - 0.9;
      }
    shapekit::render::RasterOptions options;
    options.width = 64;
    options.height = 48;
    options.cull_backfaces = false;
    shapekit::render::rasterize_clip(clip.data(), n, tri.faces.indices.data(), tri.faces.indices.size() / 3, nullptr,
                                     nullptr, 0, options);
  });
  expect_ok_or_invalid("subdivision", name, counts, [&] {
    shapekit::SubdivisionInput input;
    input.points = points;
    input.n_vertices = n;
    input.faces = faces;
    shapekit::SubdivisionOptions options;
    shapekit::subdivide(input, options);
    options.scheme = shapekit::SubdivisionScheme::Bilinear;
    shapekit::subdivide_limit(input, options);
    shapekit::subdivide_extra(points, n, faces, shapekit::ExtraScheme::DooSabin, 1);
  });
  expect_ok_or_invalid("rays", name, counts, [&] {
    shapekit::RayScene scene;
    scene.add_mesh(points, n, faces, nullptr);
    scene.commit();
    const std::size_t rays = 64;
    std::vector<double> origins(3 * rays), directions(3 * rays);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal;
    for (std::size_t i = 0; i < rays; ++i) {
      double d[3] = {normal(rng), normal(rng), normal(rng)};
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) + 1e-12;
      for (int k = 0; k < 3; ++k) directions[3 * i + k] = -d[k] / len, origins[3 * i + k] = 10.0 * d[k] / len;
    }
    shapekit::RayBatch batch;
    batch.origins_d = origins.data();
    batch.directions_d = directions.data();
    batch.n = rays;
    std::vector<double> t(rays);
    std::vector<Index> shape(rays), face(rays);
    shapekit::HitArrays hits;
    hits.t = t.data();
    hits.shape = shape.data();
    hits.face = face.data();
    scene.intersect(batch, hits);
    scene.all_hits(batch);
    // Camera rays (one eye a block, float32) from near and from far: the shared-eye paths.
    const std::size_t side = 24;
    std::vector<float> eye_rays(3 * side * side), eye_directions(3 * side * side);
    for (const float eye : {3.0f, 1e6f}) {
      for (std::size_t i = 0; i < side * side; ++i) {
        const float x = float(i % side) / float(side) - 0.5f, y = float(i / side) / float(side) - 0.5f;
        eye_rays[3 * i] = 0, eye_rays[3 * i + 1] = 0, eye_rays[3 * i + 2] = eye;
        eye_directions[3 * i] = x, eye_directions[3 * i + 1] = y, eye_directions[3 * i + 2] = -1;
      }
      shapekit::RayBatch camera;
      camera.origins_f = eye_rays.data();
      camera.directions_f = eye_directions.data();
      camera.n = side * side;
      std::vector<double> camera_t(camera.n);
      std::vector<std::uint8_t> occluded(camera.n);
      shapekit::HitArrays camera_hits;
      camera_hits.t = camera_t.data();
      for (const int packet : {0, 1, 16, -1}) {
        scene.intersect(camera, camera_hits, packet);
        scene.occluded(camera, occluded.data(), packet);
      }
    }
    std::vector<std::uint8_t> inside(rays);
    scene.contains(origins.data(), rays, 3, 0, inside.data());
  });
  expect_ok_or_invalid("volume", name, counts, [&] {
    const auto report = shapekit::compute_topology(points, n, faces);
    if (!report.is_closed) return;
    const double extent =
        std::max({report.bbox[3] - report.bbox[0], report.bbox[4] - report.bbox[1], report.bbox[5] - report.bbox[2]});
    if (!(extent > 0)) return;
    const auto volume = shapekit::Volume::mesh_to_level_set(points, n, faces, extent / 24.0, 3.0);
    volume.to_mesh(0.0, 0.0);
  });
  expect_ok_or_invalid("write", name, counts, [&] {
    for (const char* format : kFormats)
      for (bool binary : {false, true}) {
        const std::string bytes = shapekit::format_mesh(m, format, binary);
        shapekit::parse_mesh(bytes.data(), bytes.size(), format, name + " (rewritten)");
      }
  });
}

// Parses one input; returns whether it parsed.
bool parse_one(const std::string& bytes, const std::string& format, const std::string& name, bool core,
               std::size_t max_core_faces, Counts& counts) {
  try {
    const MeshData m = shapekit::parse_mesh(bytes.data(), bytes.size(), format, name);
    ++counts.parsed;
    check_mesh_data(m, name, counts);
    if (core && m.n_faces() <= max_core_faces) run_core(m, name, counts);
    return true;
  } catch (const shapekit::FormatError&) {
  } catch (const shapekit::InvalidInput&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL %s: the reader threw an unexpected %s\n", name.c_str(), e.what());
    ++counts.failures;
  }
  ++counts.rejected;
  return false;
}

std::string mutate(std::string data, std::mt19937_64& rng) {
  const int n_ops = 1 + static_cast<int>(rng() % 6);
  for (int op = 0; op < n_ops; ++op) {
    const std::size_t pos = data.empty() ? 0 : rng() % (data.size() + 1);
    switch (rng() % 7) {
      case 0:
        if (!data.empty()) data[std::min(pos, data.size() - 1)] ^= static_cast<char>(1u << (rng() % 8));
        break;
      case 1: data.resize(pos); break;
      case 2: {
        const char* token = kTokens[rng() % (sizeof(kTokens) / sizeof(kTokens[0]))];
        data.insert(pos, token, std::max<std::size_t>(1, std::strlen(token)));
        break;
      }
      case 3: data.erase(pos, 1 + rng() % 16); break;
      case 4:
        if (data.size() >= 4) {
          const std::uint32_t values[] = {0u, 0xffffffffu, 0x7fffffffu, 0x80000000u, 0x7fc00000u, 3u};
          const std::uint32_t v = values[rng() % 6];
          std::memcpy(&data[std::min(pos, data.size() - 4)], &v, 4);
        }
        break;
      case 5:
        if (!data.empty()) {
          const std::size_t len = std::min<std::size_t>(1 + rng() % 64, data.size() - std::min(pos, data.size() - 1));
          data.insert(pos, data.substr(std::min(pos, data.size() - 1), len));
        }
        break;
      default:
        if (!data.empty()) data[std::min(pos, data.size() - 1)] = static_cast<char>(rng() & 0xff);
    }
  }
  return data;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

#ifdef SHAPEKIT_LIBFUZZER
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Counts counts;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  for (const char* format : kFormats) parse_one(bytes, format, "<fuzz>", true, 2000, counts);
  if (counts.failures) std::abort();
  return 0;
}
#else
int main(int argc, char** argv) {
  long mutations = 100;
  std::uint64_t seed = 1;
  bool core = true;
  std::size_t max_core_faces = 20000;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--mutations" && i + 1 < argc)
      mutations = std::atol(argv[++i]);
    else if (arg == "--seed" && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else if (arg == "--no-core")
      core = false;
    else if (arg == "--max-core-faces" && i + 1 < argc)
      max_core_faces = std::strtoull(argv[++i], nullptr, 10);
    else if (fs::is_directory(arg)) {
      for (const auto& entry : fs::recursive_directory_iterator(arg))
        if (entry.is_regular_file()) files.push_back(entry.path());
    } else if (fs::is_regular_file(arg))
      files.push_back(arg);
    else {
      std::fprintf(stderr,
                   "usage: %s [--mutations N] [--seed S] [--no-core] [--max-core-faces F] PATH...\n"
                   "(%s is not a file or folder)\n",
                   argv[0], arg.c_str());
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  const auto start = std::chrono::steady_clock::now();
  Counts counts;
  std::mt19937_64 rng(seed);
  long n_inputs = 0;
  for (const auto& path : files) {
    const std::string format = shapekit::mesh_format_from_path(path.string());
    if (format.empty()) continue;
    const std::string bytes = read_file(path);
    for (const char* other : kFormats) {
      parse_one(bytes, other, path.string() + " as " + other, core && format == other, max_core_faces, counts);
      ++n_inputs;
    }
    for (long k = 0; k < mutations; ++k, ++n_inputs)
      parse_one(mutate(bytes, rng), format, path.string() + " mutation " + std::to_string(k), core, 2000, counts);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "sanitize_driver: %zu files, %ld inputs (%ld parsed, %ld rejected), %ld core runs, %ld failures, "
      "%.1f s\n",
      files.size(), n_inputs, counts.parsed, counts.rejected, counts.core_runs, counts.failures, seconds);
  return counts.failures ? 1 : 0;
}
#endif
