// The engine's verdicts (dem/stability.h): hard scenes run and are measured, numerical failures
// stop with their cause named.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "dem/errors.h"
#include "dem/serialization.h"
#include "dem/simulation.h"
#include "dem/stability.h"
#include "dem/time_step.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using ::testing::HasSubstr;

/// One grain of diameter d falling head on onto one fixed base sphere of diameter 2 d at
/// `speed`, under vertical gravity, E = 1e7 Pa, e_n = 0.5, dt = tau / 3120 (about t_c / 50, the
/// scene of bench/vs-liggghts/two_body.cpp).
State base_impact(double speed, std::string_view damping) {
  nlohmann::json config = paper_scene_json(10.0, 1);
  config["polydispersity"] = 0.0;
  config["contact"]["damping"] = damping;
  config["time_step"] = {{"dt", 1.0 / kLiggghtsComparisonStepsPerTau}};
  config["neighbor"] = {{"skin", 0.5}};
  const SceneConfig scene = SceneConfig::from_json(config);
  testing::Sphere grain;
  grain.position = Eigen::Vector3d(5.0, 1.51, 5.0);
  grain.velocity = Eigen::Vector3d(0.0, -speed, 0.0);
  State state = testing::make_state(scene, {grain}, false);
  state.base_position = {Eigen::Vector3d(5.0, 0.0, 5.0)};
  state.base_radius = 1.0;
  return state;
}

struct Rebound {
  double restitution = 0.0;  // rebound speed / impact speed
  ContactStatistics figures;
};

Rebound rebound_after(State start) {
  Simulation simulation(std::move(start), 1, InstabilityLimits{});
  bool touched = false;
  for (int chunk = 0; chunk < 300; ++chunk) {
    simulation.advance(2);
    const bool touching = simulation.touching_pairs() > 0;
    touched = touched || touching;
    if (touched && !touching) break;
  }
  const ContactStatistics& figures = simulation.contact_statistics();
  return {simulation.particles().velocity[0].y() / figures.max_impact_speed, figures};
}

// An overlap of 0.1 d is what Hertz gives at about 40 sqrt(g d) against the base: the old
// default stop. Both are accurate collisions (> 30 steps): e within 4 % of e_n = 0.5 (the
// LIGGGHTS law gives 0.492 in LIGGGHTS at 45, docs/contact.md; gravity over the contact changes
// the rebound by < 1e-3 of it).
TEST(Verdicts, BaseImpactsAt40And45AreNotUnstableAndReboundWithTheirRestitution) {
  for (const std::string_view damping : {"calibrated", "liggghts"}) {
    for (const double speed : {40.0, 45.0}) {
      SCOPED_TRACE(std::string(damping) + " at " + std::to_string(speed));
      const Rebound rebound = rebound_after(base_impact(speed, damping));
      EXPECT_NEAR(rebound.restitution, 0.5, 0.02);
      EXPECT_NEAR(rebound.figures.max_impact_speed, speed, 0.01 * speed);
      EXPECT_GT(rebound.figures.max_overlap, 0.095);  // the overlap the old stop fired at
      EXPECT_GT(rebound.figures.above_10_percent + rebound.figures.above_5_percent, 0);
      EXPECT_EQ(rebound.figures.collisions, 1);
      EXPECT_EQ(rebound.figures.gaining_collisions, 0);
    }
  }
}

/// The paper's grains (E = 1e7 Pa, e_n = 0.5, dt = t_c / 50) stirred at up to `speed` per
/// component in a dense bed on the base: a burst of collisions at tens of sqrt(g d).
State burst(double speed) {
  testing::StirredBed bed;
  bed.speed = speed;
  bed.skin = 0.5;
  return testing::stirred_bed(bed);
}

TEST(Verdicts, DenseBurstOfFastCollisionsIsNotUnstable) {
  Simulation simulation(burst(25.0), 2, InstabilityLimits{});
  ASSERT_NO_THROW(simulation.advance(1500));
  const ContactStatistics& figures = simulation.contact_statistics();
  // A 38 degree flow's impacts: pairs meeting at 40-50 sqrt(g d), overlaps beyond 5 % of d.
  EXPECT_GT(figures.max_impact_speed, 40.0);
  EXPECT_GT(figures.max_overlap, 0.05);
  EXPECT_GT(figures.above_5_percent, 0);
  EXPECT_GT(figures.collisions, 1000);
  // Rebounds faster than twice the impact come only from a neighbour's push: rare (0.4 % here).
  EXPECT_LT(static_cast<double>(figures.gaining_collisions),
            0.02 * static_cast<double>(figures.collisions));
  EXPECT_GE(figures.contact_steps, figures.above_5_percent);
  EXPECT_GE(figures.above_5_percent, figures.above_10_percent);
}

