// Particles, springs, collisions, flocking and skinning (see animation.hpp).
#include "shapekit/animation.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "shapekit/error.hpp"
#include "shapekit/rays.hpp"

namespace shapekit::animation {

namespace {

constexpr std::size_t kGrain = 512;

template <class Fn>
void for_each_index(std::size_t n, Fn&& fn) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) fn(i);
  });
}

inline double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void check_finite(const double* v, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw InvalidInput(std::string(what) + " of entry " + std::to_string(i / 3) + " is not finite");
}

bool is_fixed(const Particles& p, std::size_t i) { return p.fixed && p.fixed[i]; }

// Positions and velocities of one state; the integrators hold several.
struct State {
  std::vector<double> x, v;
};

}  // namespace

void validate(const Particles& p, const Forces& f) {
  check_finite(p.positions, 3 * p.n, "the position");
  check_finite(p.velocities, 3 * p.n, "the velocity");
  for (std::size_t i = 0; i < p.n; ++i)
    if (!(p.masses[i] > 0) || !std::isfinite(p.masses[i]))
      throw InvalidInput("the mass of particle " + std::to_string(i) + " must be positive and finite, got " +
                         std::to_string(p.masses[i]));
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(f.gravity[k])) throw InvalidInput("gravity must be finite");
  if (!(f.drag >= 0) || !std::isfinite(f.drag)) throw InvalidInput("drag must be finite and >= 0");
  if (f.external) check_finite(f.external, 3 * p.n, "the external force");
  const Springs& s = f.springs;
  for (std::size_t e = 0; e < s.n; ++e) {
    const Index a = s.edges[2 * e], b = s.edges[2 * e + 1];
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= p.n || static_cast<std::size_t>(b) >= p.n)
      throw InvalidInput("spring " + std::to_string(e) + " joins particles " + std::to_string(a) + " and " +
                         std::to_string(b) + ", outside 0.." + std::to_string(p.n) + " - 1");
    if (a == b)
      throw InvalidInput("spring " + std::to_string(e) + " joins particle " + std::to_string(a) + " to itself");
    if (!(s.rest[e] >= 0) || !std::isfinite(s.rest[e]))
      throw InvalidInput("spring " + std::to_string(e) + " has rest length " + std::to_string(s.rest[e]));
    const double k = s.stiffness ? s.stiffness[e] : s.stiffness_value;
    const double c = s.damping ? s.damping[e] : s.damping_value;
    if (!(k >= 0) || !std::isfinite(k) || !(c >= 0) || !std::isfinite(c))
      throw InvalidInput("spring " + std::to_string(e) + " needs finite stiffness and damping >= 0");
  }
  for (std::size_t a = 0; a < f.n_attractors; ++a)
    if (!std::isfinite(f.attractor_strengths[a]) || !std::isfinite(f.attractor_centers[3 * a]) ||
        !std::isfinite(f.attractor_centers[3 * a + 1]) || !std::isfinite(f.attractor_centers[3 * a + 2]))
      throw InvalidInput("attractor " + std::to_string(a) + " is not finite");
}

