// The adaptive time step (dem/time_step.h, scene.time_step.adaptive): dt follows the impacts a
// flow meets, each change recorded, deterministic and bitwise on resume.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "dem/drivers/flow.h"
#include "dem/errors.h"
#include "dem/serialization.h"
#include "dem/time_step.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using ::testing::HasSubstr;

SceneConfig adaptive_scene(double box, std::int64_t particles) {
  nlohmann::json config = paper_scene_json(box, particles);
  config["time_step"] = {{"adaptive", nlohmann::json::object()}};
  return SceneConfig::from_json(config);
}

TEST(AdaptiveTimeStep, ConfigIsOptInAndItsCanonicalFormRoundTrips) {
  const SceneConfig fixed = paper_scene(8.0, 10);
  EXPECT_EQ(fixed.to_json()["time_step"], nlohmann::json({{"dt_fraction", 0.02}}));
  EXPECT_FALSE(fixed.time_step.adaptive.has_value());
  const SceneConfig adaptive = adaptive_scene(8.0, 10);
  const nlohmann::json canonical = adaptive.to_json();
  EXPECT_EQ(
      canonical["time_step"]["adaptive"],
      nlohmann::json({{"steps_per_contact", 30.0}, {"speed_margin", 1.5}, {"interval", 5.0}}));
  EXPECT_EQ(SceneConfig::from_json(canonical).to_json(), canonical);
  nlohmann::json both = paper_scene_json(8.0, 10);
  both["time_step"] = {{"dt", 1e-4}, {"adaptive", nlohmann::json::object()}};
  EXPECT_THROW(SceneConfig::from_json(both), ConfigError);
  nlohmann::json coarse = paper_scene_json(8.0, 10);
  coarse["time_step"] = {{"adaptive", {{"steps_per_contact", 20}}}};
  try {
    SceneConfig::from_json(coarse);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_THAT(error.what(), HasSubstr("scene.time_step.adaptive.steps_per_contact = 20"));
  }
}

// The shortest contact at the design speed, the smallest grains' (t_c scales as d), spans
// steps_per_contact steps; below sqrt(g d) the design speed stays at the margin.
TEST(AdaptiveTimeStep, RuleGivesTheShortestDesignContactItsSteps) {
  const SceneConfig scene = adaptive_scene(8.0, 10);
  const double t_c = characteristic_contact_time(scene.contact);
  for (const double v : {0.0, 1.0, 10.0, 45.0}) {
    const double design = 1.5 * std::max(1.0, v);
    const double shortest = 0.95 * t_c * std::pow(design, -0.2);
    EXPECT_NEAR(shortest / adaptive_time_step(scene, v), 30.0, 1e-9);
  }
  // A settle starts from the free fall off the insertion height (200 d: 20 sqrt(g d)).
  EXPECT_DOUBLE_EQ(resolve_time_step(scene), adaptive_time_step(scene, 20.0));
}

/// A slow bed (stirred at 0.5 sqrt(g d)) with one grain dropped from 30 d above it: a flow that
/// starts slow and meets an impact at about 7.7 sqrt(g d) after 7.7 sqrt(d/g).
State slow_then_fast() {
  testing::StirredBed bed;
  bed.count = 100;
  bed.speed = 0.5;
  bed.skin = 0.5;
  State state = testing::stirred_bed(bed);
  state.scene = adaptive_scene(bed.box, bed.count);
  state.scene.neighbor.skin = bed.skin;
  state.scene.insertion.spacing = 1.0;
  double top = 0.0;
  for (const Eigen::Vector3d& x : state.particles.position) top = std::max(top, x.y());
  // The highest grain is lifted 30 d and held still: it falls onto the pile below.
  std::size_t highest = 0;
  for (std::size_t k = 0; k < state.particles.size(); ++k) {
    if (state.particles.position[k].y() == top) highest = k;
  }
  state.particles.position[highest].y() += 30.0;
  state.particles.velocity[highest].setZero();
  state.dt = resolve_time_step(state.scene);
  return state;
}

FlowConfig short_flow(double duration, int threads) {
  FlowConfig config;
  config.theta_deg = 1.0;
  config.duration = duration;
  config.output_interval = 0.1;
  config.profile_interval = 1.0;
  config.checkpoint_interval = 4.0;
  config.threads = threads;
  return config;
}

TEST(AdaptiveTimeStep, AFixedDtFlowKeepsItsDtAndRecordsNoHistory) {
  testing::StirredBed bed;
  bed.count = 100;
  bed.skin = 0.5;
  const State start = testing::stirred_bed(bed);
  const State end = flow(start, short_flow(1.0, 1));
  EXPECT_EQ(end.dt, start.dt);
  EXPECT_TRUE(end.time_steps.empty());
  EXPECT_NEAR(end.time(), 1.0, 0.5 * start.dt);  // a whole number of steps
}

