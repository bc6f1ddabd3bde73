// The dry run's cost model: steps from duration and dt, the rate interpolated in theta, the
// settle time from the insertion lattice, and the estimate printed per stage with a total.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "dem/presets.h"
#include "dem/time_step.h"
#include "pipeline/cost_model.h"

namespace chuteflow::pipeline {
namespace {

using ::testing::HasSubstr;

ThroughputModel simple_model() {
  ThroughputModel model;
  model.settle_particle_steps_per_cpu_second = 2.0e6;
  model.flow = {{26.0, 4.0e6}, {34.0, 2.0e6}, {38.0, 1.0e6}};
  model.settle_relaxation = 5.0;
  return model;
}

StageRequest settle_request() {
  StageRequest settle;
  settle.stage = StageKind::settle;
  settle.config = dem::paper_scene(20.0, 8000).to_json();
  return settle;
}

StageRequest flow_request(double theta_deg, double duration) {
  StageRequest flow;
  flow.stage = StageKind::flow;
  flow.label = "theta_deg=" + std::to_string(theta_deg);
  flow.config = {{"theta_deg", theta_deg}, {"duration", duration}};
  flow.inputs["settled"] = {settle_request()};
  return flow;
}

TEST(CostModel, FlowRateIsInterpolatedInThetaAndHeldOutside) {
  const ThroughputModel model = simple_model();
  EXPECT_DOUBLE_EQ(model.flow_rate(20.0), 4.0e6);
  EXPECT_DOUBLE_EQ(model.flow_rate(30.0), 3.0e6);
  EXPECT_DOUBLE_EQ(model.flow_rate(36.0), 1.5e6);
  EXPECT_DOUBLE_EQ(model.flow_rate(42.0), 1.0e6);
}

TEST(CostModel, FlowCostIsGrainsTimesStepsOverTheRate) {
  const ThroughputModel model = simple_model();
  const std::optional<StageCost> cost = stage_cost(flow_request(30.0, 100.0), model);
  ASSERT_TRUE(cost);
  const double dt = dem::resolve_time_step(dem::paper_scene(20.0, 8000));
  EXPECT_EQ(cost->steps, static_cast<std::int64_t>(std::ceil(100.0 / dt)));
  EXPECT_DOUBLE_EQ(cost->cpu_seconds, 8000.0 * static_cast<double>(cost->steps) / 3.0e6);
}

TEST(CostModel, SettleTimeIsTheFallOfTheTopLayerPlusRelaxation) {
  ThroughputModel model = simple_model();
  dem::SceneConfig scene = dem::paper_scene(20.0, 8000);
  // 1.1 x 1.05 d spacing: 17 x 17 = 289 per layer, 28 layers, top at 1 + 28 x 1.155 = 33.34 d
  EXPECT_NEAR(model.settle_time(scene), std::sqrt(2.0 * 33.34) + 5.0, 1.0e-9);
  scene.settle.max_time = 4.0;
  EXPECT_DOUBLE_EQ(model.settle_time(scene), 4.0);
  EXPECT_FALSE(stage_cost(StageRequest{StageKind::sample, "", {}, {}}, model));
}

TEST(CostModel, PrintsEachSimulationThatRunsAndTheTotal) {
  Plan plan;
  plan.nodes = {{settle_request(), {}}, {flow_request(26.0, 10.0), {0}},
                {flow_request(38.0, 10.0), {0}}};
  std::vector<Resolution> resolutions(3);
  resolutions[0].state = ResolutionState::kUpToDate;
  resolutions[1].state = ResolutionState::kToRun;
  resolutions[2].state = ResolutionState::kWaiting;
  std::ostringstream out;
  print_cost_estimate(out, plan, resolutions, 2, simple_model());
  const std::string text = out.str();
  EXPECT_THAT(text, Not(HasSubstr("settle")));  // up to date: costs nothing
  EXPECT_THAT(text, HasSubstr("flow theta_deg=26"));
  EXPECT_THAT(text, HasSubstr("flow theta_deg=38"));
  EXPECT_THAT(text, HasSubstr("total: "));
  EXPECT_THAT(text, HasSubstr("2 simulation(s)"));
}

}  // namespace
}  // namespace chuteflow::pipeline
