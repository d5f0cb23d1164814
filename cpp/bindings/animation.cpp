// Bindings of the animation core (shapekit::animation). Inputs are copied, the GIL is released
// for the steps, and the new state comes back as fresh arrays.
#include "shapekit/animation.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "numpy_util.hpp"
#include "shapekit/rays.hpp"

namespace shapekit::bindings {

namespace {

using animation::Integrator;
using FlagArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

std::vector<double> copy_points(const PointArray& a, const char* name, std::size_t n) {
  const double* p = point_data(a, name);
  if (static_cast<std::size_t>(a.shape(0)) != n)
    throw InvalidInput(std::string(name) + " has " + std::to_string(a.shape(0)) + " rows, expected " +
                       std::to_string(n));
  return std::vector<double>(p, p + 3 * n);
}

const double* vector_of(const PointArray& a, std::size_t n, const char* name) {
  if (a.ndim() != 1 || static_cast<std::size_t>(a.size()) != n)
    throw InvalidInput(std::string(name) + " must be 1-D with " + std::to_string(n) + " entries");
  return a.data();
}

// A scalar (every entry) or an array of n values.
const double* scalar_or_array(const py::object& value, std::size_t n, const char* name, double& scalar,
                              PointArray& holder) {
  if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)) {
    scalar = value.cast<double>();
    return nullptr;
  }
  holder = value.cast<PointArray>();
  return vector_of(holder, n, name);
}

Integrator parse_integrator(const std::string& name) {
  if (name == "euler") return Integrator::Euler;
  if (name == "semi-implicit-euler") return Integrator::SemiImplicitEuler;
  if (name == "verlet") return Integrator::Verlet;
  if (name == "rk4") return Integrator::RungeKutta4;
  throw InvalidInput("integrator must be 'euler', 'semi-implicit-euler', 'verlet' or 'rk4', got '" + name + "'");
}

const RayScene* committed(const py::object& scene) {
  if (scene.is_none()) return nullptr;
  auto* s = scene.cast<RayScene*>();
  py::gil_scoped_release release;
  s->commit();
  return s;
}

// Everything the particle functions take, gathered from the Python arguments; owns the copies.
struct ParticleCall {
  std::vector<double> x, v;
  PointArray masses, external, rest, centers, strengths, stiffness_holder, damping_holder;
  IndexArray edges;
  FlagArray fixed;
  animation::Particles particles;
  animation::Forces forces;

  ParticleCall(const PointArray& positions, const PointArray& velocities, const PointArray& masses_,
               const py::object& fixed_, const PointArray& gravity, double drag, const py::object& external_,
               const py::object& edges_, const py::object& rest_, const py::object& stiffness,
               const py::object& damping, const py::object& centers_, const py::object& strengths_) {
    point_data(positions, "positions");
    const auto n = static_cast<std::size_t>(positions.shape(0));
    x = copy_points(positions, "positions", n);
    v = copy_points(velocities, "velocities", n);
    masses = masses_;
    particles = {x.data(), v.data(), vector_of(masses, n, "masses"), nullptr, n};
    if (!fixed_.is_none()) {
      fixed = fixed_.cast<FlagArray>();
      if (fixed.ndim() != 1 || static_cast<std::size_t>(fixed.size()) != n)
        throw InvalidInput("fixed must be 1-D with " + std::to_string(n) + " entries");
      particles.fixed = fixed.data();
    }
    if (gravity.size() != 3) throw InvalidInput("gravity must have 3 entries");
    std::copy(gravity.data(), gravity.data() + 3, forces.gravity);
    forces.drag = drag;
    if (!external_.is_none()) {
      external = external_.cast<PointArray>();
      if (point_data(external, "external forces") && static_cast<std::size_t>(external.shape(0)) != n)
        throw InvalidInput("external forces must have shape (n, 3) with n = " + std::to_string(n));
      forces.external = external.data();
    }
    if (!edges_.is_none()) {
      edges = edges_.cast<IndexArray>();
      if (edges.ndim() != 2 || edges.shape(1) != 2) throw InvalidInput("springs must have shape (m, 2)");
      auto& s = forces.springs;
      s.n = static_cast<std::size_t>(edges.shape(0));
      s.edges = edges.data();
      rest = rest_.cast<PointArray>();
      s.rest = vector_of(rest, s.n, "rest lengths");
      s.stiffness = scalar_or_array(stiffness, s.n, "stiffness", s.stiffness_value, stiffness_holder);
      s.damping = scalar_or_array(damping, s.n, "damping", s.damping_value, damping_holder);
    }
    if (!centers_.is_none()) {
      centers = centers_.cast<PointArray>();
      forces.attractor_centers = point_data(centers, "attractor centres");
      forces.n_attractors = static_cast<std::size_t>(centers.shape(0));
      strengths = strengths_.cast<PointArray>();
      forces.attractor_strengths = vector_of(strengths, forces.n_attractors, "attractor strengths");
    }
    animation::validate(particles, forces);
  }
};