void accelerations(const Particles& p, const double* x, const double* v, const Forces& f, double* out) {
  const std::size_t n = p.n;
  // Per particle: everything but the springs, as forces.
  for_each_index(n, [&](std::size_t i) {
    double* o = out + 3 * i;
    const double m = p.masses[i];
    for (int k = 0; k < 3; ++k)
      o[k] = m * f.gravity[k] - f.drag * v[3 * i + k] + (f.external ? f.external[3 * i + k] : 0.0);
    for (std::size_t a = 0; a < f.n_attractors; ++a) {
      const double* c = f.attractor_centers + 3 * a;
      const double d[3] = {x[3 * i] - c[0], x[3 * i + 1] - c[1], x[3 * i + 2] - c[2]};
      const double r2 = dot3(d, d);
      if (r2 == 0) continue;  // at the centre the pull has no direction
      const double scale = -m * f.attractor_strengths[a] / (r2 * std::sqrt(r2));
      for (int k = 0; k < 3; ++k) o[k] += scale * d[k];
    }
  });
  const Springs& s = f.springs;
  for (std::size_t e = 0; e < s.n; ++e) {
    const std::size_t a = static_cast<std::size_t>(s.edges[2 * e]), b = static_cast<std::size_t>(s.edges[2 * e + 1]);
    double d[3] = {x[3 * b] - x[3 * a], x[3 * b + 1] - x[3 * a + 1], x[3 * b + 2] - x[3 * a + 2]};
    const double length = std::sqrt(dot3(d, d));
    if (length == 0) continue;
    for (double& c : d) c /= length;
    const double dv[3] = {v[3 * b] - v[3 * a], v[3 * b + 1] - v[3 * a + 1], v[3 * b + 2] - v[3 * a + 2]};
    const double k = s.stiffness ? s.stiffness[e] : s.stiffness_value;
    const double c = s.damping ? s.damping[e] : s.damping_value;
    const double magnitude = k * (length - s.rest[e]) + c * dot3(dv, d);
    for (int j = 0; j < 3; ++j) {
      out[3 * a + j] += magnitude * d[j];
      out[3 * b + j] -= magnitude * d[j];
    }
  }
  for_each_index(n, [&](std::size_t i) {
    const double inv = is_fixed(p, i) ? 0.0 : 1.0 / p.masses[i];
    for (int k = 0; k < 3; ++k) out[3 * i + k] *= inv;
  });
}

namespace {

// Reflects `w` off the plane with unit normal n (n . w <= 0 expected): the normal part reversed
// and scaled by the restitution, the tangential part scaled by 1 - friction.
void reflect(double* w, const double* n, double restitution, double friction) {
  const double along = dot3(w, n);
  if (along >= 0) return;
  for (int k = 0; k < 3; ++k) {
    const double normal = along * n[k];
    w[k] = (w[k] - normal) * (1.0 - friction) - restitution * normal;
  }
}

// Balls of the collider's radius: those nearer the scene than that move out along the line from
// their closest point, and their velocity is reflected off that direction.
std::int64_t keep_apart(const Particles& p, const Collider& c, double* x, double* v) {
  std::vector<double> point(3 * p.n), distance(p.n);
  std::vector<Index> shape(p.n), face(p.n);
  ClosestPoints out;
  out.point = point.data();
  out.shape = shape.data();
  out.face = face.data();
  out.distance = distance.data();
  c.scene->closest_point(x, p.n, out);
  std::int64_t pushed = 0;
  for (std::size_t i = 0; i < p.n; ++i) {
    if (is_fixed(p, i) || !(distance[i] < c.radius) || !(distance[i] > 0)) continue;
    double n[3];
    for (int k = 0; k < 3; ++k) n[k] = (x[3 * i + k] - point[3 * i + k]) / distance[i];
    for (int k = 0; k < 3; ++k) x[3 * i + k] = point[3 * i + k] + c.radius * n[k];
    reflect(v + 3 * i, n, c.restitution, c.friction);
    ++pushed;
  }
  return pushed;
}

// Moves every particle from `from` towards `to` through the scene, answering collisions; `to`
// and the velocities are rewritten. Returns the number of collisions.
std::int64_t collide(const Particles& p, const Collider& c, const double* from, double* to, double* v) {
  std::vector<std::size_t> active;
  std::vector<double> origin, step;
  for (std::size_t i = 0; i < p.n; ++i) {
    const double d[3] = {to[3 * i] - from[3 * i], to[3 * i + 1] - from[3 * i + 1], to[3 * i + 2] - from[3 * i + 2]};
    if (is_fixed(p, i) || (d[0] == 0 && d[1] == 0 && d[2] == 0)) continue;
    active.push_back(i);
    origin.insert(origin.end(), from + 3 * i, from + 3 * i + 3);
    step.insert(step.end(), d, d + 3);
  }
  std::int64_t collisions = 0;
  for (int bounce = 0; bounce <= c.max_bounces && !active.empty(); ++bounce) {
    const std::size_t m = active.size();
    std::vector<double> t(m);
    std::vector<float> normal(3 * m);
    RayBatch rays;
    rays.origins_d = origin.data();
    rays.directions_d = step.data();
    rays.tnear_value = 0.0;
    rays.tfar_value = 1.0;
    rays.n = m;
    HitArrays hits;
    hits.t = t.data();
    hits.normal = normal.data();
    c.scene->intersect(rays, hits);
    std::vector<std::size_t> next_active;
    std::vector<double> next_origin, next_step;
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t i = active[j];
      const double* o = origin.data() + 3 * j;
      double* d = step.data() + 3 * j;
      if (!std::isfinite(t[j])) {
        for (int k = 0; k < 3; ++k) to[3 * i + k] = o[k] + d[k];
        continue;
      }
      ++collisions;
      double n[3] = {normal[3 * j], normal[3 * j + 1], normal[3 * j + 2]};
      const double length = std::sqrt(dot3(n, n));
      for (double& k : n) k /= length;
      if (dot3(n, d) > 0)
        for (double& k : n) k = -k;
      double rest[3], hit[3];
      for (int k = 0; k < 3; ++k) {
        hit[k] = o[k] + t[j] * d[k] + c.offset * n[k];
        rest[k] = (1.0 - t[j]) * d[k];
      }
      reflect(v + 3 * i, n, c.restitution, c.friction);
      reflect(rest, n, c.restitution, c.friction);
      for (int k = 0; k < 3; ++k) to[3 * i + k] = hit[k];
      if (bounce == c.max_bounces || (rest[0] == 0 && rest[1] == 0 && rest[2] == 0)) continue;
      next_active.push_back(i);
      next_origin.insert(next_origin.end(), hit, hit + 3);
      next_step.insert(next_step.end(), rest, rest + 3);
    }
    active = std::move(next_active);
    origin = std::move(next_origin);
    step = std::move(next_step);
  }
  if (c.radius > 0) collisions += keep_apart(p, c, to, v);
  return collisions;
}

}  // namespace

