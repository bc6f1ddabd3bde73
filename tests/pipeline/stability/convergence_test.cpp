// The flow that stops once its bulk inertial number is known to the target error.
#include "pipeline/accuracy/convergence.h"
#include "pipeline/errors.h"
#include "small_bed.h"

#include <gtest/gtest.h>

namespace chuteflow::pipeline::accuracy {
namespace {

using testing::flow_at;
using testing::small_bed;

// The stop is what is tested, not how soon this bed becomes steady (h ~ 8d takes > 100 t0 to stop
// accelerating, docs/accuracy.md): a trend below 50 % over the tail counts as steady here.
sample::SampleConfig config_for(const dem::SettleResult& bed) {
  sample::SampleConfig config = testing::sample_config_for(bed);
  config.steady.relative_tolerance = 0.5;
  return config;
}

TEST(Convergence, StopsEarlyOnceTheBlockErrorOfIIsBelowTheTarget) {
  // 10 % on a 300-particle bed at 25 deg: the block error of I falls below it well within the
  // 100 t0 allowed, so the stop must come early, and the stopped run must meet its target.
  ConvergenceTarget target;
  target.relative_error = 0.10;
  target.check_interval = 5.0;
  target.first_check = 30.0;
  // The stop is tested, not the statistics: with the default of 5 blocks this thin bed was still
  // short of them when its KE trend turned it `accelerating` again (measured, 100 t0).
  target.min_blocks = 2;
  const ConvergedFlow run =
      run_flow_to_target(small_bed().state, flow_at(25.0, 100.0), target, config_for(small_bed()),
                         default_bins(small_bed().layer_height));
  ASSERT_TRUE(run.reached) << "verdict " << sample::to_string(run.result.steady.verdict)
                           << ", I error " << run.result.bulk_averages.inertial_number.error;
  EXPECT_LT(run.stop_time, 100.0);
  EXPECT_GE(run.stop_time, target.first_check);
  EXPECT_TRUE(meets_target(run.result, target.relative_error, target.min_blocks));
  EXPECT_GE(run.analyses, 1);
  // The engine stopped at the frame that met the target and returned that step's state.
  EXPECT_NEAR(run.end_state.time(), run.stop_time, 1e-9);
  EXPECT_EQ(run.end_state.phase, dem::Phase::kFlowing);
}

TEST(Convergence, RunsToTheEndWhenTheTargetIsOutOfReach) {
  // 1e-4 of I would need ~ 1e6 t0 on this bed: the flow runs its full 30 t0 and says so (the
  // last frame is within one profile interval, 0.5 t0, of the end).
  ConvergenceTarget target;
  target.relative_error = 1.0e-4;
  target.first_check = 20.0;
  const ConvergedFlow run =
      run_flow_to_target(small_bed().state, flow_at(25.0, 30.0), target, config_for(small_bed()),
                         default_bins(small_bed().layer_height));
  EXPECT_FALSE(run.reached);
  EXPECT_GT(run.stop_time, 30.0 - 0.5);
  EXPECT_FALSE(meets_target(run.result, target.relative_error));
}

TEST(Convergence, AnErrorBarFromTooFewBlocksDoesNotMeetTheTarget) {
  // The study's E = 3e5 Pa run, first analysis that looked done: I = 0.277 +- 0.0004 from 2 blocks
  // (the reference's 5 blocks gave +- 2.3 %). Such an error bar is itself uncertain by ~70 %.
  sample::SampleResult result;
  result.steady.verdict = sample::FlowVerdict::steady;
  result.rheology_valid = true;
  result.bulk_averages.inertial_number = {0.277, 0.0004};
  result.block_count = 2;
  EXPECT_FALSE(meets_target(result, 0.03));
  result.block_count = 5;
  EXPECT_TRUE(meets_target(result, 0.03));
  result.steady.verdict = sample::FlowVerdict::accelerating;
  EXPECT_FALSE(meets_target(result, 0.03));
}

TEST(Convergence, RejectsANonPositiveTarget) {
  ConvergenceTarget target;
  target.relative_error = 0.0;
  try {
    target.validate();
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("convergence.relative_error"), std::string::npos);
  }
}

}  // namespace
}  // namespace chuteflow::pipeline::accuracy
