// Steady-state verdicts on synthetic kinetic-energy series.
#include "pipeline/sample/steady_state.h"
#include "pipeline/errors.h"
#include "pipeline/sample/errors.h"
#include "random_series.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

namespace chuteflow::pipeline::sample {
namespace {

constexpr double kDt = 0.1;
constexpr std::size_t kSamples = 3000;  // 300 t0

TimeSeries series_of(const std::function<double(double)>& ke, double noise, std::uint64_t seed) {
  dem::PortableRng rng(seed);
  TimeSeries s;
  for (std::size_t i = 0; i < kSamples; ++i) {
    const double t = kDt * static_cast<double>(i);
    s.time.push_back(t);
    s.kinetic_energy_per_particle.push_back(ke(t) + noise * testing::gaussian(rng));
    s.y_com.push_back(10.0);
    s.surface_height.push_back(20.0);
    s.particle_count.push_back(8000.0);
    s.max_overlap.push_back(1e-3);
  }
  return s;
}

TEST(SteadyState, PlateauIsSteadyWithItsT95) {
  // KE = 5 (1 - exp(-t / 20)) + white noise of 1 % of the plateau.
  const TimeSeries s =
      series_of([](double t) { return 5.0 * (1.0 - std::exp(-t / 20.0)); }, 0.05, 1);
  const SteadyState result = detect_steady_state(s);
  ASSERT_EQ(result.verdict, FlowVerdict::steady);
  // Tail mean of ~1000 samples with sigma 0.05: within 4 standard errors (4 x 0.0016).
  EXPECT_NEAR(result.steady_kinetic_energy.value, 5.0, 0.007);
  // T95 = 20 ln 20 = 59.9. The smoothed KE (5-sample window for white noise) has noise 0.022 on
  // a slope of 0.0125 per t0 there: the first crossing scatters by ~2 t0 and is early, not late.
  const double t95 = 20.0 * std::log(20.0);
  EXPECT_NEAR(result.t95, t95, 6.0);
  // The band of 5 % is the same as T95's, so the onset is close to it.
  EXPECT_NEAR(result.onset_time, t95, 6.0);
  EXPECT_FALSE(std::isnan(result.growth_rate.error));
}

TEST(SteadyState, OscillatingSteadyFlowIsStillSteady) {
  // Oscillations of 10 % at f = 0.05 (the paper's 38 degrees): five periods in the tail.
  const TimeSeries s = series_of(
      [](double t) {
        return 8.0 * (1.0 - std::exp(-t / 15.0)) +
               0.8 * std::sin(2.0 * std::numbers::pi * 0.05 * t);
      },
      0.1, 2);
  EXPECT_EQ(detect_steady_state(s).verdict, FlowVerdict::steady);
}

TEST(SteadyState, GrowingKineticEnergyIsAccelerating) {
  const TimeSeries s = series_of([](double t) { return 0.5 + 0.02 * t; }, 0.05, 3);
  const SteadyState result = detect_steady_state(s);
  ASSERT_EQ(result.verdict, FlowVerdict::accelerating);
  // Slope of a line over 100 t0 with noise 0.05: standard error ~3e-5; 1 % is generous.
  EXPECT_NEAR(result.growth_rate.value, 0.02, 2e-4);
  EXPECT_TRUE(std::isnan(result.onset_time));
  EXPECT_TRUE(std::isnan(result.t95));
}

TEST(SteadyState, ARiseBeforeAFlatTailIsStillAcceleratingAndSaysByHowMuch) {
  // KE steps from 2.5 to 3 at t = 198 (a late surge): the tail [200, 300] has no slope, but
  // its mean is 1/6 above the window before it.
  const TimeSeries s =
      series_of([](double t) { return t < 198.0 ? 2.5 : 3.0; }, 0.02, 6);
  const SteadyState result = detect_steady_state(s);
  ASSERT_EQ(result.verdict, FlowVerdict::accelerating);
  // Means of 1000 samples with sigma 0.02: standard error 6e-4 each, 3e-4 on the relative
  // difference; 0.002 is about six of those (the 20 samples of the window before the step
  // that are already at 3 add 0.0033 / 3 = 0.001).
  EXPECT_NEAR(result.rise_over_previous_window.value, 1.0 / 6.0 - 0.0033, 0.002);
  EXPECT_LT(std::abs(result.relative_growth_rate.value), 1e-3);
}

TEST(SteadyState, DecayToRestIsArrested) {
  const TimeSeries s = series_of([](double t) { return 5.0 * std::exp(-t / 10.0); }, 0.0, 4);
  EXPECT_EQ(detect_steady_state(s).verdict, FlowVerdict::arrested);
}

TEST(SteadyState, SlowDecayNotYetAtRestIsDecelerating) {
  const TimeSeries s =
      series_of([](double t) { return 1.0 + 4.0 * std::exp(-t / 200.0); }, 0.02, 5);
  EXPECT_EQ(detect_steady_state(s).verdict, FlowVerdict::decelerating);
}

TEST(SteadyState, RejectsShortSeriesAndBadRules) {
  TimeSeries s = series_of([](double) { return 1.0; }, 0.0, 6);
  SteadyStateRule rule;
  rule.tail_fraction = 0.7;
  EXPECT_THROW(detect_steady_state(s, rule), InputError);
  s.time.resize(20);
  for (auto* column : {&s.kinetic_energy_per_particle, &s.y_com, &s.surface_height,
                       &s.particle_count, &s.max_overlap}) {
    column->resize(20);
  }
  EXPECT_THROW(detect_steady_state(s), DataError);
  s.time[5] = s.time[4];
  EXPECT_THROW(s.validate(), DataError);
  EXPECT_EQ(flow_verdict_from_string("accelerating"), FlowVerdict::accelerating);
  EXPECT_THROW(flow_verdict_from_string("fast"), DataError);
}

}  // namespace
}  // namespace chuteflow::pipeline::sample