TEST(AdaptiveTimeStep, ASuddenFastImpactShortensDtAtTheNextSampleAndEveryChangeIsRecorded) {
  const State start = slow_then_fast();
  std::vector<TimeSeriesSample> samples;
  FlowCallbacks callbacks;
  callbacks.on_sample = [&](const TimeSeriesSample& s) { samples.push_back(s); };
  const State end = flow(start, short_flow(12.0, 1), callbacks);
  ASSERT_GE(end.time_steps.size(), 2u);
  const TimeStepChange& first = end.time_steps.front();
  EXPECT_EQ(first.step, 0);
  EXPECT_DOUBLE_EQ(first.dt, 0.1 / std::ceil(0.1 / adaptive_time_step(start.scene, 0.0)));
  double finest = first.dt;
  for (const TimeStepChange& change : end.time_steps) {
    // Each dt is the rule's for the impacts that set it, rounded down to whole steps per tick.
    EXPECT_LE(change.dt, adaptive_time_step(start.scene, change.impact_speed));
    EXPECT_GT(change.dt, 0.99 * adaptive_time_step(start.scene, change.impact_speed));
    finest = std::min(finest, change.dt);
  }
  // The dropped grain arrives at sqrt(2 * 30) = 7.7 sqrt(g d), off centre: its normal impact is
  // slower, but far beyond the slow bed's, and dt shrank for it at the next sample.
  EXPECT_GT(end.contact_statistics.max_impact_speed, 4.0);
  double fastest_setting = 0.0;
  for (const TimeStepChange& change : end.time_steps) {
    fastest_setting = std::max(fastest_setting, change.impact_speed);
  }
  EXPECT_EQ(fastest_setting, end.contact_statistics.max_impact_speed);
  EXPECT_LT(finest, 0.8 * first.dt);
  // The samples stay 0.1 apart through the changes, and the run ends at its duration.
  ASSERT_EQ(samples.size(), 121u);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_NEAR(samples[k].time, 0.1 * static_cast<double>(k), 1e-9);
  }
  EXPECT_NEAR(end.time(), 12.0, 1e-9);
}

/// Steps of the shortest contact (the smallest grains') at normal impact speed u, at dt.
double contact_steps(const SceneConfig& scene, double u, double dt) {
  return (1.0 - scene.polydispersity) * characteristic_contact_time(scene.contact) *
         std::pow(u, -0.2) / dt;
}

// A bed sliding down a 60 degree slope from rest speeds up for as long as it runs: its impacts
// grow from 0.5 to several sqrt(g d). The rule shortens dt before they arrive (the margin covers
// each sample interval's growth), so that every contact keeps its 30 steps: the fastest impact of
// each dt's reign is the one that set the next dt (the rule never grows dt here).
TEST(AdaptiveTimeStep, AFlowStartingSlowAndEndingFastKeepsEveryContactAtItsSteps) {
  testing::StirredBed bed;
  bed.count = 100;
  bed.skin = 0.5;
  State start = testing::stirred_bed(bed);
  nlohmann::json config = paper_scene_json(bed.box, bed.count);
  config["time_step"] = {{"adaptive", {{"interval", 1000}}}};
  start.scene = SceneConfig::from_json(config);
  start.scene.neighbor.skin = bed.skin;
  start.scene.insertion.spacing = 1.0;
  start.dt = resolve_time_step(start.scene);
  FlowConfig steep = short_flow(20.0, 1);
  steep.theta_deg = 60.0;
  const State end = flow(start, steep);

  const std::vector<TimeStepChange>& reigns = end.time_steps;
  ASSERT_GE(reigns.size(), 4u);
  EXPECT_LT(reigns.back().dt, 0.75 * reigns.front().dt);
  EXPECT_GT(end.contact_statistics.max_impact_speed, 5.0);
  for (std::size_t k = 0; k < reigns.size(); ++k) {
    const double fastest = k + 1 < reigns.size() ? reigns[k + 1].impact_speed
                                                 : end.recent_impact_speed;
    // The reigns, for docs/dem.md.
    std::cout << "from t = " << reigns[k].time << ": dt = " << reigns[k].dt << ", impacts to "
              << fastest << ", " << contact_steps(end.scene, fastest, reigns[k].dt)
              << " steps per contact\n";
    EXPECT_GE(contact_steps(end.scene, fastest, reigns[k].dt), 30.0)
        << "dt = " << reigns[k].dt << " from t = " << reigns[k].time << ", impacts to "
        << fastest;
  }
}

// The decisions read the state alone: two threads take the same dt at the same steps as one,
// through the dropped grain's impact.
TEST(AdaptiveTimeStep, OneAndTwoThreadsGiveBitwiseIdenticalRunsAcrossChanges) {
  const State start = slow_then_fast();
  const State one = flow(start, short_flow(9.0, 1));
  const State two = flow(start, short_flow(9.0, 2));
  EXPECT_GE(one.time_steps.size(), 2u);
  EXPECT_EQ(serialize(one), serialize(two));
}

TEST(AdaptiveTimeStep, ResumedRunEqualsUninterruptedRunBitwiseAcrossChanges) {
  const State start = slow_then_fast();
  const FlowConfig config = short_flow(12.0, 1);
  std::vector<std::vector<std::byte>> checkpoints;
  FlowCallbacks record;
  record.on_checkpoint = [&](const State& s) { checkpoints.push_back(serialize(s)); };
  const State uninterrupted = flow(start, config, record);
  ASSERT_EQ(checkpoints.size(), 2u);  // t = 4 and 8: the impact comes between them
  const State restored = deserialize(checkpoints[1]);
  EXPECT_NEAR(restored.time(), 8.0, 1e-9);
  const State resumed = flow(restored, config);
  EXPECT_GE(uninterrupted.time_steps.size(), 2u);
  EXPECT_EQ(serialize(resumed), serialize(uninterrupted));
  ASSERT_EQ(resumed.time_steps.size(), uninterrupted.time_steps.size());
}

}  // namespace
}  // namespace chuteflow::dem