std::int64_t simulate(const Particles& p, const Forces& f, Integrator integrator, double dt, std::size_t n_steps,
                      const Collider* collider, double* trajectory, std::size_t record_every) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InvalidInput("dt must be positive and finite, got " + std::to_string(dt));
  if (record_every == 0) record_every = 1;
  const std::size_t n = p.n, size = 3 * n;
  double* x = p.positions;
  double* v = p.velocities;
  std::vector<double> before(size), a(size), x1(size), v1(size), a1(size);
  // RK4 stages: k_x (velocities) and k_v (accelerations) of each of the four evaluations.
  std::vector<double> kx[4], kv[4];
  if (integrator == Integrator::RungeKutta4)
    for (int s = 0; s < 4; ++s) kx[s].resize(size), kv[s].resize(size);
  std::int64_t collisions = 0;
  for (std::size_t step = 0; step < n_steps; ++step) {
    std::copy(x, x + size, before.begin());
    switch (integrator) {
      case Integrator::Euler:
      case Integrator::SemiImplicitEuler: {
        // Explicit Euler moves with the old velocity, semi-implicit Euler with the new one.
        const bool new_velocity = integrator == Integrator::SemiImplicitEuler;
        accelerations(p, x, v, f, a.data());
        for_each_index(size, [&](std::size_t j) {
          const double old = v[j];
          v[j] += dt * a[j];
          x[j] += dt * (new_velocity ? v[j] : old);
        });
        break;
      }
      case Integrator::Verlet:
        // Velocity Verlet; velocity-dependent forces see the predicted velocity v + dt a.
        accelerations(p, x, v, f, a.data());
        for_each_index(size, [&](std::size_t j) {
          x1[j] = x[j] + dt * v[j] + 0.5 * dt * dt * a[j];
          v1[j] = v[j] + dt * a[j];
        });
        accelerations(p, x1.data(), v1.data(), f, a1.data());
        for_each_index(size, [&](std::size_t j) {
          x[j] = x1[j];
          v[j] += 0.5 * dt * (a[j] + a1[j]);
        });
        break;
      case Integrator::RungeKutta4: {
        const double weight[4] = {0.0, 0.5, 0.5, 1.0};
        for (int s = 0; s < 4; ++s) {
          if (s == 0) {
            std::copy(x, x + size, x1.begin());
            std::copy(v, v + size, v1.begin());
          } else {
            const double h = weight[s] * dt;
            for_each_index(size, [&](std::size_t j) {
              x1[j] = x[j] + h * kx[s - 1][j];
              v1[j] = v[j] + h * kv[s - 1][j];
            });
          }
          std::copy(v1.begin(), v1.end(), kx[s].begin());
          accelerations(p, x1.data(), v1.data(), f, kv[s].data());
        }
        for_each_index(size, [&](std::size_t j) {
          x[j] += dt / 6.0 * (kx[0][j] + 2 * kx[1][j] + 2 * kx[2][j] + kx[3][j]);
          v[j] += dt / 6.0 * (kv[0][j] + 2 * kv[1][j] + 2 * kv[2][j] + kv[3][j]);
        });
        break;
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (is_fixed(p, i))
        for (int k = 0; k < 3; ++k) x[3 * i + k] = before[3 * i + k], v[3 * i + k] = 0.0;
    if (collider && collider->scene) collisions += collide(p, *collider, before.data(), x, v);
    if (trajectory && (step + 1) % record_every == 0)
      std::copy(x, x + size, trajectory + ((step + 1) / record_every - 1) * size);
  }
  return collisions;
}

// ------------------------------------------------------------------ flocking

void validate_flock(const double* x, const double* v, std::size_t n, const FlockRules& r) {
  check_finite(x, 3 * n, "the position");
  check_finite(v, 3 * n, "the velocity");
  const std::pair<const char*, double> positive[] = {{"radius", r.radius}, {"lookahead", r.lookahead}};
  for (const auto& [name, value] : positive)
    if (!(value > 0) || !std::isfinite(value)) throw InvalidInput(std::string(name) + " must be positive and finite");
  const std::pair<const char*, double> non_negative[] = {{"separation_radius", r.separation_radius},
                                                         {"separation", r.separation},
                                                         {"alignment", r.alignment},
                                                         {"cohesion", r.cohesion},
                                                         {"max_force", r.max_force},
                                                         {"min_speed", r.min_speed},
                                                         {"max_speed", r.max_speed},
                                                         {"avoidance", r.avoidance},
                                                         {"bounds_weight", r.bounds_weight}};
  for (const auto& [name, value] : non_negative)
    if (!(value >= 0)) throw InvalidInput(std::string(name) + " must be >= 0, got " + std::to_string(value));
  if (r.min_speed > r.max_speed) throw InvalidInput("min_speed exceeds max_speed");
  if (r.has_bounds)
    for (int k = 0; k < 3; ++k)
      if (!(r.lo[k] <= r.hi[k])) throw InvalidInput("the bounds' lower corner must not exceed the upper one");
}

namespace {

// Agents sorted by their cell of a uniform grid with cells of side `cell`; the cells around a
// point are found by binary search on the sorted keys, so no cell is visited twice.
class NeighbourGrid {
 public:
  NeighbourGrid(const double* x, std::size_t n, double cell) : cell_(cell) {
    for (int k = 0; k < 3; ++k) low_[k] = n ? x[k] : 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) low_[k] = std::min(low_[k], x[3 * i + k]);
    entries_.resize(n);
    for_each_index(n, [&](std::size_t i) {
      std::int64_t c[3];
      coordinates(x + 3 * i, c);
      entries_[i] = {key(c[0], c[1], c[2]), static_cast<Index>(i)};
    });
    tbb::parallel_sort(entries_.begin(), entries_.end());
  }

  // Calls fn(j) for every agent j in the 27 cells around point p (p's own included).
  template <class Fn>
  void around(const double* p, Fn&& fn) const {
    std::int64_t c[3];
    coordinates(p, c);
    // z is the key's lowest field, so the three cells along z are one run of sorted keys.
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const std::uint64_t first = key(c[0] + dx, c[1] + dy, c[2] - 1), last = first + 2;
        auto it = std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(first, Index(-1)));
        for (; it != entries_.end() && it->first <= last; ++it) fn(static_cast<std::size_t>(it->second));
      }
  }

 private:
  static constexpr std::int64_t kSpan = std::int64_t(1) << 21;

  void coordinates(const double* p, std::int64_t* c) const {
    for (int k = 0; k < 3; ++k) {
      // Cells count from 1, so the query's -1 neighbour of the lowest agent is cell 0, not negative.
      c[k] = static_cast<std::int64_t>(std::floor((p[k] - low_[k]) / cell_)) + 1;
      if (c[k] + 1 >= kSpan)
        throw InvalidInput(
            "the flock spans more than 2^21 neighbour cells along an axis: radius is too small "
            "for its extent");
    }
  }
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x) << 42) | (static_cast<std::uint64_t>(y) << 21) |
           static_cast<std::uint64_t>(z);
  }

  double cell_;
  double low_[3];
  std::vector<std::pair<std::uint64_t, Index>> entries_;
};

}  // namespace

