// Poisson and advancing-front surface reconstruction on CGAL (GPL-3.0-or-later).
#include "shapekit/reconstruction.hpp"

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Eigen_solver_traits.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Poisson_reconstruction_function.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_default_triangulation_3.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/make_surface_mesh.h>
#include <CGAL/property_map.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "shapekit/error.hpp"
#include "shapekit/interrupt.hpp"
#include "shapekit/interrupt_thread.hpp"
#include "shapekit/marching_cubes.hpp"
#include "shapekit/mesh_arrays.hpp"
#include "shapekit/repair.hpp"

namespace shapekit::reconstruction {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using PointWithNormal = std::pair<Point, Vector>;
using Mesh = CGAL::Surface_mesh<Point>;
using PoissonFunction = CGAL::Poisson_reconstruction_function<Kernel>;
using Triangulation = PoissonFunction::Triangulation;
using Cell_handle = Triangulation::Cell_handle;

// Both reconstructions start from a 3D Delaunay triangulation of the points, which has no cell
// when they all lie on a plane (CGAL's Poisson then dereferences a missing cell, the advancing
// front gives up with a message on stdout). Exact predicates: the test is that of CGAL. O(n).
void require_3d(const double* xyz, std::size_t n, const char* what) {
  auto point = [&](std::size_t i) { return Point(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]); };
  std::size_t second = 1, third = 0;
  while (second < n && point(second) == point(0)) ++second;
  if (second == n) throw InvalidInput(std::string(what) + " needs points spanning 3D, but all points coincide");
  for (std::size_t i = second + 1; i < n && !third; ++i)
    if (!CGAL::collinear(point(0), point(second), point(i))) third = i;
  if (!third)
    throw InvalidInput(std::string(what) + " needs points spanning 3D, but all " + std::to_string(n) +
                       " points lie on one line (through points 0 and " + std::to_string(second) + ")");
  for (std::size_t i = 1; i < n; ++i)
    if (!CGAL::coplanar(point(0), point(second), point(third), point(i))) return;
  throw InvalidInput(std::string(what) + " needs points spanning 3D, but all " + std::to_string(n) +
                     " points lie on one plane (through points 0, " + std::to_string(second) + " and " +
                     std::to_string(third) + ")");
}

void check_points(const double* xyz, std::size_t n, std::size_t at_least, const char* what) {
  if (n < at_least)
    throw InvalidInput(std::string(what) + " needs at least " + std::to_string(at_least) + " points, got " +
                       std::to_string(n));
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(xyz[i]))
      throw InvalidInput(std::string(what) + ": point " + std::to_string(i / 3) + " has a non-finite coordinate " +
                         std::to_string(xyz[i]));
  require_3d(xyz, n, what);
}

csg::MeshArrays to_arrays(const Mesh& mesh) {
  csg::MeshArrays out;
  std::vector<Index> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices(), -1);
  Index next = 0;
  for (auto v : mesh.vertices()) {
    index[v] = next++;
    const Point& p = mesh.point(v);
    out.points.insert(out.points.end(), {p.x(), p.y(), p.z()});
  }
  for (auto f : mesh.faces())
    append_face(out.faces, CGAL::vertices_around_face(mesh.halfedge(f), mesh), [&](auto v) { return index[v]; });
  return out;
}

// Wall-clock seconds since the previous lap, appended under a phase name.
class PhaseClock {
 public:
  explicit PhaseClock(std::vector<std::pair<std::string, double>>& out) : out_(out), last_(now()) {}
  void lap(const char* phase) {
    const auto t = now();
    out_.emplace_back(phase, std::chrono::duration<double>(t - last_).count());
    last_ = t;
  }
  // Starts the next lap now, the time since the last one not recorded (timed elsewhere).
  void restart() { last_ = now(); }

 private:
  static std::chrono::steady_clock::time_point now() { return std::chrono::steady_clock::now(); }
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point last_;
};

// Progress at the end of each phase (the spacing before, the contouring after).
constexpr double kSpacing = 0.05, kRefined = 0.35, kAssembled = 0.5, kSolved = 0.9;

// compute_implicit_function refines, assembles and solves in one call; the matrix is created
// between refinement and assembly, so its constructor marks where one phase ends.
thread_local PhaseClock* current_clock = nullptr;

