// choose_numerics: tighter targets cost more, never less; each choice states its rule.
#include "pipeline/accuracy/numerics.h"
#include "pipeline/accuracy/overlap_check.h"
#include "pipeline/errors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace chuteflow::pipeline::accuracy {
namespace {

TEST(Numerics, TighterTargetsGiveSmallerStepsLongerRunsStifferGrains) {
  const SceneDemand scene;
  AccuracyTarget loose;
  loose.relative_error = 0.05;
  loose.restitution_error = 0.01;
  loose.overlap_fraction = 0.02;
  AccuracyTarget tight;
  tight.relative_error = 0.01;
  tight.restitution_error = 0.001;
  tight.overlap_fraction = 0.0005;  // binds above the 1e7 Pa accuracy floor at h = 20 d
  const Numerics a = choose_numerics(loose, scene);
  const Numerics b = choose_numerics(tight, scene);
  EXPECT_LT(b.dt_fraction, a.dt_fraction);
  EXPECT_GT(b.duration, a.duration);
  EXPECT_GT(b.young_modulus, a.young_modulus);
  EXPECT_DOUBLE_EQ(a.young_modulus, kMinAccurateYoungModulus);  // the loose one is the floor
  // The window scales as target^-2 / area beyond the onset: 5x tighter is 25x the window on the
  // same base (exact by construction, so to round-off); the tight target also takes the larger
  // base, whose area shortens the window.
  EXPECT_GT(b.box, a.box);
  EXPECT_NEAR(
      (b.duration - kOnsetTime) * b.box * b.box / ((a.duration - kOnsetTime) * a.box * a.box), 25.0,
      1e-9);
  EXPECT_GE(a.reasons.size(), 3u);
}

TEST(Numerics, RestitutionTargetPicksTheFewestStepsPerContactThatMeetIt) {
  AccuracyTarget target;
  target.restitution_error = 0.005;  // 0.5 %: 30 steps (0.44 %) in docs/contact.md, 25 is 0.70 %
  const Numerics n = choose_numerics(target, SceneDemand{});
  EXPECT_DOUBLE_EQ(n.dt_fraction, std::min(1.0 / 30.0, kMaxAccurateDtFraction));
  EXPECT_LE(restitution_error_at(1.0 / n.dt_fraction), 0.005);
}

TEST(Numerics, OverlapRuleInvertsTheHertzEstimate) {
  // minimum_young_modulus is the inverse of delta = (3 F / (2 E*))^(2/3): putting its E back in
  // must return the fraction (exact algebra, so to round-off).
  const double h = 20.0, phi = 0.6, theta = 0.5, nu = 0.3, f = 0.01;
  const double e = minimum_young_modulus(h, phi, theta, nu, f);
  const double pressure = phi * (6.0 / std::numbers::pi) * std::cos(theta) * h;
  const double e_star = e / (2.0 * (1.0 - nu * nu));
  EXPECT_NEAR(std::pow(1.5 * pressure / e_star, 2.0 / 3.0), f, 1e-12);
}

TEST(Numerics, ATargetTighterThanTheSmallBasesBiasOfIAsksForTheLargerBase) {
  SceneDemand scene;
  scene.box = 6.0;
  AccuracyTarget loose;
  loose.relative_error = 0.05;  // above the 6d base's 4.1 % bias of I: 6d will do
  AccuracyTarget tight;
  tight.relative_error = 0.02;
  EXPECT_DOUBLE_EQ(choose_numerics(loose, scene).box, kMinAccurateBox);
  const Numerics n = choose_numerics(tight, scene);
  EXPECT_DOUBLE_EQ(n.box, kMinBoxForTightTargets);
  EXPECT_TRUE(std::any_of(n.reasons.begin(), n.reasons.end(), [](const std::string& reason) {
    return reason.find("box raised to 20 d") != std::string::npos;
  }));
}

TEST(Numerics, TheBoxIsAMultipleOfTheBaseSpheresSoTheBaseKeepsItsSpacing) {
  // A 15d box would get 8 base spheres of 2d at 1.875d (dem/base.cpp): another, smoother base,
  // whose I came out 11 % lower in the study. 15d is rounded up to 16d, 20d stays.
  SceneDemand scene;
  scene.box = 15.0;
  const Numerics n = choose_numerics(AccuracyTarget{}, scene);
  EXPECT_DOUBLE_EQ(n.box, 16.0);
  scene.box = 20.0;
  EXPECT_DOUBLE_EQ(choose_numerics(AccuracyTarget{}, scene).box, 20.0);
  scene.base_diameter = 3.0;
  EXPECT_DOUBLE_EQ(choose_numerics(AccuracyTarget{}, scene).box, 21.0);
}

TEST(Numerics, RejectsTargetsOutOfRange) {
  AccuracyTarget target;
  target.overlap_fraction = 0.2;
  EXPECT_THROW(choose_numerics(target, SceneDemand{}), InputError);
}

}  // namespace
}  // namespace chuteflow::pipeline::accuracy