void flock_steering(const double* x, const double* v, std::size_t n, const FlockRules& r, double* out) {
  const NeighbourGrid grid(x, n, std::max(r.radius, r.separation_radius));
  const double radius2 = r.radius * r.radius, separation2 = r.separation_radius * r.separation_radius;
  for_each_index(n, [&](std::size_t i) {
    const double* xi = x + 3 * i;
    const double* vi = v + 3 * i;
    double sep[3] = {0, 0, 0}, mean_v[3] = {0, 0, 0}, mean_x[3] = {0, 0, 0};
    std::size_t count = 0;
    grid.around(xi, [&](std::size_t j) {
      if (j == i) return;
      const double d[3] = {xi[0] - x[3 * j], xi[1] - x[3 * j + 1], xi[2] - x[3 * j + 2]};
      const double d2 = dot3(d, d);
      if (d2 < separation2 && d2 > 0)
        for (int k = 0; k < 3; ++k) sep[k] += d[k] / d2;
      if (d2 < radius2) {
        ++count;
        for (int k = 0; k < 3; ++k) mean_v[k] += v[3 * j + k], mean_x[k] += x[3 * j + k];
      }
    });
    double* o = out + 3 * i;
    for (int k = 0; k < 3; ++k) {
      o[k] = r.separation * sep[k];
      if (count) o[k] += r.alignment * (mean_v[k] / count - vi[k]) + r.cohesion * (mean_x[k] / count - xi[k]);
      if (r.has_bounds) {
        if (xi[k] < r.lo[k]) o[k] += r.bounds_weight * (r.lo[k] - xi[k]);
        if (xi[k] > r.hi[k]) o[k] += r.bounds_weight * (r.hi[k] - xi[k]);
      }
    }
  });
  if (r.obstacles && r.avoidance > 0) {
    std::vector<std::size_t> moving;
    std::vector<double> direction;
    for (std::size_t i = 0; i < n; ++i) {
      const double speed = std::sqrt(dot3(v + 3 * i, v + 3 * i));
      if (speed == 0) continue;
      moving.push_back(i);
      for (int k = 0; k < 3; ++k) direction.push_back(v[3 * i + k] / speed);
    }
    std::vector<double> origin(3 * moving.size()), t(moving.size());
    std::vector<float> normal(3 * moving.size());
    for (std::size_t j = 0; j < moving.size(); ++j)
      std::copy(x + 3 * moving[j], x + 3 * moving[j] + 3, origin.begin() + 3 * j);
    RayBatch rays;
    rays.origins_d = origin.data();
    rays.directions_d = direction.data();
    rays.tfar_value = r.lookahead;
    rays.n = moving.size();
    HitArrays hits;
    hits.t = t.data();
    hits.normal = normal.data();
    if (rays.n) r.obstacles->intersect(rays, hits);
    for (std::size_t j = 0; j < moving.size(); ++j) {
      if (!std::isfinite(t[j])) continue;
      const double* d = direction.data() + 3 * j;
      double m[3] = {normal[3 * j], normal[3 * j + 1], normal[3 * j + 2]};
      const double length = std::sqrt(dot3(m, m));
      for (double& c : m) c /= length;
      if (dot3(m, d) > 0)
        for (double& c : m) c = -c;
      const double along = dot3(m, d);
      double across[3] = {m[0] - along * d[0], m[1] - along * d[1], m[2] - along * d[2]};
      const double across_length = std::sqrt(dot3(across, across));
      if (across_length < 1e-6) {
        // Heading straight in: turn towards the axis the heading uses least, made perpendicular.
        int axis = 0;
        for (int k = 1; k < 3; ++k)
          if (std::abs(d[k]) < std::abs(d[axis])) axis = k;
        for (int k = 0; k < 3; ++k) across[k] = (k == axis ? 1.0 : 0.0) - d[axis] * d[k];
      }
      const double norm = std::sqrt(dot3(across, across));
      const double strength = r.avoidance * (1.0 - t[j] / r.lookahead);
      for (int k = 0; k < 3; ++k) out[3 * moving[j] + k] += strength * across[k] / norm;
    }
  }
  for_each_index(n, [&](std::size_t i) {
    double* o = out + 3 * i;
    const double magnitude = std::sqrt(dot3(o, o));
    if (magnitude > r.max_force)
      for (int k = 0; k < 3; ++k) o[k] *= r.max_force / magnitude;
  });
}

