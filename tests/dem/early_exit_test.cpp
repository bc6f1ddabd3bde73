// The pair pass's early exit (dem/force_kernel.h) skips list entries whose build-time gap is
// beyond what the displacements since the build can have closed. If that bound were too small,
// or the touching flags of skipped entries stale, pairs would touch without being evaluated (or
// keep a contact that ended): these tests count the touching pairs by brute force at every step
// and watch contacts that form late in a list's life.
#include <gtest/gtest.h>

#include "dem/simulation.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using testing::brute_force_touching;
using testing::make_state;
using testing::Sphere;

/// A granular gas collapsing into a pile, with contacts forming at every step: 200 particles
/// stirred with velocities of order 1 on a 6 d base. A 0.5 d skin keeps each list for hundreds
/// of steps, so most contacts form late in a list's life.
State stirred_gas(double rolling_friction) {
  return testing::stirred_bed({.box = 6.0,
                               .count = 200,
                               .skin = 0.5,
                               .speed = 1.0,
                               .rolling_friction = rolling_friction,
                               .seed = 17});
}

TEST(PairPassEarlyExit, EveryTouchingPairIsEvaluatedAtEveryStep) {
  // Both pair passes: the batched one and, with rolling resistance, the one contact at a time.
  // One thread: the bound is per row, so the split into blocks does not matter (and the
  // determinism tests show that two threads give the same bits).
  for (const double rolling : {0.0, 0.1}) {
    const State start = stirred_gas(rolling);
    Simulation simulation(start, 1, InstabilityLimits{});
    std::int64_t last_rebuild = 0, rebuilds = simulation.neighbor_rebuilds();
    std::size_t previous = simulation.touching_pairs();
    std::int64_t late_new_contacts = 0;  // contacts gained 100+ steps after a rebuild
    for (std::int64_t step = 1; step <= 1200; ++step) {
      simulation.advance(1);
      if (simulation.neighbor_rebuilds() != rebuilds) {
        rebuilds = simulation.neighbor_rebuilds();
        last_rebuild = step;
      }
      // The engine's flags after a step are those of its last pass, at these positions.
      const std::size_t touching = simulation.touching_pairs();
      ASSERT_EQ(touching, brute_force_touching(start, simulation.particles()))
          << "step " << step << ", rolling " << rolling;
      if (step - last_rebuild >= 100 && touching > previous) {
        late_new_contacts += static_cast<std::int64_t>(touching - previous);
      }
      previous = touching;
    }
    // The check has teeth: the lists lived long (2 rebuilds in 1200 steps) and about 150 net
    // contacts were gained 100 or more steps after a rebuild.
    EXPECT_GE(rebuilds, 2);
    EXPECT_GT(late_new_contacts, 100);
  }
}

TEST(PairPassEarlyExit, HeadOnPairMeetingLateInTheListsLifeRebounds) {
  // Gap 0.4 d closed by both spheres at speed 1: they meet after 0.2 tau, each 0.2 d (and
  // 0.02 d of fall) from where the list was built, below the rebuild threshold skin/2 = 0.25 d.
  // The pair touches only because both moved: a bound from one displacement (0.2 d) would skip
  // it, and the spheres would pass into each other instead of rebounding.
  SceneConfig scene = paper_scene(12.0, 2);
  scene.neighbor.skin = 0.5;
  Sphere a, b;
  a.position = Eigen::Vector3d(6.0 - 0.7, 5.0, 6.0);
  b.position = Eigen::Vector3d(6.0 + 0.7, 5.0, 6.0);
  a.velocity = Eigen::Vector3d(1.0, 0.0, 0.0);
  b.velocity = Eigen::Vector3d(-1.0, 0.0, 0.0);
  const State start = make_state(scene, {a, b}, false);
  Simulation simulation(start, 1, InstabilityLimits{});
  std::int64_t first_touch = -1;
  for (std::int64_t step = 1; step <= 3000 && first_touch < 0; ++step) {
    simulation.advance(1);
    ASSERT_EQ(simulation.touching_pairs(), brute_force_touching(start, simulation.particles()));
    if (simulation.touching_pairs() > 0) first_touch = step;
  }
  ASSERT_GT(first_touch, 0);
  EXPECT_EQ(simulation.neighbor_rebuilds(), 0);  // the list built at the start found it
  EXPECT_NEAR(simulation.time(), 0.2, 0.01);     // 0.4 d closed at a relative speed of 2
  simulation.advance(1000);                      // through the contact (~ 60 steps) and past it
  const Particles& p = simulation.particles();
  const std::size_t first = p.id[0] == 0 ? 0 : 1;
  // Sphere 0 came from the left at +1: it leaves to the left (e_n = 0.5 of the paper's scene
  // keeps about half the speed).
  EXPECT_LT(p.velocity[first].x(), -0.3);
  EXPECT_GT(p.velocity[1 - first].x(), 0.3);
  EXPECT_EQ(simulation.touching_pairs(), 0u);
}

