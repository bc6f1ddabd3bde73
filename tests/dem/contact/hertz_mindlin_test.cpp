// HertzMindlin: validation, moduli, the force laws term by term, Coulomb, the spring's
// history, rolling resistance and the contact time.
#include "dem/contact/hertz_mindlin.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "dem/contact/restitution.h"
#include "dem/errors.h"

namespace chuteflow::dem::contact {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// The paper's grains: E = 1e7 Pa for d = 1 mm, rho = 2500 kg/m^3 is 7.79e5 m g / d^2.
constexpr double kYoung = 7.79e5;
constexpr double kPoisson = 0.3;

HertzMindlin::Params paper_params(double restitution = 0.5,
                                  DampingModel damping = DampingModel::kCalibrated) {
  return {kYoung, kPoisson, restitution, 0.5, damping, 0.0};
}

// Two unit spheres: R* = 1/4, m* = 1/2.
constexpr HertzMindlin::Pair kUnitPair{0.25, 0.5};
const Eigen::Vector3d kNormal = Eigen::Vector3d(1.0, 2.0, -2.0) / 3.0;

HertzMindlin::Motion at_rest() { return {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}; }

TEST(HertzMindlinParams, RejectsEachFieldOutOfRangeNamingFieldAndBound) {
  auto expect_rejected = [](HertzMindlin::Params params, const char* field, const char* bound) {
    try {
      params.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const ConfigError& error) {
      EXPECT_THAT(error.what(), AllOf(HasSubstr(field), HasSubstr(bound)));
    }
    EXPECT_THROW(HertzMindlin{params}, std::invalid_argument);
  };
  HertzMindlin::Params params = paper_params();
  params.young_modulus = 0.0;
  expect_rejected(params, "contact.young_modulus = 0", "0 < E");
  params = paper_params();
  params.poisson_ratio = 0.7;
  expect_rejected(params, "contact.poisson_ratio = 0.7", "0 <= nu < 0.5");
  params.poisson_ratio = -0.1;
  expect_rejected(params, "contact.poisson_ratio = -0.1", "0 <= nu < 0.5");
  params = paper_params();
  params.restitution = 1.3;
  expect_rejected(params, "contact.restitution = 1.3", "0.05 <= e_n <= 1");
  params.restitution = 0.0;
  expect_rejected(params, "contact.restitution = 0", "0.05 <= e_n <= 1");
  params = paper_params();
  params.friction = -0.5;
  expect_rejected(params, "contact.friction = -0.5", "0 <= mu");
  params = paper_params();
  params.rolling_friction = std::nan("");
  expect_rejected(params, "contact.rolling_friction", "0 <= mu_r");
  EXPECT_NO_THROW(paper_params().validate());
}

TEST(HertzMindlin, EffectiveModuliFollowLiggghtsDefinitions) {
  // LIGGGHTS (gran model hertz): 1/Y* = (1 - nu1^2)/Y1 + (1 - nu2^2)/Y2 and
  // 1/G* = 2 (2 - nu1)(1 + nu1)/Y1 + 2 (2 - nu2)(1 + nu2)/Y2, here for two like grains;
  // written independently of the implementation's E/(2(1-nu^2)), G/(2(2-nu)). Only rounding
  // separates them.
  const HertzMindlin law(paper_params());
  const double inverse_e_star = 2.0 * (1.0 - kPoisson * kPoisson) / kYoung;
  const double inverse_g_star = 2.0 * 2.0 * (2.0 - kPoisson) * (1.0 + kPoisson) / kYoung;
  EXPECT_NEAR(law.effective_young_modulus() * inverse_e_star, 1.0, 1e-14);
  EXPECT_NEAR(law.effective_shear_modulus() * inverse_g_star, 1.0, 1e-14);
  // G = E / (2 (1 + nu)): G* = G / (2 (2 - nu)).
  const double shear_modulus = kYoung / (2.0 * (1.0 + kPoisson));
  EXPECT_NEAR(law.effective_shear_modulus() * 2.0 * (2.0 - kPoisson) / shear_modulus, 1.0, 1e-14);
}

TEST(HertzMindlin, NormalForceIsHertzAtRest) {
  // No motion, no damping: F = (4/3) E* sqrt(R*) delta^{3/2} along n, to rounding.
  const HertzMindlin law(paper_params());
  const double e_star = kYoung / (2.0 * (1.0 - kPoisson * kPoisson));
  for (const double delta : {1e-6, 1e-4, 1e-3, 1e-2}) {
    Eigen::Vector3d spring = Eigen::Vector3d::Zero();
    const auto result = law.evaluate(kUnitPair, {delta, kNormal}, at_rest(), 1e-4, spring);
    const double expected = 4.0 / 3.0 * e_star * std::sqrt(0.25) * std::pow(delta, 1.5);
    EXPECT_NEAR(result.force_on_i.dot(kNormal) / expected, 1.0, 1e-13) << delta;
    EXPECT_NEAR((result.force_on_i - result.force_on_i.dot(kNormal) * kNormal).norm(), 0.0,
                1e-12 * expected);
    EXPECT_EQ(result.rolling_torque_on_i, Eigen::Vector3d::Zero());
  }
}

TEST(HertzMindlin, NormalForceScalesAsOverlapToThreeHalves) {
  // F(2 delta) / F(delta) = 2^{3/2} and dF/d(delta) = k_n = 2 E* sqrt(R* delta) (central
  // difference, relative error h^2 / delta^2 ~ 1e-6).
  const HertzMindlin law(paper_params());
  auto force = [&](double delta) {
    Eigen::Vector3d spring = Eigen::Vector3d::Zero();
    return law.evaluate(kUnitPair, {delta, kNormal}, at_rest(), 1e-4, spring)
        .force_on_i.dot(kNormal);
  };
  const double delta = 2e-3;
  EXPECT_NEAR(force(2.0 * delta) / force(delta), std::pow(2.0, 1.5), 1e-12);
  const double h = 2e-6;
  const double k_n = 2.0 * law.effective_young_modulus() * std::sqrt(0.25 * delta);
  EXPECT_NEAR((force(delta + h) - force(delta - h)) / (2.0 * h) / k_n, 1.0, 1e-6);
}

TEST(HertzMindlin, NormalDampingIsCalibratedCoefficientTimesSqrtMassStiffness) {
  // F_n = F_hertz - c_n sqrt(m* k_n) v_n, with c_n = c(e) (kCalibrated) or 2 sqrt(5/6)|beta|.
  for (const DampingModel model : {DampingModel::kCalibrated, DampingModel::kLiggghts}) {
    const HertzMindlin law(paper_params(0.5, model));
    const double c_n = model == DampingModel::kCalibrated
                           ? hertz_damping_coefficient(0.5, ContactEnd::kForceZero)
                           : liggghts_damping_coefficient(0.5);
    EXPECT_DOUBLE_EQ(law.normal_damping_coefficient(), c_n);
    const double delta = 1e-3;
    const double v_n = -0.7;  // approaching
    Eigen::Vector3d spring = Eigen::Vector3d::Zero();
    const auto result = law.evaluate(kUnitPair, {delta, kNormal},
                                     {v_n * kNormal, Eigen::Vector3d::Zero()}, 1e-4, spring);
    const double k_n = 2.0 * law.effective_young_modulus() * std::sqrt(0.25 * delta);
    const double expected = 2.0 / 3.0 * k_n * delta - c_n * std::sqrt(0.5 * k_n) * v_n;
    EXPECT_NEAR(result.force_on_i.dot(kNormal) / expected, 1.0, 1e-13);
  }
}

TEST(HertzMindlin, CalibratedForceIsNeverAttractiveLiggghtsMayBe) {
  // Small overlap, fast separation: the damping outweighs the spring. kCalibrated clamps the
  // total normal force at zero (exactly), kLiggghts keeps the attraction as LIGGGHTS does.
  const double delta = 1e-5;
  const HertzMindlin::Motion separating{2.0 * kNormal, Eigen::Vector3d::Zero()};
  Eigen::Vector3d spring = Eigen::Vector3d::Zero();
  const auto calibrated = HertzMindlin(paper_params(0.3, DampingModel::kCalibrated))
                              .evaluate(kUnitPair, {delta, kNormal}, separating, 1e-4, spring);
  EXPECT_EQ(calibrated.force_on_i.dot(kNormal), 0.0);
  spring.setZero();
  const auto liggghts = HertzMindlin(paper_params(0.3, DampingModel::kLiggghts))
                            .evaluate(kUnitPair, {delta, kNormal}, separating, 1e-4, spring);
  EXPECT_LT(liggghts.force_on_i.dot(kNormal), 0.0);
}

TEST(HertzMindlin, TangentialSpringAndDampingBelowTheCoulombLimit) {
  // A new contact with a slow tangential slip: xi = v_t dt, F_t = -k_t xi - gamma_t v_t with
  // k_t = 8 G* sqrt(R* delta), gamma_t = 2 sqrt(5/6)|beta| sqrt(m* k_t). Rounding only.
  const HertzMindlin law(paper_params(0.5));
  const double delta = 1e-3;
  const double dt = 1e-3;
  const Eigen::Vector3d v_t = Eigen::Vector3d(2.0, -1.0, 0.0).cross(kNormal).normalized() * 1e-3;
  Eigen::Vector3d spring = Eigen::Vector3d::Zero();
  const auto result =
      law.evaluate(kUnitPair, {delta, kNormal}, {v_t, Eigen::Vector3d::Zero()}, dt, spring);
  EXPECT_NEAR((spring - v_t * dt).norm(), 0.0, 1e-18);
  const double k_t = 8.0 * law.effective_shear_modulus() * std::sqrt(0.25 * delta);
  const double gamma_t = liggghts_damping_coefficient(0.5) * std::sqrt(0.5 * k_t);
  const Eigen::Vector3d expected = -k_t * v_t * dt - gamma_t * v_t;
  const Eigen::Vector3d f_t = result.force_on_i - result.force_on_i.dot(kNormal) * kNormal;
  EXPECT_NEAR((f_t - expected).norm() / expected.norm(), 0.0, 1e-13);
}

TEST(HertzMindlin, TangentialForceNeverExceedsCoulombAndSlidingSitsOnTheCone) {
  // Random contacts (fixed seed): |F_t| <= mu |F_n| always (to rounding, 1e-12 relative), and
  // where the trial force was cut, |F_t| = mu |F_n| and the stored spring alone carries it:
  // F_t = -k_t xi.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> overlap(1e-6, 2e-2);
  auto random_vector = [&](double scale) -> Eigen::Vector3d {
    const double x = unit(rng);
    const double y = unit(rng);
    const double z = unit(rng);
    return Eigen::Vector3d(x, y, z) * scale;
  };
  // kCalibrated only: kLiggghts follows LIGGGHTS' rule, whose damping may exceed the cone
  // (tests/dem/liggghts_law_test.cpp).
  int sliding = 0;
  {
    const HertzMindlin law({kYoung, kPoisson, 0.4, 0.3, DampingModel::kCalibrated, 0.0});
    for (int trial = 0; trial < 20000; ++trial) {
      const Eigen::Vector3d n = random_vector(1.0).normalized();
      const double delta = overlap(rng);
      const HertzMindlin::Motion motion{random_vector(3.0), random_vector(3.0)};
      Eigen::Vector3d spring = random_vector(1e-2);
      const auto result = law.evaluate(kUnitPair, {delta, n}, motion, 3e-4, spring);
      const double f_n = result.force_on_i.dot(n);
      const Eigen::Vector3d f_t = result.force_on_i - f_n * n;
      const double limit = 0.3 * std::fabs(f_n);
      ASSERT_LE(f_t.norm(), limit * (1.0 + 1e-12) + 1e-300);
      EXPECT_NEAR(spring.dot(n), 0.0, 1e-12 * spring.norm() + 1e-300);
      if (f_t.norm() >= limit * (1.0 - 1e-12) && limit > 0.0) {
        ++sliding;
        const double k_n = 2.0 * law.effective_young_modulus() * std::sqrt(0.25 * delta);
        const double k_t = 8.0 * law.effective_shear_modulus() * std::sqrt(0.25 * delta);
        EXPECT_NEAR((-k_t * spring - f_t).norm(), 0.0, 1e-9 * k_n * delta);
      }
    }
  }
  EXPECT_GT(sliding, 1000);  // the random cases do exercise the cut
}

TEST(HertzMindlin, SpringTurnsWithTheContactKeepingItsLength) {
  // With no tangential motion the old spring is turned into the new tangent plane: it ends
  // perpendicular to n with its length unchanged (rounding only).
  const HertzMindlin law(paper_params());
  const Eigen::Vector3d old_normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d spring(1e-5, 0.0, 0.0);  // in the old tangent plane
  const Eigen::Vector3d n =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()) * old_normal;  // turned by 0.1 rad
  law.evaluate(kUnitPair, {1e-3, n}, at_rest(), 1e-4, spring);
  EXPECT_NEAR(spring.dot(n), 0.0, 1e-20);
  EXPECT_NEAR(spring.norm(), 1e-5, 1e-18);
}