void flock(double* x, double* v, std::size_t n, const FlockRules& r, double dt, std::size_t n_steps, double* trajectory,
           std::size_t record_every) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InvalidInput("dt must be positive and finite, got " + std::to_string(dt));
  if (record_every == 0) record_every = 1;
  std::vector<double> steering(3 * n);
  for (std::size_t step = 0; step < n_steps; ++step) {
    flock_steering(x, v, n, r, steering.data());
    for_each_index(n, [&](std::size_t i) {
      double* vi = v + 3 * i;
      for (int k = 0; k < 3; ++k) vi[k] += dt * steering[3 * i + k];
      const double speed = std::sqrt(dot3(vi, vi));
      double scale = 1.0;
      if (speed > r.max_speed) scale = r.max_speed / speed;
      if (speed < r.min_speed && speed > 0) scale = r.min_speed / speed;
      for (int k = 0; k < 3; ++k) {
        vi[k] *= scale;
        x[3 * i + k] += dt * vi[k];
      }
    });
    if (trajectory && (step + 1) % record_every == 0)
      std::copy(x, x + 3 * n, trajectory + ((step + 1) / record_every - 1) * 3 * n);
  }
}

// ------------------------------------------------------------------ skinning

void skin(const double* rest, std::size_t n_vertices, const Index* joints, const double* weights, std::size_t width,
          const double* matrices, std::size_t n_joints, double* out) {
  for (std::size_t i = 0; i < n_vertices * width; ++i) {
    if (weights[i] == 0) continue;
    if (joints[i] < 0 || static_cast<std::size_t>(joints[i]) >= n_joints)
      throw InvalidInput("vertex " + std::to_string(i / width) + " is weighted to joint " + std::to_string(joints[i]) +
                         ", outside 0.." + std::to_string(n_joints) + " - 1");
    if (!std::isfinite(weights[i]))
      throw InvalidInput("the weights of vertex " + std::to_string(i / width) + " are not finite");
  }
  for_each_index(n_vertices, [&](std::size_t i) {
    const double* p = rest + 3 * i;
    double acc[3] = {0, 0, 0};
    for (std::size_t k = 0; k < width; ++k) {
      const double w = weights[i * width + k];
      if (w == 0) continue;
      const double* m = matrices + 16 * static_cast<std::size_t>(joints[i * width + k]);
      for (int r = 0; r < 3; ++r)
        acc[r] += w * (m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3]);
    }
    std::copy(acc, acc + 3, out + 3 * i);
  });
}