TEST(Verdicts, TimeStepFarAboveTheContactTimeIsUnstableNamingTheBound) {
  State start = burst(2.0);
  start.dt = 2.0 * characteristic_contact_time(start.scene.contact);
  start.scene.time_step.dt = start.dt;
  try {
    Simulation simulation(std::move(start), 1, InstabilityLimits{});
    simulation.advance(2000);
    FAIL() << "no UnstableError";
  } catch (const UnstableError& error) {
    EXPECT_THAT(error.what(), HasSubstr("above the stability bound of velocity Verlet"));
    EXPECT_THAT(error.what(), HasSubstr("normal impact at"));
    EXPECT_THAT(error.what(), HasSubstr("scene.time_step.dt"));
  }
}

TEST(Verdicts, AnExplicitOverlapStopStillStops) {
  InstabilityLimits limits;
  limits.max_overlap_fraction = 0.02;
  try {
    Simulation simulation(burst(20.0), 1, limits);
    simulation.advance(1500);
    FAIL() << "no UnstableError";
  } catch (const UnstableError& error) {
    EXPECT_THAT(error.what(), HasSubstr("(limit 0.02 d) set by instability.max_overlap_fraction"));
  }
}

TEST(StabilityCheck, BoundScalesAsTheHertzContactTime) {
  const SceneConfig scene = paper_scene(8.0, 10);
  const double t_c = characteristic_contact_time(scene.contact);
  const StabilityCheck check(scene, t_c / 50.0, InstabilityLimits{});
  // f(0.5) = 0.4963 (sqrt(1 + z^2) - z), z = 0.2155: 0.401; the smallest grains, 0.95 d.
  EXPECT_NEAR(check.stable_dt(1.0) / t_c, 0.401 * 0.95, 0.002);
  EXPECT_NEAR(check.stable_dt(32.0) / check.stable_dt(1.0), 0.5, 1e-12);  // v^{-1/5}
  EXPECT_NEAR(check.stable_dt(check.impact_speed_limit()), t_c / 50.0, 1e-9 * t_c);
  EXPECT_NEAR(damping_ratio(0.5), 0.2155, 1e-4);
  EXPECT_EQ(damping_ratio(1.0), 0.0);
}

TEST(StabilityCheck, IntervalFailsOnGainingCollisionsAndOnEnergyBeyondGravity) {
  const SceneConfig scene = paper_scene(8.0, 10);
  const StabilityCheck check(scene, 1e-4, InstabilityLimits{});
  IntervalFigures interval{0.1, 3.0, 3.0, 100, 9};
  EXPECT_FALSE(check.interval_cause(interval));  // fewer than 10
  interval.gaining_collisions = 10;
  EXPECT_THAT(check.interval_cause(interval).value_or(""), HasSubstr("gained energy"));
  interval = {0.1, 3.0, 3.0, 1000, 50};  // 5 % of the collisions
  EXPECT_FALSE(check.interval_cause(interval));
  interval = {0.1, 3.0, 2.0 * (3.0 + 0.1) + 1.0, 0, 0};  // at the bound
  EXPECT_FALSE(check.interval_cause(interval));
  interval.energy_speed_end += 0.01;
  EXPECT_THAT(check.interval_cause(interval).value_or(""),
              HasSubstr("faster than gravity can supply"));
  interval.energy_speed_end = std::nan("");
  EXPECT_TRUE(check.interval_cause(interval));
}