TEST(PairPassEarlyExit, PartnerFromTheHeightBinAboveIsMet) {
  // The row bound takes the partners' displacements per height bin (dem/force_kernel.h): the
  // largest in the row's own bin and the bins next to it. Sphere a rests (but for free fall)
  // in the bin below b's (c, far to the side, sets the bins' origin: a is 1.5 d above it, b
  // 2.7 d, with bins 1.55 d wide), and b falls onto it from a gap of 0.2 d at speed 2: the pair
  // touches after 0.1 tau, with b 0.2 d from where the list was built (below the rebuild
  // threshold 0.25 d) and a only 0.005 d. The pair is in a's row (lower in the order); a bound
  // from a's own bin alone (a and c: 0.005 d each) would skip it, and b would sink into a.
  SceneConfig scene = paper_scene(12.0, 2);
  scene.neighbor.skin = 0.5;
  Sphere a, b, c;
  c.position = Eigen::Vector3d(2.0, 3.5, 6.0);
  a.position = Eigen::Vector3d(6.0, 5.0, 6.0);
  b.position = Eigen::Vector3d(6.0, 6.2, 6.0);
  b.velocity = Eigen::Vector3d(0.0, -2.0, 0.0);
  const State start = make_state(scene, {a, b, c}, false);
  Simulation simulation(start, 1, InstabilityLimits{});
  std::int64_t first_touch = -1;
  for (std::int64_t step = 1; step <= 3000 && first_touch < 0; ++step) {
    simulation.advance(1);
    ASSERT_EQ(simulation.touching_pairs(), brute_force_touching(start, simulation.particles()))
        << "step " << step;
    if (simulation.touching_pairs() > 0) first_touch = step;
  }
  ASSERT_GT(first_touch, 0);
  EXPECT_EQ(simulation.neighbor_rebuilds(), 0);  // the list built at the start found it
  EXPECT_NEAR(simulation.time(), 0.1, 0.01);     // 0.2 d closed at speed 2
  simulation.advance(300);                       // through the contact (~ 60 steps)
  const Particles& p = simulation.particles();
  Eigen::Vector3d v_a, v_b;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.id[k] == 0) v_a = p.velocity[k];
    if (p.id[k] == 1) v_b = p.velocity[k];
  }
  // They rebound (uniform gravity does not change the relative motion): b separates from a at
  // e_n = 0.5 times the approach speed 2. The calibrated restitution is exact within 0.5 %;
  // 0.02 is four times that of the rebound speed 1. Had the pass missed them, b would be
  // inside a, still approaching at 2.
  EXPECT_NEAR(v_b.y() - v_a.y(), 1.0, 0.02);
  EXPECT_EQ(simulation.touching_pairs(), 0u);
}

TEST(PairPassEarlyExit, FirstPassOfARestoredStateSeesEveryEntry) {
  // A State's contacts belong to the positions it was taken at, and a restored Simulation's
  // displacement maxima start afresh, so its first pass must see every entry: here a stored
  // contact whose pair has since parted (gap 0.3 d, both spheres where the list was built).
  // A bound from the displacements (per height bin or of all: about 0.0001 d after one step)
  // would skip the entry and keep the stale contact and its spring.
  SceneConfig scene = paper_scene(12.0, 2);
  scene.neighbor.skin = 0.5;
  Sphere a, b;
  a.position = Eigen::Vector3d(5.0, 5.0, 6.0);
  b.position = Eigen::Vector3d(6.3, 5.0, 6.0);
  State start = make_state(scene, {a, b}, false);
  start.list_reference_position = start.particles.position;
  start.contacts = {Contact{0, 1, Eigen::Vector3d(1e-3, 0.0, 0.0), Eigen::Vector3d::Zero()}};
  Simulation simulation(start, 1, InstabilityLimits{});
  ASSERT_EQ(simulation.touching_pairs(), 1u);  // as stored
  simulation.advance(1);
  EXPECT_EQ(simulation.touching_pairs(), brute_force_touching(start, simulation.particles()));
  EXPECT_EQ(simulation.touching_pairs(), 0u);
  EXPECT_TRUE(simulation.state().contacts.empty());
}

}  // namespace
}  // namespace chuteflow::dem