// ------------------------------------------------------------------ image warping

void warp_image(const float* image, std::size_t height, std::size_t width, std::size_t channels, const WarpLines& lines,
                float* out) {
  if (height == 0 || width == 0 || channels == 0) return;
  for (std::size_t i = 0; i < 4 * lines.n; ++i)
    if (!std::isfinite(lines.destination[i]) || !std::isfinite(lines.source[i]))
      throw InvalidInput("line " + std::to_string(i / 4) + " is not finite");
  for (std::size_t l = 0; l < lines.n; ++l) {
    const double* d = lines.destination + 4 * l;
    const double* s = lines.source + 4 * l;
    if ((d[0] == d[2] && d[1] == d[3]) || (s[0] == s[2] && s[1] == s[3]))
      throw InvalidInput("line " + std::to_string(l) + " has zero length");
  }
  auto sample = [&](double x, double y, float* o) {
    x = std::clamp(x, 0.0, static_cast<double>(width - 1));
    y = std::clamp(y, 0.0, static_cast<double>(height - 1));
    const std::size_t c0 = static_cast<std::size_t>(x), r0 = static_cast<std::size_t>(y);
    const std::size_t c1 = std::min(c0 + 1, width - 1), r1 = std::min(r0 + 1, height - 1);
    const double fx = x - static_cast<double>(c0), fy = y - static_cast<double>(r0);
    for (std::size_t k = 0; k < channels; ++k) {
      const double top =
          (1 - fx) * image[(r0 * width + c0) * channels + k] + fx * image[(r0 * width + c1) * channels + k];
      const double bottom =
          (1 - fx) * image[(r1 * width + c0) * channels + k] + fx * image[(r1 * width + c1) * channels + k];
      o[k] = static_cast<float>((1 - fy) * top + fy * bottom);
    }
  };
  // Per line: its direction and length, the source line's, and length^p.
  struct Line {
    double x0, y0, x1, y1, ex, ey, length2, length, strength, sx, sy, fx, fy, source_length;
  };
  std::vector<Line> pre(lines.n);
  for (std::size_t l = 0; l < lines.n; ++l) {
    const double* d = lines.destination + 4 * l;
    const double* s = lines.source + 4 * l;
    Line& L = pre[l];
    L.x0 = d[0], L.y0 = d[1], L.x1 = d[2], L.y1 = d[3], L.ex = d[2] - d[0], L.ey = d[3] - d[1];
    L.length2 = L.ex * L.ex + L.ey * L.ey, L.length = std::sqrt(L.length2), L.strength = std::pow(L.length, lines.p);
    L.sx = s[0], L.sy = s[1], L.fx = s[2] - s[0], L.fy = s[3] - s[1];
    L.source_length = std::sqrt(L.fx * L.fx + L.fy * L.fy);
  }
  const double b = lines.b;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, height), [&](const tbb::blocked_range<std::size_t>& rows) {
    for (std::size_t r = rows.begin(); r < rows.end(); ++r)
      for (std::size_t c = 0; c < width; ++c) {
        const double x = static_cast<double>(c), y = static_cast<double>(r);
        double sum_x = 0, sum_y = 0, total = 0;
        for (const Line& L : pre) {
          const double px = x - L.x0, py = y - L.y0;
          const double u = (px * L.ex + py * L.ey) / L.length2;
          const double v = (px * -L.ey + py * L.ex) / L.length;  // across: the perpendicular (-ey, ex)
          const double sx = L.sx + u * L.fx - v * L.fy / L.source_length;
          const double sy = L.sy + u * L.fy + v * L.fx / L.source_length;
          double distance;
          if (u < 0)
            distance = std::sqrt(px * px + py * py);
          else if (u > 1)
            distance = std::hypot(x - L.x1, y - L.y1);
          else
            distance = std::abs(v);
          const double base = L.strength / (lines.a + distance);
          const double weight = b == 2.0 ? base * base : b == 1.0 ? base : std::pow(base, b);
          sum_x += weight * (sx - x);
          sum_y += weight * (sy - y);
          total += weight;
        }
        const double tx = total > 0 ? x + sum_x / total : x, ty = total > 0 ? y + sum_y / total : y;
        sample(tx, ty, out + (r * width + c) * channels);
      }
  });
}

}  // namespace shapekit::animation
