// Small scenes and hand-built states for the engine tests.
#pragma once

#include <Eigen/Core>

#include <cstring>
#include <vector>

#include "dem/base.h"
#include "dem/presets.h"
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

/// Bitwise equality of two vectors of doubles (or of Eigen vectors).
template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace chuteflow::dem::testing