struct CurrentClock {
  explicit CurrentClock(PhaseClock& clock) { current_clock = &clock; }
  ~CurrentClock() { current_clock = nullptr; }
};

struct PhaseMarkingMatrix : CGAL::Eigen_sparse_symmetric_matrix<double> {
  using Base = CGAL::Eigen_sparse_symmetric_matrix<double>;
  explicit PhaseMarkingMatrix(int dimension) : Base(dimension), expected_(8 * std::size_t(std::max(dimension, 1))) {
    if (current_clock) current_clock->lap("refinement");
    report_progress(kRefined);
  }
  // CGAL assembles the system a coefficient at a time (cotangent weights of each vertex's edges,
  // seconds for a million unknowns, no callback): a poll for Ctrl-C every 4096 coefficients.
  void set_coef(std::size_t i, std::size_t j, double value, bool new_coef = false) {
    if (++coefficients_ % 4096 == 0) {
      // about 8 coefficients a row (the diagonal and the lower half of ~15 neighbours, each set once or twice)
      report_progress(kRefined + (kAssembled - kRefined) * std::min(1.0, double(coefficients_) / double(expected_)));
      interruption_point();
    }
    Base::set_coef(i, j, value, new_coef);
  }

 private:
  std::size_t coefficients_ = 0, expected_;
};

// CGAL's SparseLinearAlgebraTraits_d: conjugate gradients on the lower triangle (the matrix is
// symmetric positive definite) with a Jacobi preconditioner, as CGAL's default, but stopping at a
// stated relative residual (CGAL's default runs to machine epsilon: 230 iterations against 141 at
// 1e-6 for 630k unknowns, with the same triangles out). An incomplete Cholesky preconditioner
// needs 34 iterations but its factorization costs more than it saves. Copies share the solver
// (CGAL takes it by value).
// Eigen's Jacobi preconditioner, applied once per conjugate-gradient iteration: there a
// cancellation point (Eigen's solver has no callback), and progress that approaches the solve's
// end without knowing its iteration count (half of the solve at 150 iterations).
thread_local std::size_t solver_iterations = 0;
struct InterruptibleJacobi : Eigen::DiagonalPreconditioner<double> {
  using Base = Eigen::DiagonalPreconditioner<double>;
  template <typename Rhs>
  const Eigen::Solve<Base, Rhs> solve(const Eigen::MatrixBase<Rhs>& b) const {
    const double it = double(++solver_iterations);
    report_progress(kAssembled + (kSolved - kAssembled) * it / (it + 150.0));
    interruption_point();
    return Base::solve(b);
  }
};

// Refinement of the Delaunay triangulation calls this before each point it inserts.
struct InterruptibleVisitor {
  void before_insertion() const { interruption_point(); }
};

struct PoissonSolver {
  using Matrix = PhaseMarkingMatrix;
  using Vector = CGAL::Eigen_vector<double>;
  using NT = double;
  using EigenSolver = Eigen::ConjugateGradient<Matrix::EigenType, Eigen::Lower, InterruptibleJacobi>;

  std::shared_ptr<EigenSolver> solver = std::make_shared<EigenSolver>();
  std::size_t* iterations;

  bool linear_solver(const Matrix& a, const Vector& b, Vector& x, NT& d) {
    const auto& matrix = a.eigen_object();  // assembles the triplets
    if (current_clock) current_clock->lap("assembly");
    report_progress(kAssembled);
    solver_iterations = 0;
    d = 1;
    solver->compute(matrix);
    if (solver->info() != Eigen::Success) return false;
    x = solver->solve(b);
    *iterations = std::size_t(solver->iterations());
    if (current_clock) current_clock->lap("solve");
    return solver->info() == Eigen::Success;
  }
};

// The solved function, piecewise linear on the cells of the triangulation, read by many threads:
// each walks from the cell of its previous sample (CGAL's locate is const and keeps no state, the
// function's own operator() shares one hint between all callers).
class FunctionSampler {
 public:
  explicit FunctionSampler(const Triangulation& tr) : tr_(tr) {}

