// Integrator invariants: energy without dissipation, momentum, periodic images, instability.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dem/drivers/settle.h"
#include "dem/errors.h"
#include "dem/rng.h"
#include "dem/simulation.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using testing::make_state;
using testing::Sphere;

double minimum_image(double delta, double length) {
  return delta - length * std::round(delta / length);
}

/// Kinetic + gravitational (theta = 0: m y) + Hertz elastic energy, U = (8/15) E* sqrt(R*)
/// delta^{5/2} per contact, the integral of F_n = (4/3) E* sqrt(R*) delta^{3/2}.
double total_energy(const State& state) {
  const Particles& p = state.particles;
  double energy = 0.0;
  std::vector<std::size_t> slot(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    slot[static_cast<std::size_t>(p.id[k])] = k;
    energy += 0.5 * p.mass[k] * p.velocity[k].squaredNorm() +
              0.5 * p.inertia(k) * p.angular_velocity[k].squaredNorm() +
              p.mass[k] * p.position[k].y();
  }
  const double nu = state.scene.contact.poisson_ratio;
  const double e_star = state.scene.contact.young_modulus / (2.0 * (1.0 - nu * nu));
  for (const Contact& c : state.contacts) {
    const std::size_t i = slot[static_cast<std::size_t>(c.id)];
    const bool base = c.partner < 0;
    const Eigen::Vector3d x_j = base ? state.base_position[static_cast<std::size_t>(-1 - c.partner)]
                                     : p.position[slot[static_cast<std::size_t>(c.partner)]];
    const double r_j =
        base ? state.base_radius : p.radius[slot[static_cast<std::size_t>(c.partner)]];
    Eigen::Vector3d branch = p.position[i] - x_j;
    branch.x() = minimum_image(branch.x(), state.scene.box_x);
    branch.z() = minimum_image(branch.z(), state.scene.box_z);
    const double overlap = p.radius[i] + r_j - branch.norm();
    if (overlap <= 0.0) continue;
    const double r_eff = p.radius[i] * r_j / (p.radius[i] + r_j);
    energy += (8.0 / 15.0) * e_star * std::sqrt(r_eff) * std::pow(overlap, 2.5);
  }
  return energy;
}

/// n random spheres in a dilute cloud above y = y0 with random velocities of order 1.
std::vector<Sphere> random_cloud(std::uint64_t seed, int n, double box, double y0) {
  PortableRng rng(seed);
  std::vector<Sphere> spheres;
  const int per_row = static_cast<int>(box / 1.5);
  for (int k = 0; k < n; ++k) {
    Sphere s;
    s.radius = rng.uniform(0.475, 0.525);
    s.position = Eigen::Vector3d((k % per_row + 0.5) * 1.5, y0 + 1.5 * (k / (per_row * per_row)),
                                 ((k / per_row) % per_row + 0.5) * 1.5);
    s.velocity = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    spheres.push_back(s);
  }
  return spheres;
}

TEST(Integrator, ConservesEnergyWithoutDissipation) {
  SceneConfig scene = paper_scene(6.0, 1);
  scene.contact.restitution = 1.0;
  scene.contact.friction = 0.0;
  State start = make_state(scene, random_cloud(3, 60, 6.0, 2.0), true);
  Simulation simulation(std::move(start), 1, InstabilityLimits{});
  const double e0 = total_energy(simulation.state());
  double worst = 0.0;
  // 20000 steps = 6.4 sqrt(d/g): the spheres fall onto the base and onto each other, hundreds
  // of Hertz contacts of ~50 steps each.
  for (int chunk = 0; chunk < 40; ++chunk) {
    simulation.advance(500);
    worst = std::max(worst, std::fabs(total_energy(simulation.state()) - e0));
  }
  EXPECT_GT(simulation.neighbor_rebuilds(), 0);
  // Velocity Verlet is symplectic: with e_n = 1 and mu = 0 the energy error stays bounded, of
  // order (dt / t_c)^2 ~ 4e-4 of the collision energy (~ 1 m g d per sphere), with no drift;
  // measured: 8e-5 m g d per sphere. 5e-4 leaves room for other seeds and fails on any real
  // dissipation (e_n = 0.99 loses ~2 % of the collision energy at every contact).
  EXPECT_LT(worst / 60.0, 5e-4) << "worst energy error " << worst;
  RecordProperty("worst_energy_error_per_sphere", std::to_string(worst / 60.0));
}