py::array_t<double> points_out(std::vector<double>&& values) { return to_numpy_rows(std::move(values), 3); }

}  // namespace

void bind_animation(py::module_& parent) {
  py::module_ m = parent.def_submodule("animation", "Particles, flocks, skinning and image warps (shapekit.animate).");
  m.def(
      "particle_accelerations",
      [](const PointArray& positions, const PointArray& velocities, const PointArray& masses, const py::object& fixed,
         const PointArray& gravity, double drag, const py::object& external, const py::object& edges,
         const py::object& rest, const py::object& stiffness, const py::object& damping, const py::object& centers,
         const py::object& strengths) {
        ParticleCall call(positions, velocities, masses, fixed, gravity, drag, external, edges, rest, stiffness,
                          damping, centers, strengths);
        std::vector<double> out(3 * call.particles.n);
        without_gil(
            [&] { animation::accelerations(call.particles, call.x.data(), call.v.data(), call.forces, out.data()); });
        return points_out(std::move(out));
      },
      py::arg("positions"), py::arg("velocities"), py::arg("masses"), py::arg("fixed"), py::arg("gravity"),
      py::arg("drag"), py::arg("external"), py::arg("edges"), py::arg("rest"), py::arg("stiffness"), py::arg("damping"),
      py::arg("centers"), py::arg("strengths"), "Accelerations (n, 3) of the particles at their state.");
  m.def(
      "particle_simulate",
      [](const PointArray& positions, const PointArray& velocities, const PointArray& masses, const py::object& fixed,
         const PointArray& gravity, double drag, const py::object& external, const py::object& edges,
         const py::object& rest, const py::object& stiffness, const py::object& damping, const py::object& centers,
         const py::object& strengths, const std::string& integrator, double dt, std::size_t n_steps,
         const py::object& scene, double restitution, double friction, double offset, int max_bounces, double radius,
         std::size_t record_every, bool record) {
        ParticleCall call(positions, velocities, masses, fixed, gravity, drag, external, edges, rest, stiffness,
                          damping, centers, strengths);
        const Integrator method = parse_integrator(integrator);
        animation::Collider collider;
        collider.scene = committed(scene);
        collider.restitution = restitution;
        collider.friction = friction;
        collider.offset = offset;
        collider.max_bounces = max_bounces;
        if (!(radius >= 0) || !std::isfinite(radius)) throw InvalidInput("radius must be finite and >= 0");
        collider.radius = radius;
        if (record_every == 0) throw InvalidInput("record_every must be at least 1");
        const std::size_t n = call.particles.n, n_records = record ? n_steps / record_every : 0;
        std::vector<double> trajectory(n_records * 3 * n);
        const auto collisions = without_gil([&] {
          return animation::simulate(call.particles, call.forces, method, dt, n_steps,
                                     collider.scene ? &collider : nullptr, record ? trajectory.data() : nullptr,
                                     record_every);
        });
        return py::make_tuple(
            points_out(std::move(call.x)), points_out(std::move(call.v)),
            to_numpy(std::move(trajectory), {static_cast<py::ssize_t>(n_records), static_cast<py::ssize_t>(n), 3}),
            collisions);
      },
      py::arg("positions"), py::arg("velocities"), py::arg("masses"), py::arg("fixed"), py::arg("gravity"),
      py::arg("drag"), py::arg("external"), py::arg("edges"), py::arg("rest"), py::arg("stiffness"), py::arg("damping"),
      py::arg("centers"), py::arg("strengths"), py::arg("integrator"), py::arg("dt"), py::arg("n_steps"),
      py::arg("scene"), py::arg("restitution"), py::arg("friction"), py::arg("offset"), py::arg("max_bounces"),
      py::arg("radius"), py::arg("record_every"), py::arg("record"),
      "Advance the particles: (positions, velocities, trajectory, collisions).");
  m.def(
      "flock_simulate",
      [](const PointArray& positions, const PointArray& velocities, double radius, double separation_radius,
         double separation, double alignment, double cohesion, double max_force, double min_speed, double max_speed,
         const py::object& scene, double lookahead, double avoidance, const py::object& lo, const py::object& hi,
         double bounds_weight, double dt, std::size_t n_steps, std::size_t record_every,
         bool steering_only) -> py::tuple {
        point_data(positions, "positions");
        const auto n = static_cast<std::size_t>(positions.shape(0));
        std::vector<double> x = copy_points(positions, "positions", n), v = copy_points(velocities, "velocities", n);
        animation::FlockRules r;
        r.radius = radius, r.separation_radius = separation_radius, r.separation = separation;
        r.alignment = alignment, r.cohesion = cohesion, r.max_force = max_force;
        r.min_speed = min_speed, r.max_speed = max_speed, r.lookahead = lookahead, r.avoidance = avoidance;
        r.obstacles = committed(scene);
        if (!lo.is_none()) {
          const auto l = lo.cast<PointArray>(), h = hi.cast<PointArray>();
          if (l.size() != 3 || h.size() != 3) throw InvalidInput("bounds must be two 3-vectors");
          std::copy(l.data(), l.data() + 3, r.lo);
          std::copy(h.data(), h.data() + 3, r.hi);
          r.has_bounds = true;
          r.bounds_weight = bounds_weight;
        }
        animation::validate_flock(x.data(), v.data(), n, r);
        if (steering_only) {
          std::vector<double> out(3 * n);
          without_gil([&] { animation::flock_steering(x.data(), v.data(), n, r, out.data()); });
          return py::make_tuple(points_out(std::move(out)), py::none(), py::none());
        }
        if (record_every == 0) throw InvalidInput("record_every must be at least 1");
        const std::size_t n_records = n_steps / record_every;
        std::vector<double> trajectory(n_records * 3 * n);
        without_gil([&] { animation::flock(x.data(), v.data(), n, r, dt, n_steps, trajectory.data(), record_every); });
        return py::make_tuple(
            points_out(std::move(x)), points_out(std::move(v)),
            to_numpy(std::move(trajectory), {static_cast<py::ssize_t>(n_records), static_cast<py::ssize_t>(n), 3}));
      },
      py::arg("positions"), py::arg("velocities"), py::arg("radius"), py::arg("separation_radius"),
      py::arg("separation"), py::arg("alignment"), py::arg("cohesion"), py::arg("max_force"), py::arg("min_speed"),
      py::arg("max_speed"), py::arg("scene"), py::arg("lookahead"), py::arg("avoidance"), py::arg("lo"), py::arg("hi"),
      py::arg("bounds_weight"), py::arg("dt"), py::arg("n_steps"), py::arg("record_every"), py::arg("steering_only"),
      "Boids: (positions, velocities, trajectory), or (steering, None, None).");
  m.def(
      "linear_blend_skin",
      [](const PointArray& rest, const IndexArray& joints, const PointArray& weights, const PointArray& matrices) {
        const double* p = point_data(rest, "rest vertices");
        const auto n = static_cast<std::size_t>(rest.shape(0));
        if (joints.ndim() != 2 || weights.ndim() != 2 || joints.shape(0) != rest.shape(0) ||
            weights.shape(0) != joints.shape(0) || weights.shape(1) != joints.shape(1))
          throw InvalidInput("joints and weights must both have shape (n_vertices, k)");
        if (matrices.ndim() != 3 || matrices.shape(1) != 4 || matrices.shape(2) != 4)
          throw InvalidInput("joint matrices must have shape (n_joints, 4, 4)");
        std::vector<double> out(3 * n);
        without_gil([&] {
          animation::skin(p, n, joints.data(), weights.data(), static_cast<std::size_t>(joints.shape(1)),
                          matrices.data(), static_cast<std::size_t>(matrices.shape(0)), out.data());
        });
        return points_out(std::move(out));
      },
      py::arg("rest"), py::arg("joints"), py::arg("weights"), py::arg("matrices"),
      "Linear blend skinning: (n, 3) deformed vertices.");
  m.def(
      "warp_image",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& image, const PointArray& destination,
         const PointArray& source, double a, double b, double p) {
        if (image.ndim() != 3) throw InvalidInput("the image must have shape (height, width, channels)");
        if (destination.ndim() != 2 || destination.shape(1) != 4 || source.ndim() != 2 || source.shape(1) != 4 ||
            source.shape(0) != destination.shape(0))
          throw InvalidInput("lines must be two arrays of shape (n, 4) alike: x0, y0, x1, y1 per line");
        animation::WarpLines lines;
        lines.destination = destination.data();
        lines.source = source.data();
        lines.n = static_cast<std::size_t>(destination.shape(0));
        lines.a = a, lines.b = b, lines.p = p;
        const auto h = static_cast<std::size_t>(image.shape(0)), w = static_cast<std::size_t>(image.shape(1)),
                   c = static_cast<std::size_t>(image.shape(2));
        std::vector<float> out(h * w * c);
        without_gil([&] { animation::warp_image(image.data(), h, w, c, lines, out.data()); });
        return to_numpy(std::move(out), {image.shape(0), image.shape(1), image.shape(2)});
      },
      py::arg("image"), py::arg("destination"), py::arg("source"), py::arg("a"), py::arg("b"), py::arg("p"),
      "Beier-Neely warp of an image by line pairs: (height, width, channels) float32.");
}

}  // namespace shapekit::bindings
