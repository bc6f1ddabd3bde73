// The neighbour list lives through the mean flow (dem/relative_motion.h): it is rebuilt only
// when the particles' motion relative to each other, or a particle's motion towards a base
// sphere, may have closed an unlisted gap. If that bound were too loose, pairs would touch
// without being in the list: these tests count the touching pairs by brute force at every
// step of flows that advect and shear fast.
#include "dem/relative_motion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dem/simulation.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using testing::brute_force_touching;

TEST(DisplacementBins, ATranslationHasNoRelativeMotion) {
  DisplacementBins bins;
  DisplacementBins::OpenBox box;
  bins.reset(4, 1.0);
  for (std::int32_t b = 0; b < 4; ++b) bins.add(box, b, Eigen::Vector3d(7.0, -1.0, 2.0));
  bins.flush(box);
  const RelativeMotion motion = bins.motion(0.0);
  EXPECT_EQ(motion.spread, 0.0);  // exact: every bin's box is the one point
  EXPECT_EQ(motion.strain, 0.0);
  EXPECT_FALSE(motion.may_have_missed_a_pair(0.3, 1.05));
}

TEST(DisplacementBins, ASimpleShearGivesItsStrain) {
  // dx = (0.1 y, 0, 0) for particles at heights y = b + 0.25 and b + 0.75 in bins b = 0..9:
  // each bin's box is 0.05 long (E = 0.025), the centres step by 0.1 per bin (J = 0.1), so
  // spread = 2 E + J = 0.15 and strain = J / w = 0.1. Tolerance: rounding of a few operations.
  DisplacementBins bins;
  DisplacementBins::OpenBox box;
  bins.reset(10, 1.0);
  for (std::int32_t b = 0; b < 10; ++b) {
    for (const double y : {b + 0.25, b + 0.75}) bins.add(box, b, Eigen::Vector3d(0.1 * y, 0.0, 0.0));
  }
  bins.flush(box);
  const RelativeMotion motion = bins.motion(0.0);
  EXPECT_NEAR(motion.spread, 0.15, 1e-12);
  EXPECT_NEAR(motion.strain, 0.1, 1e-12);
  // A pair 1.35 apart at the build (contact 1.05 + skin 0.3) may have closed 0.15 + 0.135.
  EXPECT_FALSE(motion.may_have_missed_a_pair(0.3, 1.05));
  EXPECT_TRUE(motion.may_have_missed_a_pair(0.28, 1.05));
  // The reach solves gap = spread + strain (gap + contact): (0.15 + 0.105) / 0.9.
  EXPECT_NEAR(motion.reach(1.05), 0.255 / 0.9, 1e-12);
}

TEST(DisplacementBins, ABinMetAgainAfterAnotherKeepsBothVisits) {
  // A thread bins its particles in list order, which follows the height bins only roughly
  // (the list's layers are not the bins), so it may come back to a bin it has closed.
  DisplacementBins bins;
  DisplacementBins::OpenBox box;
  bins.reset(2, 1.0);
  bins.add(box, 0, Eigen::Vector3d(0.0, 0.0, 0.0));
  bins.add(box, 1, Eigen::Vector3d(0.0, 0.0, 0.0));
  bins.add(box, 0, Eigen::Vector3d(0.2, 0.0, 0.0));
  bins.flush(box);
  // Bin 0 spans 0..0.2 in x: E = 0.1, centre 0.1; bin 1 a point at 0: J = 0.1.
  EXPECT_NEAR(bins.motion(0.0).spread, 0.3, 1e-12);
}

TEST(DisplacementBins, EmptyBinsSpreadTheJumpOverTheirWidth) {
  DisplacementBins bins;
  DisplacementBins::OpenBox box;
  bins.reset(5, 1.0);
  bins.add(box, 0, Eigen::Vector3d(0.0, 0.0, 0.0));
  bins.add(box, 4, Eigen::Vector3d(0.0, 0.0, 0.4));  // 0.4 over four bins: J = 0.1
  bins.flush(box);
  const RelativeMotion motion = bins.motion(0.0);
  EXPECT_NEAR(motion.spread, 0.1, 1e-12);
  EXPECT_NEAR(motion.strain, 0.1, 1e-12);
  DisplacementBins other;
  DisplacementBins::OpenBox other_box;
  other.reset(5, 1.0);
  other.add(other_box, 4, Eigen::Vector3d(0.0, 0.0, 0.6));  // another thread's particle in bin 4
  other.flush(other_box);
  bins.combine(other);
  // Bin 4 now spans 0.4..0.6 in z: E = 0.1, centre 0.5, J = 0.125.
  EXPECT_NEAR(bins.motion(0.0).spread, 0.2 + 0.125, 1e-12);
  EXPECT_GE(bins.motion(1e-6).spread, bins.motion(0.0).spread + 3e-6);  // the margin counts
}