  // O(cells walked): a few when consecutive samples are close.
  double operator()(const Point& p, Cell_handle& hint) const {
    hint = tr_.locate(p, hint);
    if (tr_.is_infinite(hint)) {
      // Outside the hull (far outside the points, after refinement's enlarged sphere): CGAL's
      // convention, the value at a hull vertex of that cell.
      const int i = hint->index(tr_.infinite_vertex());
      return hint->vertex((i + 1) & 3)->f();
    }
    // Barycentric weights as ratios of signed volumes.
    const Point* q[4] = {&hint->vertex(0)->point(), &hint->vertex(1)->point(), &hint->vertex(2)->point(),
                         &hint->vertex(3)->point()};
    const Vector e1 = *q[1] - *q[0], e2 = *q[2] - *q[0], e3 = *q[3] - *q[0], r = p - *q[0];
    const double volume = CGAL::determinant(e1, e2, e3);
    if (volume == 0) return hint->vertex(0)->f();
    const double w1 = CGAL::determinant(r, e2, e3) / volume, w2 = CGAL::determinant(e1, r, e3) / volume,
                 w3 = CGAL::determinant(e1, e2, r) / volume;
    return (1 - w1 - w2 - w3) * hint->vertex(0)->f() + w1 * hint->vertex(1)->f() + w2 * hint->vertex(2)->f() +
           w3 * hint->vertex(3)->f();
  }

 private:
  const Triangulation& tr_;
};

std::string shortest(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

struct BlockGrid {
  static constexpr int kBlock = kContourBlock;
  double h;
  std::array<double, 3> origin;
  std::array<std::int64_t, 3> n_blocks;
};

// The grid a quarter diagonal beyond the points' bounding box. Throws InvalidInput if it would
// have more than 1e9 blocks (the visited flags take a byte each).
BlockGrid block_grid(const std::vector<PointWithNormal>& points, double h) {
  if (!std::isfinite(h) || h <= 0)
    throw InvalidInput("Poisson reconstruction: voxel_size must be finite and > 0, got " + shortest(h));
  std::array<double, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::infinity();
    hi[a] = -lo[a];
  }
  for (const auto& p : points)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p.first[a]);
      hi[a] = std::max(hi[a], p.first[a]);
    }
  const double margin =
      0.25 * std::sqrt(CGAL::squared_distance(Point(lo[0], lo[1], lo[2]), Point(hi[0], hi[1], hi[2])));
  BlockGrid grid{h, {}, {}};
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    grid.origin[a] = lo[a] - margin;
    const double n = std::ceil((hi[a] - lo[a] + 2 * margin) / (BlockGrid::kBlock * h)) + 1;
    total *= n;
    grid.n_blocks[a] = total > 1e9 ? 0 : std::int64_t(n);
  }
  if (total > 1e9)
    throw InvalidInput("Poisson reconstruction: voxel_size " + shortest(h) +
                       " is too small for the cloud (more than 8e11 voxels)");
  return grid;
}

// Marching cubes of the function's zero set on the grid origin + h (i, j, k), only in the blocks
// the surface passes (shapekit::contour_blocks, seeded by the blocks holding input points; the
// grid is kept a quarter diagonal larger than the points so the surface closes inside it).
// O(B (kBlock + 1)^3 walk steps) for B blocks visited, ~ the surface area / (kBlock h)^2.
IsoSurface contour_on_grid(const Triangulation& tr, const std::vector<PointWithNormal>& points, const BlockGrid& grid) {
  constexpr int kBlock = BlockGrid::kBlock, kCorners = kBlock + 1;
  const double h = grid.h;
  const auto& origin = grid.origin;
  std::vector<std::array<std::int64_t, 3>> seeds;
  for (const auto& p : points) {
    std::array<std::int64_t, 3> b;
    for (int a = 0; a < 3; ++a) b[a] = std::int64_t((p.first[a] - origin[a]) / (kBlock * h));
    seeds.push_back(b);
  }
  const FunctionSampler sample(tr);
  tbb::enumerable_thread_specific<Cell_handle> hints;
  auto sample_block = [&](const std::array<std::int64_t, 3>& b, float* values) {
    Cell_handle& hint = hints.local();
    // Serpentine order: each sample is one voxel from the previous one.
    for (int i = 0; i < kCorners; ++i)
      for (int jj = 0; jj < kCorners; ++jj) {
        const int j = i % 2 ? kBlock - jj : jj;
        for (int kk = 0; kk < kCorners; ++kk) {
          const int k = (i * kCorners + jj) % 2 ? kBlock - kk : kk;
          const Point p(origin[0] + h * double(b[0] * kBlock + i), origin[1] + h * double(b[1] * kBlock + j),
                        origin[2] + h * double(b[2] * kBlock + k));
          values[(i * kCorners + j) * kCorners + k] = float(sample(p, hint));
        }
      }
  };
  return contour_blocks(sample_block, std::move(seeds), grid.n_blocks, {0, 0, 0}, 0.0f, h, origin);
}

