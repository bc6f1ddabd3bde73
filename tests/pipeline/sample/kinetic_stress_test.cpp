// The time-averaged kinetic stress is rho <dv dv^T> about the mean velocity at each particle's
// centre (the window's profile, linear across a bin), not rho <v v^T> and not the spread of the
// centres' mean velocities across a sheared bin.
#include "dem/measure/profile_kernel.h"
#include "dem/measure/sphere_slab.h"
#include "dem/rng.h"
#include "pipeline/sample/profiles.h"
#include "random_series.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace chuteflow::pipeline::sample {
namespace {

using dem::measure::BinSpec;
using dem::measure::measure_profile;
using dem::measure::ProfileFrame;

using testing::gaussian;

constexpr double kShearRate = 0.8;
const Eigen::Vector3d kSpread(0.3, 0.2, 0.1);

/// Particles on a simple cubic lattice (layers at y = k + 1/2, 4 x 4 per layer), v = linear shear
/// + Gaussian fluctuations of standard deviations kSpread.
ProfileFrame shear_frame(dem::PortableRng& rng, const BinSpec& bins) {
  dem::ParticleFrame frame;
  frame.box_x = frame.box_z = 4.0;
  for (int x = 0; x < 4; ++x) {
    for (int y = 0; y < 10; ++y) {
      for (int z = 0; z < 4; ++z) {
        const Eigen::Vector3d r(x + 0.5, y + 0.5, z + 0.5);
        const Eigen::Vector3d dv(kSpread.x() * gaussian(rng), kSpread.y() * gaussian(rng),
                                 kSpread.z() * gaussian(rng));
        frame.position.push_back(r);
        frame.velocity.push_back(Eigen::Vector3d(kShearRate * r.y(), 0.0, 0.0) + dv);
        frame.radius.push_back(0.5);
        frame.mass.push_back(1.0);
      }
    }
  }
  frame.angular_velocity.assign(frame.position.size(), Eigen::Vector3d::Zero());
  return measure_profile(frame, bins);
}

TEST(KineticStress, LinearShearWithFluctuationsRecoversTheFluctuationStress) {
  dem::PortableRng rng(2024);
  // Bins of 1 d hold one lattice layer each, so the mean velocity is uniform within a bin.
  const BinSpec bins{.y_min = 0.0, .width = 1.0, .count = 10};
  std::vector<ProfileFrame> frames;
  for (int t = 0; t < 200; ++t) frames.push_back(shear_frame(rng, bins));
  const ProfileColumns c = derive_profiles(sum_frames(frames), 2);
  const double rho = 6.0 / std::numbers::pi * std::numbers::pi / 6.0;  // rho_p phi = 1
  for (std::size_t b = 0; b < bins.count; ++b) {
    const double y = bins.centre(b);
    // 3200 fluctuation samples per bin: a sample variance scatters by sqrt(2/3200) = 2.5 %
    // relative, a covariance by 1/sqrt(3200) = 1.8 % of the product of the spreads; 4 sigma.
    EXPECT_NEAR(c.density[b], rho, 1e-12);
    EXPECT_NEAR(c.sxx[b], rho * kSpread.x() * kSpread.x(), 0.10 * rho * 0.09) << "bin " << b;
    EXPECT_NEAR(c.syy[b], rho * kSpread.y() * kSpread.y(), 0.10 * rho * 0.04) << "bin " << b;
    EXPECT_NEAR(c.szz[b], rho * kSpread.z() * kSpread.z(), 0.10 * rho * 0.01) << "bin " << b;
    EXPECT_NEAR(c.sxy[b], 0.0, 0.07 * rho * 0.06) << "bin " << b;
    // rho <v_x v_x> would add rho (shear_rate y)^2, from 1.8 to 640 times the answer; the estimate
    // must sit below rho <v_x v_x> by at least half of that.
    const double mean_flow = rho * kShearRate * kShearRate * y * y;
    EXPECT_LT(c.sxx[b], rho * kSpread.x() * kSpread.x() + 0.5 * mean_flow);
    EXPECT_NEAR(c.vx[b], kShearRate * y, 4.0 * kSpread.x() / std::sqrt(3200.0));
    const double temperature = kSpread.squaredNorm() / 3.0;
    EXPECT_NEAR(c.granular_temperature[b], temperature, 0.10 * temperature);
    // Savitzky-Golay slope of a linear profile plus noise of 0.3/sqrt(3200) per bin: error
    // below 0.005/(sqrt(10) x 1) x 4 = 0.007 in the interior, larger at the ends.
    EXPECT_NEAR(c.shear_rate[b], kShearRate, 0.03);
  }
}

/// Random polydisperse particles in [0, 3)^2 x [y_lo, y_hi) with v = (shear_rate y, 0, 0) + the
/// given fluctuation generator.
template <class Fluctuation>
dem::ParticleFrame random_frame(dem::PortableRng& rng, int count, double y_lo, double y_hi,
                                double shear_rate, Fluctuation&& fluctuation) {
  dem::ParticleFrame frame;
  frame.box_x = frame.box_z = 3.0;
  for (int i = 0; i < count; ++i) {
    frame.position.emplace_back(rng.uniform(0, 3), rng.uniform(y_lo, y_hi), rng.uniform(0, 3));
    frame.velocity.push_back(Eigen::Vector3d(shear_rate * frame.position.back().y(), 0.0, 0.0) +
                             fluctuation(rng));
    frame.radius.push_back(rng.uniform(0.45, 0.55));
    frame.mass.push_back(std::pow(2.0 * frame.radius.back(), 3));
  }
  frame.angular_velocity.assign(frame.position.size(), Eigen::Vector3d::Zero());
  return frame;
}

TEST(KineticStress, UniformShearWithoutFluctuationsHasNoKineticStressAtAnyBinWidth) {
  // Every particle moves with the mean flow at its centre, so there is no fluctuation at all.
  // Taken about the bin mean, the centres' spread would give sigma_xx ~ rho (w^2/12 + R^2/5) g^2:
  // 0.09 rho for w = 1, g = 1 (checked below). About the profile linear across each bin, the
  // answer is 0 up to round-off (terms of size rho g^2 y^2 ~ 30 cancel: 1e-10).
  constexpr double kRate = 1.0;
  for (const double width : {0.25, 0.5, 1.0, 2.0, 3.3}) {
    dem::PortableRng rng(7);
    const auto bins = BinSpec{.y_min = 0.0, .width = width,
                              .count = static_cast<std::size_t>(std::ceil(8.0 / width))};
    std::vector<ProfileFrame> frames;
    for (int t = 0; t < 20; ++t) {
      frames.push_back(measure_profile(
          random_frame(rng, 150, 0.5, 7.5, kRate, [](auto&) { return Eigen::Vector3d::Zero(); }),
          bins));
    }
    const ProfileSums sums = sum_frames(frames);
    const ProfileColumns c = derive_profiles(sums, 2);
    for (std::size_t b = 0; b < bins.count; ++b) {
      if (!(sums.mass[b] > 0.0)) continue;
      EXPECT_NEAR(c.sxx[b], 0.0, 1e-10) << "width " << width << ", bin " << b;
      EXPECT_NEAR(c.sxy[b], 0.0, 1e-10) << "width " << width << ", bin " << b;
      EXPECT_NEAR(c.granular_temperature[b], 0.0, 1e-10) << "width " << width << ", bin " << b;
    }
    if (width != 1.0) continue;
    // The bias the linear profile removes: about the bin mean, a bin well inside the layer would
    // read (w^2/12 + <R^2>/5) rho g^2 = (0.0833 + 0.0500) rho; 3000 centres per bin scatter it by
    // a few percent, so 25 % tolerance.
    const std::size_t inner = 4;
    const Eigen::Vector3d u = sums.momentum[inner] / sums.mass[inner];
    const double about_bin_mean =
        (sums.velocity_moment[inner](0, 0) - sums.mass[inner] * u.x() * u.x()) /
        (20.0 * sums.bin_volume());
    const double rho = c.density[inner];
    EXPECT_NEAR(about_bin_mean, rho * (1.0 / 12.0 + 0.25 / 5.0), 0.25 * rho * 0.133);
  }
}

TEST(KineticStress, EqualsTheDirectFluctuationSumAboutTheLinearProfile) {
  // Random polydisperse positions spanning several bins: the linearity identity is exact, so
  // the binned estimate must equal sum_t sum_i m w (v - c - g dy)(v - c - g dy)^T / (F V), with
  // (c, g) the fitted profile of the bin, to round-off.
  dem::PortableRng rng(99);
  const BinSpec bins{.y_min = 0.0, .width = 0.5, .count = 12};
  std::vector<dem::ParticleFrame> snapshots;
  std::vector<ProfileFrame> frames;
  for (int t = 0; t < 5; ++t) {
    snapshots.push_back(random_frame(rng, 40, 0.6, 5.4, 1.0, [](dem::PortableRng& r) {
      return Eigen::Vector3d(r.uniform(0, 2), r.uniform(-1, 1), r.uniform(-1, 1));
    }));
    frames.push_back(measure_profile(snapshots.back(), bins));
  }
  const ProfileSums sums = sum_frames(frames);
  const ProfileColumns c = derive_profiles(sums, 2);
  for (std::size_t b = 0; b < bins.count; ++b) {
    if (!(sums.mass[b] > 0.0)) continue;
    const LinearVelocity mean = LinearVelocity::fit(BinMoments::of(sums, b));
    Eigen::Matrix3d direct = Eigen::Matrix3d::Zero();
    for (const auto& frame : snapshots) {
      for (std::size_t i = 0; i < frame.position.size(); ++i) {
        const double r = frame.radius[i];
        const double lower = bins.lower_edge(b);
        const double w =
            dem::measure::sphere_slab_volume(frame.position[i].y(), r, lower, lower + bins.width) /
            (4.0 / 3.0 * std::numbers::pi * r * r * r);
        const double dy = frame.position[i].y() - bins.centre(b);
        const Eigen::Vector3d dv = frame.velocity[i] - mean.at_centre - dy * mean.gradient;
        direct += frame.mass[i] * w * dv * dv.transpose();
      }
    }
    direct /= 5.0 * sums.bin_volume();
    // Two algebraically equal sums of ~200 O(10) terms: round-off ~1e-13.
    EXPECT_NEAR(c.sxx[b], direct(0, 0), 1e-11) << "bin " << b;
    EXPECT_NEAR(c.syy[b], direct(1, 1), 1e-11) << "bin " << b;
    EXPECT_NEAR(c.sxy[b], direct(0, 1), 1e-11) << "bin " << b;
    EXPECT_NEAR(c.syz[b], direct(1, 2), 1e-11) << "bin " << b;
  }
}

TEST(KineticStress, FramesWithoutOffsetMomentsFallBackToTheBinMean) {
  // Codec version 1 frames carry no offset moments: the fit is singular and the fluctuation is
  // taken about the bin mean, as before the moments existed.
  BinMoments m;
  m.mass = 2.0;
  m.momentum = Eigen::Vector3d(2.0, 0.0, 0.0);
  m.velocity_moment = Eigen::Vector3d(3.0, 1.0, 1.0).asDiagonal();
  const LinearVelocity mean = LinearVelocity::fit(m);
  EXPECT_EQ(mean.gradient, Eigen::Vector3d::Zero());
  EXPECT_EQ(mean.at_centre, Eigen::Vector3d(1.0, 0.0, 0.0));
  // sum m (v - u)^2 = 3 - 2 * 1^2 = 1 in xx.
  EXPECT_DOUBLE_EQ(fluctuation_moment(m, mean)(0, 0), 1.0);
}

}  // namespace
}  // namespace chuteflow::pipeline::sample