TEST(HertzMindlin, RollingTorqueIsConstantDirectionalAndOffByDefault) {
  const double delta = 1e-3;
  // w has a rolling part (tangent to the contact) and a torsion part along n.
  const Eigen::Vector3d rolling = Eigen::Vector3d(1.0, 0.0, 0.0).cross(kNormal).normalized();
  // Approaching, so that the damping makes F_n differ from the elastic force the torque uses.
  const HertzMindlin::Motion spinning{-0.5 * kNormal, 5.0 * rolling + 3.0 * kNormal};
  Eigen::Vector3d spring = Eigen::Vector3d::Zero();
  const auto off = HertzMindlin(paper_params()).evaluate(kUnitPair, {delta, kNormal}, spinning,
                                                         1e-4, spring);
  EXPECT_EQ(off.rolling_torque_on_i, Eigen::Vector3d::Zero());

  HertzMindlin::Params params = paper_params();
  params.rolling_friction = 0.1;
  const HertzMindlin law(params);
  spring.setZero();
  const auto on = law.evaluate(kUnitPair, {delta, kNormal}, spinning, 1e-4, spring);
  // M_r = -mu_r R* F_el w_r / |w_r|, F_el = (4/3) E* sqrt(R*) delta^{3/2}, torsion excluded.
  // Rounding only.
  const double f_elastic =
      4.0 / 3.0 * law.effective_young_modulus() * std::sqrt(0.25) * std::pow(delta, 1.5);
  ASSERT_GT(on.force_on_i.dot(kNormal), 1.1 * f_elastic);  // the damping is there
  const Eigen::Vector3d expected = -0.1 * 0.25 * f_elastic * rolling;
  EXPECT_NEAR((on.rolling_torque_on_i - expected).norm(), 0.0, 1e-13 * expected.norm());
  // Pure torsion gives no rolling torque.
  spring.setZero();
  const auto torsion = law.evaluate(kUnitPair, {delta, kNormal},
                                    {Eigen::Vector3d::Zero(), kNormal}, 1e-4, spring);
  EXPECT_EQ(torsion.rolling_torque_on_i, Eigen::Vector3d::Zero());
}