csg::MeshArrays surface_mesher(const PoissonFunction& function, double spacing) {
  // CGAL's own choices in poisson_surface_reconstruction_delaunay, with its default criteria.
  using SurfaceTriangulation = CGAL::Surface_mesher::Surface_mesh_default_triangulation_3_generator<Kernel>::Type;
  using Complex = CGAL::Surface_mesh_complex_2_in_triangulation_3<SurfaceTriangulation>;
  using Surface = CGAL::Implicit_surface_3<Kernel, PoissonFunction>;
  const double angle = 20, radius = 30, distance = 0.375;
  const double sphere_radius = 5 * std::sqrt(function.bounding_sphere().squared_radius());
  Surface surface(function, Kernel::Sphere_3(function.get_inner_point(), sphere_radius * sphere_radius),
                  distance * spacing / 1000 / sphere_radius);
  CGAL::Surface_mesh_default_criteria_3<SurfaceTriangulation> criteria(angle, radius * spacing, distance * spacing);
  SurfaceTriangulation tr;
  Complex complex(tr);
  CGAL::make_surface_mesh(complex, surface, criteria, CGAL::Manifold_with_boundary_tag());
  if (tr.number_of_vertices() == 0) throw InvalidInput("Poisson reconstruction: the surface mesher found no surface");
  Mesh mesh;
  CGAL::facets_in_complex_2_to_triangle_mesh(complex, mesh);
  return to_arrays(mesh);
}

csg::MeshArrays to_arrays(IsoSurface&& surface) {
  csg::MeshArrays out;
  out.points = std::move(surface.points);
  out.faces.indices = std::move(surface.triangles);
  out.faces.offsets.resize(out.faces.indices.size() / 3 + 1);
  for (std::size_t f = 0; f < out.faces.offsets.size(); ++f) out.faces.offsets[f] = Index(3 * f);
  return out;
}

}  // namespace

PoissonResult poisson(const double* xyz, const double* normals, std::size_t n, const PoissonOptions& options) {
  check_points(xyz, n, 10, "Poisson reconstruction");
  PoissonResult result;
  PhaseClock clock(result.seconds);
  std::vector<PointWithNormal> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector normal(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
    const double length = std::sqrt(normal.squared_length());
    if (!std::isfinite(length) || length == 0)
      throw InvalidInput("Poisson reconstruction: normal " + std::to_string(i) + " is zero or not finite");
    points[i] = {Point(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), normal / length};
  }
  const auto point_map = CGAL::First_of_pair_property_map<PointWithNormal>();
  const auto normal_map = CGAL::Second_of_pair_property_map<PointWithNormal>();
  double spacing = options.spacing;
  if (!(spacing > 0))
    spacing = CGAL::compute_average_spacing<CGAL::Parallel_tag>(points, 6, CGAL::parameters::point_map(point_map));
  result.spacing = spacing;
  report_progress(kSpacing);
  std::optional<BlockGrid> grid;  // checked before the long part
  if (options.mesher == PoissonMesher::marching_cubes) {
    result.voxel_size = options.voxel_size > 0 ? options.voxel_size : spacing;
    grid = block_grid(points, result.voxel_size);
  }
  // also an average spacing; the visitor is asked before each point goes into the triangulation
  struct Computation {
    Computation(const std::vector<PointWithNormal>& points, decltype(point_map) at, decltype(normal_map) normal)
        : function(points.begin(), points.end(), at, normal, InterruptibleVisitor()) {}
    PoissonFunction function;
    std::vector<std::pair<std::string, double>> seconds;
    std::size_t iterations = 0;
  };
  const auto work = std::make_shared<Computation>(points, point_map, normal_map);
  PoissonFunction& function = work->function;
  clock.lap("spacing");
  // CGAL's Delaunay refinement has no callback and runs for seconds: refinement, assembly and
  // solve run on a thread of their own, everything they touch in `work`.
  const double tolerance = options.solver_tolerance;
  const bool solved = run_interruptibly([work, tolerance] {
    PhaseClock phases(work->seconds);
    const CurrentClock marks(phases);
    PoissonSolver solver;
    solver.iterations = &work->iterations;
    if (tolerance > 0) solver.solver->setTolerance(tolerance);
    return work->function.compute_implicit_function(solver, InterruptibleVisitor());
  });
  result.seconds.insert(result.seconds.end(), work->seconds.begin(), work->seconds.end());
  result.solver_iterations = work->iterations;
  clock.restart();
  if (!solved)
    throw InvalidInput(
        "Poisson reconstruction failed (the solver did not converge); "
        "check that the normals are oriented consistently");
  report_progress(kSolved);
  result.triangulation_vertices = function.tr().number_of_vertices();
  if (options.mesher == PoissonMesher::surface_mesher) {
    result.mesh = surface_mesher(function, spacing);
  } else {
    result.mesh = to_arrays(contour_on_grid(function.tr(), points, *grid));
    if (result.mesh.faces.indices.empty())
      throw InvalidInput("Poisson reconstruction: the implicit function has no zero set near the points");
  }
  clock.lap("contouring");
  return result;
}

