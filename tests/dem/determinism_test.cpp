// Bitwise determinism: 1 vs 2 threads, and a run resumed from a checkpoint vs the uninterrupted
// run. Both hold exactly, not to a tolerance: the design makes every floating-point operation
// and its order independent of the thread count and of the restart (docs/dem.md).
#include <gtest/gtest.h>

#include "dem/drivers/flow.h"
#include "dem/serialization.h"
#include "dem/simulation.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using testing::bitwise_equal;

/// 400 particles stirred with velocities of order 0.5 on an 8 d base; a small skin (0.15 d)
/// makes the list rebuild often.
State stirred_bed(double rolling_friction) {
  return testing::stirred_bed({.rolling_friction = rolling_friction});
}

FlowConfig short_flow(const State& state, int threads) {
  FlowConfig config;
  config.theta_deg = 28.0;
  config.duration = 3000 * state.dt;
  config.output_interval = 100 * state.dt;
  config.profile_interval = 1000 * state.dt;
  config.checkpoint_interval = 1500 * state.dt;
  config.threads = threads;
  return config;
}

void expect_bitwise_equal(const State& a, const State& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.neighbor_rebuilds, b.neighbor_rebuilds);
  EXPECT_EQ(a.large_overlap_warnings, b.large_overlap_warnings);
  EXPECT_EQ(a.particles.id, b.particles.id);
  EXPECT_TRUE(bitwise_equal(a.particles.position, b.particles.position));
  EXPECT_TRUE(bitwise_equal(a.particles.velocity, b.particles.velocity));
  EXPECT_TRUE(bitwise_equal(a.particles.angular_velocity, b.particles.angular_velocity));
  EXPECT_TRUE(bitwise_equal(a.particles.force, b.particles.force));
  EXPECT_TRUE(bitwise_equal(a.particles.torque, b.particles.torque));
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    EXPECT_EQ(a.contacts[k].id, b.contacts[k].id);
    EXPECT_EQ(a.contacts[k].partner, b.contacts[k].partner);
    EXPECT_TRUE(
        bitwise_equal(std::vector{a.contacts[k].spring}, std::vector{b.contacts[k].spring}));
    EXPECT_TRUE(bitwise_equal(std::vector{a.contacts[k].force}, std::vector{b.contacts[k].force}));
  }
}

// The threads' split of the rows follows their measured speed (dem/row_balance.h), so two and
// more threads also run through splits that differ from run to run: none may change a bit.
// Five threads make blocks thinner than the list's reach (about 80 particles, under one layer
// of this bed), so that a block's particles receive cross pairs from two earlier blocks, whose
// outboxes must be added latest first (reversing them fails this test).
TEST(Determinism, OneTwoThreeAndFiveThreadsGiveBitwiseIdenticalTrajectories) {
  for (const double rolling : {0.0, 0.1}) {
    const State start = stirred_bed(rolling);
    const State one = flow(start, short_flow(start, 1));
    EXPECT_GT(one.neighbor_rebuilds, 5);
    EXPECT_GT(one.contacts.size(), 30u);  // a stirred pile; thousands of collisions on the way
    for (const int threads : {2, 3, 5}) {
      SCOPED_TRACE(threads);
      expect_bitwise_equal(one, flow(start, short_flow(start, threads)));
    }
  }
}

// A step's closing gather also does the next step's kick and drift, in SIMD lanes across
// particles, and each advance() opens with the same operations one particle at a time
// (kernels::kick_drift): two copies of that arithmetic, which must agree bit for bit, on one
// thread and on two, through several list rebuilds.
TEST(Determinism, AdvanceInPiecesEqualsOneAdvanceBitwise) {
  const State start = stirred_bed(0.0);
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    Simulation whole(start, threads, InstabilityLimits{});
    whole.advance(600);
    Simulation pieces(start, threads, InstabilityLimits{});
    for (const int steps : {1, 1, 57, 300, 241}) pieces.advance(steps);
    EXPECT_GT(whole.neighbor_rebuilds() - start.neighbor_rebuilds, 1);
    expect_bitwise_equal(whole.state(), pieces.state());
  }
}