TEST(HertzMindlin, ForceTurnsWithTheFrame) {
  // Objectivity: rotating the normal, the velocities and the spring rotates the force and the
  // new spring (rounding only).
  HertzMindlin::Params params = paper_params(0.4);
  params.rolling_friction = 0.05;
  const HertzMindlin law(params);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 1.0, 0.2).normalized()).toRotationMatrix();
  const HertzMindlin::Motion motion{Eigen::Vector3d(-0.3, 0.2, 0.1), Eigen::Vector3d(1, -2, 3)};
  const Eigen::Vector3d spring0(2e-4, -1e-4, 5e-5);
  Eigen::Vector3d spring = spring0;
  Eigen::Vector3d turned_spring = rotation * spring0;
  const auto result = law.evaluate(kUnitPair, {2e-3, kNormal}, motion, 1e-3, spring);
  const auto turned = law.evaluate(
      kUnitPair, {2e-3, rotation * kNormal},
      {rotation * motion.relative_velocity, rotation * motion.relative_angular_velocity}, 1e-3,
      turned_spring);
  const double scale = result.force_on_i.norm();
  EXPECT_NEAR((turned.force_on_i - rotation * result.force_on_i).norm(), 0.0, 1e-12 * scale);
  EXPECT_NEAR((turned.rolling_torque_on_i - rotation * result.rolling_torque_on_i).norm(), 0.0,
              1e-12 * scale);
  EXPECT_NEAR((turned_spring - rotation * spring).norm(), 0.0, 1e-12 * spring.norm());
}

TEST(HertzMindlin, ContactTimeIsTheHertzDuration) {
  // t_c = 2.8683 (m*^2 / (R* E*^2 v))^{1/5}; the prefactor is quoted to 5 digits (and is
  // exactly 2 x_max I (9/16)^{1/5}), so 2e-5 relative.
  const HertzMindlin law(paper_params());
  const double e_star = law.effective_young_modulus();
  for (const double v : {0.1, 1.0, 10.0}) {
    const double t_c = law.contact_time(kUnitPair, v);
    const double expected = 2.8683 * std::pow(0.25 / (0.25 * e_star * e_star * v), 0.2);
    EXPECT_NEAR(t_c / expected, 1.0, 2e-5) << v;
  }
  // The paper's grains at sqrt(g d): t_c = 0.0160 sqrt(d/g) (reference-codes notes).
  EXPECT_NEAR(law.contact_time(kUnitPair, 1.0), 0.0160, 5e-5);
}

}  // namespace
}  // namespace chuteflow::dem::contact