namespace {
// Advancing front: the Delaunay triangulation of the points (inserted in blocks, an interruption
// point and a report between two) to kDelaunay, then the front's growth, measured by its facets
// against the ~2 per point of a closed surface.
constexpr double kDelaunay = 0.3;
using AfsrVertex = CGAL::Advancing_front_surface_reconstruction_vertex_base_3<Kernel>;
using AfsrCell = CGAL::Advancing_front_surface_reconstruction_cell_base_3<Kernel>;
using AfsrTriangulation =
    CGAL::Delaunay_triangulation_3<Kernel, CGAL::Triangulation_data_structure_3<AfsrVertex, AfsrCell>>;

// CGAL's default priority of a candidate facet (the radius of its smallest Delaunay sphere),
// asked for every candidate: there the front polls for a stop and reports its progress.
struct PollingPriority {
  double expected_facets;
  template <typename AdvancingFront, typename CellHandle>
  double operator()(const AdvancingFront& front, CellHandle& cell, const int& index) const {
    report_progress(kDelaunay + (1.0 - kDelaunay) * std::min(0.99, front.number_of_facets() / expected_facets));
    interruption_point();
    return front.smallest_radius_delaunay_sphere(cell, index);
  }
};
}  // namespace

csg::MeshArrays advancing_front(const double* xyz, std::size_t n, double radius_ratio_bound, double beta) {
  check_points(xyz, n, 4, "advancing-front reconstruction");
  std::vector<std::pair<Point, std::size_t>> points(n);
  for (std::size_t i = 0; i < n; ++i) points[i] = {Point(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), i};
  AfsrTriangulation dt;
  constexpr std::size_t kBlock = 1 << 14;
  for (std::size_t first = 0; first < n; first += kBlock) {
    dt.insert(points.begin() + std::ptrdiff_t(first), points.begin() + std::ptrdiff_t(std::min(n, first + kBlock)));
    report_progress(kDelaunay * double(std::min(n, first + kBlock)) / double(n));
    interruption_point();
  }
  CGAL::Advancing_front_surface_reconstruction<AfsrTriangulation, PollingPriority> front(
      dt, PollingPriority{std::max(1.0, 2.0 * double(n))});
  front.run(radius_ratio_bound, beta);
  std::vector<std::array<std::size_t, 3>> triangles;
  CGAL::write_triple_indices(std::back_inserter(triangles), front);
  // The front lists its triangles in an order, and winds them in a direction, that depend on
  // where the allocator put its cells. Listing each triangle by its sorted corners, in sorted
  // order, and then orienting them (from the lowest triangle, closed parts outward) makes the
  // result the same on every run.
  for (auto& t : triangles) std::sort(t.begin(), t.end());
  std::sort(triangles.begin(), triangles.end());
  Csr unoriented;
  unoriented.indices.reserve(3 * triangles.size());
  for (const auto& t : triangles) append_face(unoriented, t);
  csg::MeshArrays out;
  out.points.assign(xyz, xyz + 3 * n);
  out.faces = std::move(
      orient_outward(xyz, n, FaceListView(unoriented.offsets.data(), unoriented.indices.data(), triangles.size()))
          .faces);
  return out;
}

}  // namespace shapekit::reconstruction