/// A stirred pile (200 grains, 6 d base, skin 0.5 d, random velocities up to `stir` per
/// component) given a mean flow u(y) = (u0 + rate (y - 10), 0, 0), lifted by `lift` above the
/// base.
State sheared_pile(double stir, double surface_speed, double rate, double lift) {
  State state = testing::stirred_bed(
      {.box = 6.0, .count = 200, .skin = 0.5, .speed = stir, .seed = 23});
  for (std::size_t k = 0; k < state.particles.size(); ++k) {
    Eigen::Vector3d& x = state.particles.position[k];
    x.y() += lift;
    state.particles.velocity[k].x() += surface_speed + rate * (x.y() - lift - 10.0);
  }
  return state;
}

/// Steps the state, checks the touching pairs against brute force at every step, and returns
/// the rebuilds and the largest absolute speed seen.
struct CheckedRun {
  std::int64_t rebuilds = 0;
  double max_speed = 0.0;
  std::int64_t steps = 0;
  std::int64_t late_contacts = 0;  // touching pairs summed over steps 50+ after a rebuild
};
CheckedRun run_checked(const State& start, std::int64_t steps) {
  Simulation simulation(start, 1, InstabilityLimits{});
  CheckedRun run;
  std::int64_t last_rebuild = 0;
  for (std::int64_t step = 1; step <= steps; ++step) {
    const std::int64_t rebuilds = simulation.neighbor_rebuilds();
    simulation.advance(1);
    if (simulation.neighbor_rebuilds() != rebuilds) last_rebuild = step;
    for (const Eigen::Vector3d& v : simulation.particles().velocity) {
      run.max_speed = std::max(run.max_speed, v.norm());
    }
    const std::size_t touching = simulation.touching_pairs();
    EXPECT_EQ(touching, brute_force_touching(start, simulation.particles())) << "step " << step;
    if (step - last_rebuild >= 50) run.late_contacts += static_cast<std::int64_t>(touching);
    if (::testing::Test::HasFailure()) break;
  }
  run.rebuilds = simulation.neighbor_rebuilds();
  run.steps = steps;
  ::testing::Test::RecordProperty("rebuilds", std::to_string(run.rebuilds));
  ::testing::Test::RecordProperty("max_speed", std::to_string(run.max_speed));
  ::testing::Test::RecordProperty("late_contacts", std::to_string(run.late_contacts));
  return run;
}

/// Rebuilds the list at skin / 2 of absolute motion would need, at least.
double absolute_rebuilds(const State& start, const CheckedRun& run) {
  const double time_per_rebuild = 0.5 * start.scene.neighbor.skin / run.max_speed;
  return static_cast<double>(run.steps) * start.dt / time_per_rebuild;
}

TEST(RelativeMotion, AnAdvectedShearedPileKeepsItsListAndMissesNoContact) {
  // Far above the base (no base sphere within reach), advected at 20 sqrt(g d) and sheared at
  // 3 / tau: the absolute bound would rebuild every ~ 0.25 / 30 tau; the relative one waits for
  // the shear and the random motion to close 0.5 d. The shear dominates the random motion, so
  // that a bound without the bins' strain would miss pairs.
  const State start = sheared_pile(0.3, 20.0, 3.0, 10.0);
  const CheckedRun run = run_checked(start, 3000);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const double absolute = absolute_rebuilds(start, run);
  // The test has teeth: the grains crossed the skin many times, and touched late in the lists'
  // lives (pair-steps 50 or more steps after a rebuild).
  EXPECT_GT(absolute, 60.0);
  EXPECT_GT(run.late_contacts, 5000);
  // Measured: 21 rebuilds where the absolute bound needs about 65.
  EXPECT_LT(static_cast<double>(run.rebuilds), absolute / 2.0)
      << run.rebuilds << " rebuilds, the absolute bound would need " << absolute;
}

