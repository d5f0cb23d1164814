#pragma once
// The per-step work of physically based and behavioural animation, over whole arrays:
// particles under forces (uniform gravity, linear drag, point attractors, Hooke springs with
// dashpots, constant external forces) advanced by explicit Euler, semi-implicit Euler, velocity
// Verlet or classical Runge-Kutta, with collisions against every shape of a RayScene found by
// casting each particle's step as a ray (continuous, so nothing tunnels through thin or open
// surfaces) and answered with restitution and friction; flocking agents steered by separation,
// alignment and cohesion among neighbours found on a uniform hash grid, avoiding obstacles by
// look-ahead rays; and linear blend skinning. Positions and velocities are n x 3 row-major
// doubles; units are the caller's (consistent SI: m, s, kg, N).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shapekit/types.hpp"

namespace shapekit {
class RayScene;
}

namespace shapekit::animation {

enum class Integrator { Euler, SemiImplicitEuler, Verlet, RungeKutta4 };

// Springs between particle pairs: force on a = k (|b - a| - rest) u + c ((v_b - v_a) . u) u with
// u the unit vector from a to b, and the opposite force on b. stiffness (N/m) and damping (N s/m)
// are per spring, or the single values when the arrays are null.
struct Springs {
  const Index* edges = nullptr;  // n_springs x 2
  const double* rest = nullptr;  // n_springs rest lengths (m)
  const double* stiffness = nullptr;
  double stiffness_value = 0.0;
  const double* damping = nullptr;
  double damping_value = 0.0;
  std::size_t n = 0;
};

struct Forces {
  double gravity[3] = {0.0, 0.0, 0.0};  // uniform acceleration (m/s^2)
  double drag = 0.0;                    // linear drag: F = -drag v (N s/m), on every particle
  const double* external = nullptr;     // n x 3 forces (N) constant over the call, or null
  Springs springs;
  // Point attractors: acceleration -strength (x - c) / |x - c|^3 (strength = G M, m^3/s^2).
  const double* attractor_centers = nullptr;
  const double* attractor_strengths = nullptr;
  std::size_t n_attractors = 0;
};

struct Particles {
  double* positions = nullptr;          // n x 3, advanced in place
  double* velocities = nullptr;         // n x 3, advanced in place
  const double* masses = nullptr;       // n, positive (kg)
  const std::uint8_t* fixed = nullptr;  // n flags, or null: a fixed particle never moves
  std::size_t n = 0;
};

// Collisions with the scene's shapes: a particle whose step crosses a surface stops at the hit
// point (offset by `offset` to the side it came from), its velocity split into the normal part,
// reversed and scaled by `restitution`, and the tangential part scaled by 1 - `friction`; the rest
// of the step continues reflected the same way, up to max_bounces times. With radius > 0 the
// particles are balls: afterwards each one closer than radius to the scene's closest point is
// moved out to that distance along the line from the point, its velocity reflected off it.
struct Collider {
  const RayScene* scene = nullptr;
  double restitution = 1.0;
  double friction = 0.0;
  double offset = 1e-6;
  int max_bounces = 4;
  double radius = 0.0;
};

// Throws InvalidInput naming the first bad entry: non-finite positions or velocities, masses
// not positive, spring indices out of range or equal, negative rest lengths, stiffness or damping.
void validate(const Particles& particles, const Forces& forces);

// Forces divided by masses at the given state: out n x 3 (m/s^2). Fixed particles get 0.
void accelerations(const Particles& particles, const double* positions, const double* velocities, const Forces& forces,
                   double* out);

// n_steps steps of dt seconds. trajectory (null, or (n_steps / record_every) x n x 3) receives
// the positions after every record_every-th step. Returns the number of collisions answered.
std::int64_t simulate(const Particles& particles, const Forces& forces, Integrator integrator, double dt,
                      std::size_t n_steps, const Collider* collider, double* trajectory, std::size_t record_every);

// Boids. Neighbours of agent i: the other agents within `radius`; separation sums
// (x_i - x_j) / |x_i - x_j|^2 over those within separation_radius, alignment is the neighbours'
// mean velocity minus v_i, cohesion their mean position minus x_i. The weighted sum (plus the
// avoidance and bounds terms) is clamped to max_force, added to the velocity over dt, the speed
// clamped to [min_speed, max_speed], and the position moved by the new velocity (semi-implicit).
// Avoidance: a ray of length lookahead along each agent's velocity; on a hit at distance t with
// unit normal m (turned to face the agent) the steering adds avoidance (1 - t / lookahead) times
// the unit direction of m's part across the velocity (when heading straight in, the unit
// direction across the velocity nearest the axis the velocity uses least). Bounds: outside the box
// lo..hi an agent is pulled back by bounds_weight per metre outside. Every agent reads the same
// old state, so the result does not depend on thread order.
struct FlockRules {
  double radius = 1.0;
  double separation_radius = 0.5;
  double separation = 1.0;
  double alignment = 1.0;
  double cohesion = 1.0;
  double max_force = 1e300;
  double min_speed = 0.0;
  double max_speed = 1e300;
  const RayScene* obstacles = nullptr;
  double lookahead = 1.0;
  double avoidance = 0.0;
  bool has_bounds = false;
  double lo[3] = {0, 0, 0};
  double hi[3] = {0, 0, 0};
  double bounds_weight = 0.0;
};

void validate_flock(const double* positions, const double* velocities, std::size_t n, const FlockRules& rules);

// The steering accelerations (n x 3) of the current state.
void flock_steering(const double* positions, const double* velocities, std::size_t n, const FlockRules& rules,
                    double* out);

// n_steps steps in place; trajectory as in simulate.
void flock(double* positions, double* velocities, std::size_t n, const FlockRules& rules, double dt,
           std::size_t n_steps, double* trajectory, std::size_t record_every);

// Linear blend skinning: out[v] = sum_k weights[v, k] (M[joints[v, k]] * rest[v]) over k < width,
// with M the n_joints 4x4 row-major matrices (column vectors). Entries with weight 0 are skipped.
void skin(const double* rest, std::size_t n_vertices, const Index* joints, const double* weights, std::size_t width,
          const double* matrices, std::size_t n_joints, double* out);

// Beier-Neely field warping of an image by line correspondences: out is the height x width x
// channels image (row-major floats) whose pixel X samples `image` (same size) at X + the
// weighted sum of the displacements that carry X from each destination line to its source line
// (u along the line, v across it, in pixels), weights (length^p / (a + distance))^b.
// Pixel (row r, column c) is the point (x = c, y = r); lines are x0, y0, x1, y1 per line.
// Sampling is bilinear, clamped at the image's edges.
struct WarpLines {
  const double* destination = nullptr;  // n x 4
  const double* source = nullptr;       // n x 4
  std::size_t n = 0;
  double a = 1.0, b = 2.0, p = 0.5;
};
void warp_image(const float* image, std::size_t height, std::size_t width, std::size_t channels, const WarpLines& lines,
                float* out);

}  // namespace shapekit::animation