TEST(Determinism, ResumedRunEqualsUninterruptedRunBitwise) {
  const State start = stirred_bed(0.0);
  const FlowConfig config = short_flow(start, 2);

  std::vector<TimeSeriesSample> samples;
  std::vector<std::byte> checkpoint;
  std::vector<ParticleFrame> frames;
  FlowCallbacks record;
  record.on_sample = [&](const TimeSeriesSample& s) { samples.push_back(s); };
  record.on_checkpoint = [&](const State& s) { checkpoint = serialize(s); };
  record.on_frame = [&](const ParticleFrame& f) { frames.push_back(f); };
  const State uninterrupted = flow(start, config, record);
  ASSERT_FALSE(checkpoint.empty());

  const State restored = deserialize(checkpoint);
  ASSERT_EQ(restored.step, 1500);
  std::vector<TimeSeriesSample> resumed_samples;
  std::vector<ParticleFrame> resumed_frames;
  FlowCallbacks resume;
  resume.on_sample = [&](const TimeSeriesSample& s) { resumed_samples.push_back(s); };
  resume.on_frame = [&](const ParticleFrame& f) { resumed_frames.push_back(f); };
  const State resumed = flow(restored, config, resume);

  EXPECT_GT(uninterrupted.neighbor_rebuilds - restored.neighbor_rebuilds, 3);
  expect_bitwise_equal(uninterrupted, resumed);
  // Samples at steps 1600..3000 (15) and the frames at 2000 and 3000 are the same bits.
  ASSERT_EQ(resumed_samples.size(), 15u);
  ASSERT_EQ(samples.size(), 31u);
  for (std::size_t k = 0; k < resumed_samples.size(); ++k) {
    const TimeSeriesSample& a = samples[16 + k];
    const TimeSeriesSample& b = resumed_samples[k];
    EXPECT_EQ(a.time, b.time);
    EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
    EXPECT_EQ(a.y_com, b.y_com);
    EXPECT_EQ(a.surface_height, b.surface_height);
    EXPECT_EQ(a.max_overlap, b.max_overlap);
  }
  ASSERT_EQ(resumed_frames.size(), 2u);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_TRUE(bitwise_equal(frames[3].position, resumed_frames[1].position));
  ASSERT_EQ(frames[3].contacts.size(), resumed_frames[1].contacts.size());
}

TEST(Flow, FramesHoldEveryContactWithBranchAndForce) {
  const State start = stirred_bed(0.0);
  FlowConfig config = short_flow(start, 1);
  config.duration = 1000 * start.dt;
  ParticleFrame last;
  FlowCallbacks callbacks;
  callbacks.on_frame = [&](const ParticleFrame& f) { last = f; };
  const State end = flow(start, config, callbacks);
  ASSERT_EQ(last.position.size(), 400u);
  ASSERT_EQ(last.contacts.size(), end.contacts.size());
  bool any_base = false;
  for (const ContactRecord& c : last.contacts) {
    any_base |= c.partner == -1;
    // Touching: the branch is shorter than the sum of the radii (base radius 1), and the
    // normal force pushes i away from its partner (the tangential part is normal to the branch).
    const double reach = last.radius[c.i] + (c.partner < 0 ? 1.0 : last.radius[c.partner]);
    EXPECT_LT(c.branch.norm(), reach);
    EXPECT_GE(c.force_on_i.dot(c.branch), 0.0);
    if (c.partner >= 0) {
      // centre_i - branch is the partner's centre, up to a period.
      Eigen::Vector3d d = last.position[c.i] - c.branch - last.position[c.partner];
      d.x() -= last.box_x * std::round(d.x() / last.box_x);
      d.z() -= last.box_z * std::round(d.z() / last.box_z);
      EXPECT_LT(d.norm(), 1e-12);
    }
  }
  EXPECT_TRUE(any_base);
}

}  // namespace
}  // namespace chuteflow::dem