TEST(RelativeMotion, APileSlidingOverTheBaseMeetsEveryBaseSphere) {
  // On the bumpy base at 20 sqrt(g d): grains meet base spheres all the time, and the base
  // spheres do not move with them, so the list must be rebuilt before any grain has moved as
  // far as an unlisted base sphere was (a skin, for those in reach of the base).
  const State start = sheared_pile(1.0, 20.0, 0.0, 0.0);
  const CheckedRun run = run_checked(start, 3000);
  ASSERT_FALSE(::testing::Test::HasFailure());
  // Rebuilt at least every skin of motion at the largest speed, and not at every skin / 2
  // (measured: 39 rebuilds where the absolute bound needs about 83).
  const double absolute = absolute_rebuilds(start, run);
  EXPECT_GT(run.late_contacts, 5000);  // base and pair contacts late in the lists' lives
  EXPECT_GT(static_cast<double>(run.rebuilds), absolute / 4.0)
      << run.rebuilds << " rebuilds, the absolute bound would need " << absolute;
  EXPECT_LT(static_cast<double>(run.rebuilds), absolute)
      << run.rebuilds << " rebuilds, the absolute bound would need " << absolute;
}

TEST(RelativeMotion, AGrainThatJumpsPastTheBoundInOneStepIsBinnedAfterTheDrift) {
  // A grain shot above a stirred pile at 0.3 d per step: right after each rebuild its first
  // drift (not binned: the largest displacement was 0) takes it past skin / 2 = 0.25 d, so
  // the positions are binned after the drift. The decision must be the one the drift's bins
  // would give: every pair is still found, and one, two and three threads keep the same bits.
  State start = sheared_pile(0.3, 0.0, 0.0, 0.0);
  start.particles.position.back() = Eigen::Vector3d(3.0, 14.0, 3.0);
  start.particles.velocity.back() = Eigen::Vector3d(0.3 / start.dt, 0.0, 0.01 / start.dt);
  const CheckedRun run = run_checked(start, 600);
  ASSERT_FALSE(::testing::Test::HasFailure());
  // Far above the pile the bullet closes no gap by the relative bound for a few steps, but
  // its displacement grows the bins' jump: a rebuild every ~4 steps (measured: 150), and each
  // is followed by a step that bins after the drift.
  EXPECT_GT(run.rebuilds, 100);
  Simulation one(start, 1, InstabilityLimits{});
  one.advance(600);
  for (const int threads : {2, 3}) {
    Simulation more(start, threads, InstabilityLimits{});
    more.advance(600);
    EXPECT_TRUE(testing::bitwise_equal(one.particles().position, more.particles().position))
        << threads << " threads";
    EXPECT_EQ(one.neighbor_rebuilds(), more.neighbor_rebuilds());
  }
}

TEST(RelativeMotion, TwoGrainsInAShearMeetAcrossHeightBins) {
  // One grain in each of two height bins (bins are 1.55 d high: the scene's largest diameter
  // plus the skin), so each bin's box is a point (E = 0) and only the change between the bins'
  // centres (J) sees that they approach: grains of 1.8 d at 20 sqrt(g d) against each other
  // (fast enough for the relative bound to be used), 1.6 d apart in height, 0.51 d apart in
  // gap (beyond the 0.5 d skin, so not listed). The absolute bound fails once each has moved
  // 0.25 d, long before they meet; the bins' boxes alone would never see them approach.
  SceneConfig scene = paper_scene(12.0, 2);
  scene.neighbor.skin = 0.5;
  testing::Sphere a, b;
  a.radius = b.radius = 0.9;
  const double offset = std::sqrt(2.31 * 2.31 - 1.6 * 1.6);
  a.position = Eigen::Vector3d(6.0 - offset / 2, 20.0, 6.0);
  b.position = Eigen::Vector3d(6.0 + offset / 2, 21.6, 6.0);
  a.velocity = Eigen::Vector3d(10.0, 0.0, 0.0);
  b.velocity = Eigen::Vector3d(-10.0, 0.0, 0.0);
  const State start = testing::make_state(scene, {a, b}, true);
  Simulation simulation(start, 1, InstabilityLimits{});
  ASSERT_EQ(simulation.neighbor_pairs(), 0u);
  std::int64_t touching_steps = 0;
  for (std::int64_t step = 1; step <= 2000; ++step) {
    simulation.advance(1);
    ASSERT_EQ(simulation.touching_pairs(), brute_force_touching(start, simulation.particles()))
        << "step " << step;
    touching_steps += static_cast<std::int64_t>(simulation.touching_pairs());
  }
  EXPECT_GT(touching_steps, 10);  // they met (a contact lasts tens of steps)
  const Particles& p = simulation.particles();
  const std::size_t first = p.id[0] == 0 ? 0 : 1;
  EXPECT_LT(p.velocity[first].x(), 9.5);  // the glancing collision slowed the first grain
}

}  // namespace
}  // namespace chuteflow::dem
