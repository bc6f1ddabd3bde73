// Small scenes and hand-built states for the engine tests.
#pragma once

#include <Eigen/Core>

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

/// Bitwise equality of two vectors of doubles (or of Eigen vectors).
template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace chuteflow::dem::testing