TEST(InstabilityConfig, CanonicalFormWithoutAStopIsTheFormerDefaultAndEachFormReadsBack) {
  using nlohmann::json;
  const InstabilityLimits none = InstabilityLimits::from_json(json::object(), "flow");
  EXPECT_FALSE(none.max_overlap_fraction);
  EXPECT_EQ(
      none.to_json().dump(),
      R"({"max_kinetic_energy":1000000.0,"max_overlap_fraction":0.1,"warn_overlap_fraction":0.02})");
  // The former default spelled out is no stop either: the same key, the same run.
  EXPECT_FALSE(
      InstabilityLimits::from_json({{"max_overlap_fraction", 0.1}}, "flow").max_overlap_fraction);
  const InstabilityLimits at_5 =
      InstabilityLimits::from_json({{"max_overlap_fraction", 0.05}}, "flow");
  EXPECT_EQ(at_5.max_overlap_fraction, 0.05);
  EXPECT_FALSE(at_5.to_json().contains("overlap_stop"));  // its key as before
  const InstabilityLimits at_10 =
      InstabilityLimits::from_json({{"max_overlap_fraction", 0.1}, {"overlap_stop", true}}, "flow");
  EXPECT_EQ(at_10.max_overlap_fraction, 0.1);
  EXPECT_EQ(at_10.to_json()["overlap_stop"], true);
  for (const InstabilityLimits& limits : {none, at_5, at_10}) {
    EXPECT_EQ(InstabilityLimits::from_json(limits.to_json(), "flow").to_json(), limits.to_json());
    EXPECT_EQ(InstabilityLimits::from_json(limits.to_json(), "flow").max_overlap_fraction,
              limits.max_overlap_fraction);
  }
}

std::uint64_t fnv1a(const std::byte* bytes, std::size_t size) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (std::size_t k = 0; k < size; ++k) {
    hash ^= static_cast<std::uint64_t>(bytes[k]);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

/// The state's bytes as format version 1 wrote them (no impact speeds, no contact figures).
std::vector<std::byte> as_version_1(const State& state) {
  State plain = state;
  plain.contact_statistics = {};
  plain.time_steps.clear();
  std::vector<std::byte> bytes = serialize(plain);
  // Version 2's impact speeds and contact figures, version 3's time-step origin, recent impact
  // speed and (empty) history.
  const std::size_t version_2 =
      plain.contacts.size() * sizeof(float) + 5 * sizeof(std::int64_t) + 2 * sizeof(double);
  const std::size_t version_3 = 2 * sizeof(double) + sizeof(std::int64_t) + sizeof(std::uint64_t);
  const std::size_t tail = version_2 + version_3;
  constexpr std::size_t kHeader = 8 + 4 + 8;
  std::uint64_t size = 0;
  std::memcpy(&size, bytes.data() + 12, sizeof(size));
  size -= tail;
  const std::uint32_t version = 1;
  std::memcpy(bytes.data() + 8, &version, sizeof(version));
  std::memcpy(bytes.data() + 12, &size, sizeof(size));
  bytes.resize(kHeader + size);
  const std::uint64_t checksum = fnv1a(bytes.data() + kHeader, size);
  const auto* sum = reinterpret_cast<const std::byte*>(&checksum);
  bytes.insert(bytes.end(), sum, sum + sizeof(checksum));
  return bytes;
}

TEST(Verdicts, ContactFiguresAndImpactSpeedsSurviveACheckpointAndVersion1StillReads) {
  Simulation simulation(burst(10.0), 1, InstabilityLimits{});
  simulation.advance(300);
  const State state = simulation.state();
  ASSERT_GT(state.contact_statistics.collisions, 0);
  const State copy = deserialize(serialize(state));
  EXPECT_EQ(copy.contact_statistics.collisions, state.contact_statistics.collisions);
  EXPECT_EQ(copy.contact_statistics.max_impact_speed, state.contact_statistics.max_impact_speed);
  ASSERT_EQ(copy.contacts.size(), state.contacts.size());
  bool any_speed = false;
  for (std::size_t k = 0; k < copy.contacts.size(); ++k) {
    EXPECT_EQ(copy.contacts[k].impact_speed, state.contacts[k].impact_speed);
    any_speed = any_speed || state.contacts[k].impact_speed > 0.0F;
  }
  EXPECT_TRUE(any_speed);

  const State old = deserialize(as_version_1(state));
  EXPECT_EQ(old.contact_statistics.contact_steps, 0);
  EXPECT_TRUE(testing::bitwise_equal(old.particles.velocity, state.particles.velocity));
  ASSERT_EQ(old.contacts.size(), state.contacts.size());
  EXPECT_EQ(old.contacts.front().impact_speed, 0.0F);
  EXPECT_EQ(old.contacts.front().force, state.contacts.front().force);
}

}  // namespace
}  // namespace chuteflow::dem