TEST(Integrator, ConservesMomentumWithoutBase) {
  // No base: only pair forces, which cancel pair by pair, and gravity, which adds M g t.
  SceneConfig scene = paper_scene(6.0, 1);
  State start = make_state(scene, random_cloud(5, 100, 6.0, 1.0), false, 0.3);
  Simulation simulation(std::move(start), 2, InstabilityLimits{});
  const auto momentum = [](const Particles& p) {
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    double mass = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      total += p.mass[k] * p.velocity[k];
      mass += p.mass[k];
    }
    return std::pair{total, mass};
  };
  const auto [p0, mass] = momentum(simulation.particles());
  simulation.advance(5000);
  const auto [p1, unused] = momentum(simulation.particles());
  EXPECT_GT(simulation.touching_pairs() + simulation.neighbor_rebuilds(), 0u);
  const Eigen::Vector3d expected = p0 + mass * simulation.time() * gravity_vector(0.3);
  // Round-off only: 5000 steps of sums of ~100 terms of size ~1 give ~1e-11.
  EXPECT_LT((p1 - expected).norm(), 1e-9) << (p1 - expected).transpose();
}

/// Two frictional spheres colliding obliquely and spinning, centred at `centre`.
std::vector<Sphere> oblique_pair(const Eigen::Vector3d& centre) {
  Sphere a, b;
  a.position = centre + Eigen::Vector3d(-0.52, 0.0, -0.2);
  b.position = centre + Eigen::Vector3d(0.52, 0.05, 0.2);
  a.velocity = Eigen::Vector3d(1.0, 0.0, 0.3);
  b.velocity = Eigen::Vector3d(-1.0, 0.0, -0.3);
  a.angular_velocity = Eigen::Vector3d(0.0, 2.0, 1.0);
  b.radius = 0.51;
  return {a, b};
}

TEST(Integrator, PairAcrossPeriodicBoundariesActsAsInTheInterior) {
  // The interior pair keeps one list through the contact (skin 2: no rebuild in 600 steps at
  // speed ~1); the corner pair straddles x = 0 and z = box_z with skin 0.02, so the list is
  // rebuilt, positions wrapped and particles reordered several times while the spheres touch.
  // The tangential spring must carry over every time for the two runs to agree.
  const auto run = [](const Eigen::Vector3d& centre, double skin) {
    SceneConfig scene = paper_scene(12.0, 2);
    scene.neighbor.skin = skin;
    Simulation simulation(make_state(scene, oblique_pair(centre), false), 1, InstabilityLimits{});
    simulation.advance(600);  // through the whole contact (~ 60 steps) and past it
    return simulation;
  };
  const Simulation interior = run(Eigen::Vector3d(6.0, 5.0, 6.0), 2.0);
  const Simulation corner = run(Eigen::Vector3d(0.0, 5.0, 12.0), 0.02);
  EXPECT_EQ(interior.neighbor_rebuilds(), 0);
  EXPECT_GT(corner.neighbor_rebuilds(), 2);
  const auto by_id = [](const Simulation& s, std::int32_t id) {
    const Particles& p = s.particles();
    return static_cast<std::size_t>(std::find(p.id.begin(), p.id.end(), id) - p.id.begin());
  };
  for (std::int32_t id = 0; id < 2; ++id) {
    const std::size_t a = by_id(interior, id), b = by_id(corner, id);
    // Coordinates near 0 and 12 carry other round-off than those near 6 (ulps ~1e-15), so the
    // runs agree to round-off amplified through one contact, not bitwise: 1e-10.
    EXPECT_LT((interior.particles().velocity[a] - corner.particles().velocity[b]).norm(), 1e-10);
    EXPECT_LT(
        (interior.particles().angular_velocity[a] - corner.particles().angular_velocity[b]).norm(),
        1e-10);
  }
  // The collision happened and friction acted: sphere 1 started without spin.
  EXPECT_GT(interior.particles().angular_velocity[by_id(interior, 1)].norm(), 0.1);
}

TEST(Integrator, TooLargeTimeStepRaisesUnstableErrorNamingDt) {
  SceneConfig scene = paper_scene(6.0, 40);
  scene.time_step.dt_fraction = 1.0;  // dt = t_c: the contacts cannot be resolved
  SettleOptions options;
  try {
    settle(scene, options);
    FAIL() << "no UnstableError";
  } catch (const UnstableError& error) {
    EXPECT_THAT(error.what(), ::testing::HasSubstr("dt = "));
    EXPECT_THAT(error.what(), ::testing::HasSubstr("too large for E = "));
    EXPECT_THAT(error.what(), ::testing::HasSubstr("scene.time_step.dt_fraction"));
  }
}

}  // namespace
}  // namespace chuteflow::dem
