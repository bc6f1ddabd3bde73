// `sample` end to end on a synthetic steady "flow" whose every output is known analytically: a
// statically balanced stack of layers carrying a linear velocity profile.
#include "pipeline/sample/analyze.h"
#include "dem/measure/profile_kernel.h"
#include "pipeline/sample/errors.h"
#include "random_series.h"
#include "synthetic_frames.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace chuteflow::pipeline::sample {
namespace {

using dem::measure::BinSpec;
using dem::measure::ProfileFrame;

constexpr std::size_t kLayers = 30;
constexpr double kTheta = 0.45;
constexpr double kSlip = 0.2;
constexpr double kShearRate = 0.1;

/// Frames every t0 from 0 to 220: v_x = (kSlip + kShearRate y)(1 + 0.01 e_t) per frame.
std::vector<ProfileFrame> stack_frames() {
  dem::PortableRng rng(3);
  const BinSpec bins{.y_min = 0.0, .width = 1.0, .count = 36};
  std::vector<ProfileFrame> frames;
  for (int t = 0; t <= 220; ++t) {
    dem::ParticleFrame frame = testing::static_stack(3, 3, kLayers, kTheta);
    frame.time = t;
    const double scale = 1.0 + 0.01 * testing::gaussian(rng);
    for (std::size_t i = 0; i < frame.position.size(); ++i) {
      frame.velocity[i].x() = scale * (kSlip + kShearRate * frame.position[i].y());
    }
    frames.push_back(dem::measure::measure_profile(frame, bins));
  }
  return frames;
}

/// KE reaching a plateau with time constant 15; y_com oscillating at f = 0.05.
TimeSeries flow_series(bool accelerating) {
  dem::PortableRng rng(4);
  TimeSeries s;
  for (int i = 0; i <= 2200; ++i) {
    const double t = 0.1 * i;
    s.time.push_back(t);
    const double ke = accelerating ? 0.5 + 0.05 * t : 3.0 * (1.0 - std::exp(-t / 15.0));
    s.kinetic_energy_per_particle.push_back(ke + 0.02 * testing::gaussian(rng));
    s.y_com.push_back(16.0 + 0.3 * std::sin(2.0 * std::numbers::pi * 0.05 * t) +
                      0.05 * testing::gaussian(rng));
    s.surface_height.push_back(31.0 + 0.1 * testing::gaussian(rng));
    s.particle_count.push_back(270.0);
    s.max_overlap.push_back(1e-3);
  }
  return s;
}

SampleConfig config() {
  SampleConfig c;
  c.settled_height = 31.0;
  c.settled_phi = 0.6;
  return c;
}

TEST(Analyze, SteadyStackGivesItsKnownRheology) {
  const std::vector<ProfileFrame> frames = stack_frames();
  const SampleResult r = analyze(flow_series(false), frames, config());
  ASSERT_EQ(r.steady.verdict, FlowVerdict::steady);
  ASSERT_TRUE(r.rheology_valid);
  // Onset ~ 15 ln 20 = 45 t0 (see steady_state_test for the scatter); frames from there to 220.
  EXPECT_NEAR(r.window_start, 45.0, 6.0);
  EXPECT_EQ(r.frame_count, static_cast<std::size_t>(220 - std::ceil(r.window_start) + 1));
  EXPECT_GE(r.block_count, 10u);

  // Bulk rule on phi = pi/6 for y in [1, 31): h_free = 31 exactly (the crossing of phi_p/2 halfway
  // between the bin centres 30.5 and 31.5), bulk [max(1.5 + 2, 0.2 h), min(30.5 - 2, 0.8 h)].
  EXPECT_NEAR(r.free_surface_height.value, 31.0, 1e-12);
  EXPECT_NEAR(r.bulk.y_lo, 6.2, 1e-12);
  EXPECT_NEAR(r.bulk.y_hi, 24.8, 1e-12);
  EXPECT_EQ(r.bulk.first_bin, 7u);
  EXPECT_EQ(r.bulk.last_bin, 23u);
  // phi of a simple cubic stack, exact volumes: round-off.
  EXPECT_NEAR(r.bulk_averages.phi.value, std::numbers::pi / 6.0, 1e-12);

  // Static forces balance gravity and v_y = 0: the balance holds to round-off.
  EXPECT_TRUE(r.balance.passed);
  EXPECT_LT(r.balance.relative_error_normal, 1e-10);
  EXPECT_LT(r.balance.relative_error_shear, 1e-10);

  // sigma_yy of the bin on layer k is cos(theta) (n - k - 1/2); sigma_xx = rho var_t(v_x) is
  // ~1e-4 of it and sigma_zz = 0, so P = sigma_yy / 3 to 1e-4 and mu = 3 tan(theta).
  EXPECT_NEAR(r.bulk_averages.friction.value, 3.0 * std::tan(kTheta), 1e-3);
  double inertial = 0.0;
  for (std::size_t b = r.bulk.first_bin; b <= r.bulk.last_bin; ++b) {
    const double k = static_cast<double>(b) - 1.0;
    const double pressure = std::cos(kTheta) * (kLayers - k - 0.5) / 3.0;
    inertial += kShearRate / std::sqrt(pressure * std::numbers::pi / 6.0);
  }
  inertial /= static_cast<double>(r.bulk.last_bin - r.bulk.first_bin + 1);
  // The mean scale of ~175 frames of 1 % noise: 0.01 / sqrt(175) ~ 8e-4 relative; 4 sigma 0.3 %.
  EXPECT_NEAR(r.bulk_averages.inertial_number.value, inertial, 3e-3 * inertial);
  EXPECT_NEAR(r.bulk_averages.shear_rate.value, kShearRate, 3e-3 * kShearRate);
  EXPECT_NEAR(r.slip_velocity.value, kSlip + 1.5 * kShearRate, 3e-3);
  // The per-frame scale makes the velocity error 0.01 v / sqrt(blocks) per block mean.
  EXPECT_GT(r.profile_errors.vx[10], 0.0);
  EXPECT_LT(r.profile_errors.vx[10], 0.01 * r.profiles.vx[10]);
  EXPECT_NEAR(r.slip_velocity.error, 0.01 * 0.35 / std::sqrt(static_cast<double>(r.block_count)),
              0.01 * 0.35);

  // h_bulk = 31 x 0.6 / (pi/6), every frame the same.
  EXPECT_NEAR(r.h_bulk.value, 31.0 * 0.6 * 6.0 / std::numbers::pi, 1e-9);
  ASSERT_EQ(r.h_bulk_series.value.size(), r.frame_count);
  EXPECT_NEAR(r.h_bulk_series.value.front(), r.h_bulk.value, 1e-9);
  // A constant h_bulk has no peak; y_com oscillates at 0.05 (amplitude 0.3 against noise 0.05).
  ASSERT_TRUE(r.spectra.h_bulk.has_value());
  EXPECT_FALSE(r.spectra.h_bulk->peak.dominant);
  ASSERT_TRUE(r.spectra.y_com.has_value());
  EXPECT_TRUE(r.spectra.y_com->peak.dominant);
  EXPECT_NEAR(r.spectra.y_com->peak.frequency, 0.05, r.spectra.y_com->resolution);
  ASSERT_TRUE(r.spectra.kinetic_energy.has_value());
  EXPECT_FALSE(r.spectra.kinetic_energy->peak.dominant);
  EXPECT_NEAR(r.engine_surface_height.value, 31.0, 0.02);
}

TEST(Analyze, JsonRoundTripKeepsEveryField) {
  const SampleResult r = analyze(flow_series(false), stack_frames(), config());
  const nlohmann::json j = r;
  const SampleResult back = nlohmann::json::parse(j.dump()).get<SampleResult>();
  EXPECT_EQ(nlohmann::json(back).dump(), j.dump());
  EXPECT_EQ(j.at("steady").at("verdict"), "steady");
  nlohmann::json extra = j;
  extra["surprise"] = 1;
  // A stored result with a key this build never writes is damaged data, not the user's input.
  EXPECT_THROW(extra.get<SampleResult>(), DataError);
}

TEST(Analyze, AcceleratingRunGivesNoRheology) {
  const SampleResult r = analyze(flow_series(true), stack_frames(), config());
  EXPECT_EQ(r.steady.verdict, FlowVerdict::accelerating);
  EXPECT_FALSE(r.rheology_valid);
  EXPECT_EQ(r.profiles.size(), 0u);
  EXPECT_FALSE(r.spectra.y_com.has_value());
  // Growth 0.05 per t0 over a line with noise 0.02: standard error ~1e-5.
  EXPECT_NEAR(r.steady.growth_rate.value, 0.05, 5e-4);
}

TEST(Analyze, ConfigValidatesAndReadsJson) {
  SampleConfig c = config();
  c.bulk.lower_fraction = 0.9;
  EXPECT_THROW(c.validate(), InputError);
  const SampleConfig read =
      nlohmann::json{{"settled_height", 40.0}, {"bulk", {{"margin", 3.0}}}}.get<SampleConfig>();
  EXPECT_EQ(read.settled_height, 40.0);
  EXPECT_EQ(read.bulk.margin, 3.0);
  EXPECT_TRUE(std::isnan(read.settled_phi));
  EXPECT_THROW((nlohmann::json{{"bulk", {{"margn", 3.0}}}}.get<SampleConfig>()), InputError);
  EXPECT_THROW((nlohmann::json{{"balance_tolerance", -1.0}}.get<SampleConfig>()), InputError);
  const nlohmann::json round = config();
  EXPECT_EQ(round.get<SampleConfig>().settled_phi, 0.6);
}

}  // namespace
}  // namespace chuteflow::pipeline::sample
