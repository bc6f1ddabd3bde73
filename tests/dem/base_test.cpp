// The base layouts (dem/base.h): the disordered one covers the floor, is deterministic from the
// seed, and carries the grains resting on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "dem/base.h"
#include "dem/simulation.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

SceneConfig disordered(double box_x, double box_z, double base_diameter, std::uint64_t seed) {
  nlohmann::json config = paper_scene_json(box_x, 10);
  config["box_z"] = box_z;
  config["seed"] = seed;
  config["base"] = {{"diameter", base_diameter}, {"layout", "disordered"}};
  return SceneConfig::from_json(config);
}

double periodic(double delta, double period) {
  return delta - period * std::round(delta / period);
}

/// The largest horizontal distance from a point of the floor (a grid of 1/50 d_b, offset from
/// the generator's) to its nearest base centre.
double covering_radius(const SceneConfig& scene, const std::vector<Eigen::Vector3d>& base) {
  const double step = scene.base.diameter / 50.0;
  double worst = 0.0;
  for (double x = 0.3 * step; x < scene.box_x; x += step) {
    for (double z = 0.7 * step; z < scene.box_z; z += step) {
      double nearest = INFINITY;
      for (const Eigen::Vector3d& c : base) {
        nearest = std::min(nearest, std::hypot(periodic(x - c.x(), scene.box_x),
                                               periodic(z - c.z(), scene.box_z)));
      }
      worst = std::max(worst, nearest);
    }
  }
  return worst;
}

// A grain of the smallest radius r passes a column only if every base centre lies farther than
// r_b + r from it; with the centres' heights spread over r_b, the neighbouring columns' blocked
// heights overlap only within sqrt((r_b + r)^2 - r_b^2 / 4) of a centre: the floor is covered
// to that radius, for the paper's base and for a smaller one in a box that no lattice tiles.
TEST(DisorderedBase, CoversTheFloorSoThatNoGrainFallsThrough) {
  for (const SceneConfig& scene : {disordered(20.0, 20.0, 2.0, 1), disordered(9.3, 7.1, 1.0, 5)}) {
    const std::vector<Eigen::Vector3d> base = make_base(scene);
    const double r_b = 0.5 * scene.base.diameter;
    const double reach = r_b + 0.5 * (1.0 - scene.polydispersity);
    const double covering = covering_radius(scene, base);
    EXPECT_LE(covering, std::sqrt(reach * reach - 0.25 * r_b * r_b))
        << "box " << scene.box_x << " x " << scene.box_z;
    // The figures of docs/dem.md.
    std::cout << scene.box_x << " x " << scene.box_z << ", d_b = " << scene.base.diameter << ": "
              << base.size() << " spheres, every point within " << covering << " of a centre\n";
    double low = 0.0, high = -INFINITY;
    for (const Eigen::Vector3d& c : base) {
      EXPECT_GE(c.x(), 0.0);
      EXPECT_LT(c.x(), scene.box_x);
      EXPECT_GE(c.z(), 0.0);
      EXPECT_LT(c.z(), scene.box_z);
      low = std::min(low, c.y());
      high = std::max(high, c.y());
    }
    // A rough layer: the centres spread over (nearly) one base radius below y = 0.
    EXPECT_GE(low, -r_b);
    EXPECT_LE(high, 0.0);
    EXPECT_GT(high - low, 0.9 * r_b);
    // Close-ish: about as many spheres as a square lattice's, up to a close-packed one's.
    const double square = scene.box_x * scene.box_z / (scene.base.diameter * scene.base.diameter);
    EXPECT_GT(static_cast<double>(base.size()), 0.9 * square);
    EXPECT_LT(static_cast<double>(base.size()), 1.6 * square);
  }
}

TEST(DisorderedBase, IsDeterministicFromTheSeed) {
  const std::vector<Eigen::Vector3d> first = make_base(disordered(20.0, 20.0, 2.0, 1));
  EXPECT_EQ(make_base(disordered(20.0, 20.0, 2.0, 1)), first);
  EXPECT_NE(make_base(disordered(20.0, 20.0, 2.0, 2)), first);
}

// 64 of the smallest grains dropped from just above the highest base tops come to rest on the
// base: none falls through, and the base carries their whole weight.
TEST(DisorderedBase, GrainsRestingOnItFeelTheBase) {
  const SceneConfig scene = disordered(10.0, 10.0, 2.0, 3);
  const double r = 0.5 * (1.0 - scene.polydispersity);
  std::vector<testing::Sphere> grains;
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 8; ++k) {
      grains.push_back({.position = Eigen::Vector3d(0.6 + 1.25 * i, 1.0 + r + 0.1, 0.6 + 1.25 * k),
                        .radius = r});
    }
  }
  Simulation simulation(testing::make_state(scene, grains, true), 1, InstabilityLimits{});
  simulation.advance(std::llround(40.0 / simulation.dt()));
  const State state = simulation.state();
  const double lowest_centre = -0.5 * scene.base.diameter;
  double weight = 0.0;
  for (std::size_t k = 0; k < state.particles.size(); ++k) {
    EXPECT_GT(state.particles.position[k].y(), lowest_centre) << "grain " << k << " fell through";
    EXPECT_LT(state.particles.velocity[k].norm(), 1e-2) << "grain " << k << " is not at rest";
    weight += state.particles.mass[k];
  }
  double carried = 0.0;
  for (const Contact& contact : state.contacts) {
    if (contact.partner < 0) carried += contact.force.y();
  }
  // At rest the base's push balances gravity; the residual motion (< 1e-2 sqrt(g d)) moves it by
  // far less than 1 %.
  EXPECT_NEAR(carried, weight, 0.01 * weight);
}

}  // namespace
}  // namespace chuteflow::dem
