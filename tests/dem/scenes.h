// Small scenes and hand-built states for the engine tests.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstring>
#include <vector>

#include "dem/base.h"
#include "dem/drivers/settle.h"
#include "dem/presets.h"
#include "dem/rng.h"
#include "dem/scene.h"
#include "dem/state.h"
#include "dem/time_step.h"

namespace chuteflow::dem::testing {

struct Sphere {
  Eigen::Vector3d position;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  double radius = 0.5;
};

/// A state holding exactly these spheres (ids in the given order), at rest forces m g, with the
/// scene's base when with_base, none otherwise.
inline State make_state(const SceneConfig& scene, const std::vector<Sphere>& spheres,
                        bool with_base, double theta_rad = 0.0) {
  State state;
  state.scene = scene;
  state.scene.particle_count = static_cast<std::int64_t>(spheres.size());
  state.dt = resolve_time_step(scene);
  state.theta_rad = theta_rad;
  if (with_base) state.base_position = make_base(scene);
  state.base_radius = scene.base.diameter / 2.0;
  Particles& p = state.particles;
  const Eigen::Vector3d g(std::sin(theta_rad), -std::cos(theta_rad), 0.0);
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const double d = 2.0 * spheres[k].radius;
    p.id.push_back(static_cast<std::int32_t>(k));
    p.position.push_back(spheres[k].position);
    p.velocity.push_back(spheres[k].velocity);
    p.angular_velocity.push_back(spheres[k].angular_velocity);
    p.radius.push_back(spheres[k].radius);
    p.mass.push_back(d * d * d);
    p.force.push_back(d * d * d * g);
    p.torque.push_back(Eigen::Vector3d::Zero());
  }
  return state;
}

/// A stirred bed: `count` particles on a dense insertion lattice (gaps below 0.1 d) lowered onto
/// the base of a box x box scene and given random velocities of up to `speed` per component, so
/// that they collide at once and pile up under gravity.
struct StirredBed {
  double box = 8.0;
  std::int64_t count = 400;
  double skin = 0.15;
  double speed = 0.5;
  double rolling_friction = 0.0;
  std::uint64_t seed = 99;
};

inline State stirred_bed(const StirredBed& bed) {
  SceneConfig scene = paper_scene(bed.box, bed.count);
  scene.neighbor.skin = bed.skin;
  scene.insertion.spacing = 1.0;
  scene.contact.rolling_friction = bed.rolling_friction;
  State state = insert_particles(scene);
  PortableRng rng(bed.seed);
  for (std::size_t k = 0; k < state.particles.size(); ++k) {
    state.particles.position[k].y() -= 0.5;  // the lowest layer just clears the base tops
    state.particles.velocity[k] =
        bed.speed * Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  return state;
}

/// The touching pairs (flowing and base) at the particles' positions, by brute force, with the
/// engine's arithmetic: branch x_i - x_j + minimum-image shift, |branch|^2 < (r_i + r_j)^2.
inline std::size_t brute_force_touching(const State& state, const Particles& p) {
  const double box_x = state.scene.box_x, box_z = state.scene.box_z;
  const auto shift = [](double delta, double length) {
    if (delta > 0.5 * length) return -1;
    if (delta < -0.5 * length) return 1;
    return 0;
  };
  const auto touches = [&](const Eigen::Vector3d& x_i, const Eigen::Vector3d& x_j, double r_sum) {
    Eigen::Vector3d branch = x_i - x_j;
    branch.x() += shift(branch.x(), box_x) * box_x;
    if (std::fabs(branch.x()) >= r_sum) return false;  // exact: |b|^2 >= b_x^2 in floats too
    branch.z() += shift(branch.z(), box_z) * box_z;
    return branch.squaredNorm() < r_sum * r_sum;
  };
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      count += touches(p.position[i], p.position[j], p.radius[i] + p.radius[j]) ? 1 : 0;
    }
    for (const Eigen::Vector3d& base : state.base_position) {
      count += touches(p.position[i], base, p.radius[i] + state.base_radius) ? 1 : 0;
    }
  }
  return count;
}

/// Bitwise equality of two vectors of doubles (or of Eigen vectors).
template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace chuteflow::dem::testing
