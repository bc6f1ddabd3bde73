// The LIGGGHTS 3.8 tangential rule of DampingModel::kLiggghts (dem/contact/hertz_mindlin.h) term by
// term, and a sphere sliding into rolling on a nearly flat base through the engine, against the
// rigid-body result. The trajectory comparison with LIGGGHTS itself is
// bench/vs-liggghts/two_body.py (docs/validation.md).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

#include "dem/contact/hertz_mindlin.h"
#include "dem/simulation.h"
#include "scenes.h"

namespace chuteflow::dem {
namespace {

using contact::DampingModel;
using contact::HertzMindlin;

// The paper's grains: E = 1e7 Pa for d = 1 mm, rho = 2500 kg/m^3 is 7.79e5 m g / d^2.
constexpr double kYoung = 7.79e5;
constexpr double kFriction = 0.5;
constexpr HertzMindlin::Pair kUnitPair{0.25, 0.5};  // two unit spheres: R* = 1/4, m* = 1/2
const Eigen::Vector3d kNormal = Eigen::Vector3d(1.0, 2.0, -2.0) / 3.0;

HertzMindlin law(DampingModel model) {
  return HertzMindlin({kYoung, 0.3, 0.5, kFriction, model, 0.0});
}

struct Split {
  double f_n;
  Eigen::Vector3d f_t;
};
Split split(const HertzMindlin::Result& result, const Eigen::Vector3d& n) {
  const double f_n = result.force_on_i.dot(n);
  return {f_n, result.force_on_i - f_n * n};
}

double tangential_stiffness(const HertzMindlin& l, double delta) {
  return 8.0 * l.effective_shear_modulus() * std::sqrt(kUnitPair.r_eff * delta);
}

TEST(LiggghtsLaw, StickingContactAddsDampingBeyondTheCone) {
  // A fresh contact slipping fast: the spring k_t v_t dt is far below mu |F_n|, so LIGGGHTS
  // sticks and adds -gamma_t v_t uncapped; the sum exceeds the cone (here ~10x). kCalibrated cuts
  // the same trial force to the cone. Rounding only (1e-12 relative).
  const double delta = 1e-4, dt = 1e-4;
  const Eigen::Vector3d v_t = Eigen::Vector3d(2.0, -1.0, 0.0).cross(kNormal).normalized() * 2.0;
  const HertzMindlin::Motion motion{v_t - 0.3 * kNormal, Eigen::Vector3d::Zero()};
  const HertzMindlin liggghts = law(DampingModel::kLiggghts);
  Eigen::Vector3d spring = Eigen::Vector3d::Zero();
  const Split l =
      split(liggghts.evaluate(kUnitPair, {delta, kNormal}, motion, dt, spring), kNormal);
  const double k_t = tangential_stiffness(liggghts, delta);
  ASSERT_LT(k_t * (v_t * dt).norm(), kFriction * std::fabs(l.f_n));  // the spring sticks
  const double gamma_t = liggghts.normal_damping_coefficient() * std::sqrt(kUnitPair.m_eff * k_t);
  const Eigen::Vector3d expected = -k_t * v_t * dt - gamma_t * v_t;
  EXPECT_LT((l.f_t - expected).norm(), 1e-12 * expected.norm());
  EXPECT_GT(l.f_t.norm(), 2.0 * kFriction * std::fabs(l.f_n));
  EXPECT_LT((spring - v_t * dt).norm(), 1e-12 * (v_t * dt).norm());

  spring.setZero();
  const Split c = split(
      law(DampingModel::kCalibrated).evaluate(kUnitPair, {delta, kNormal}, motion, dt, spring),
      kNormal);
  EXPECT_NEAR(c.f_t.norm(), kFriction * std::fabs(c.f_n), 1e-12 * std::fabs(c.f_n));
}

TEST(LiggghtsLaw, SlidingSpringIsCutToTheConeWithoutDamping) {
  // A stretched spring beyond mu |F_n|: F_t = -mu |F_n| xi / |xi| with xi = P_n(xi_old + v_t dt)
  // (the damping dropped even though v_t is large and not along xi), and the spring is reset to
  // carry F_t alone. Rounding only.
  const double delta = 1e-3, dt = 1e-4;
  const HertzMindlin liggghts = law(DampingModel::kLiggghts);
  const Eigen::Vector3d t1 = Eigen::Vector3d(2.0, -1.0, 0.0).cross(kNormal).normalized();
  const Eigen::Vector3d t2 = kNormal.cross(t1);
  Eigen::Vector3d spring = 0.05 * t1;
  const Eigen::Vector3d v_t = 1.5 * t2;
  const Split l = split(
      liggghts.evaluate(kUnitPair, {delta, kNormal}, {v_t, Eigen::Vector3d::Zero()}, dt, spring),
      kNormal);
  const Eigen::Vector3d stretched = 0.05 * t1 + v_t * dt;
  const Eigen::Vector3d expected = -kFriction * std::fabs(l.f_n) * stretched.normalized();
  EXPECT_LT((l.f_t - expected).norm(), 1e-12 * expected.norm());
  const double k_t = tangential_stiffness(liggghts, delta);
  EXPECT_LT((-k_t * spring - l.f_t).norm(), 1e-12 * expected.norm());
}

TEST(LiggghtsLaw, SpringIsProjectedOntoTheNewPlaneNotTurned) {
  // LIGGGHTS removes the normal part of the spring without restoring its length: a spring of
  // length s in the old plane, normal turned by a, keeps s cos a (kCalibrated keeps s).
  const double angle = 0.1;
  const Eigen::Vector3d n =
      Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ();
  const HertzMindlin::Motion at_rest{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d spring(1e-5, 0.0, 0.0);
  law(DampingModel::kLiggghts).evaluate(kUnitPair, {1e-3, n}, at_rest, 1e-4, spring);
  EXPECT_NEAR(spring.dot(n), 0.0, 1e-20);
  EXPECT_NEAR(spring.norm(), 1e-5 * std::cos(angle), 1e-18);
}

/// A unit sphere launched at v0 = 1 along x without spin on the top of one fixed base sphere of
/// radius 50 (a nearly flat support), under vertical gravity; returns (v_x, r w_z) at `time`.
std::pair<double, double> slide(DampingModel model, double time) {
  using testing::Sphere;
  SceneConfig scene = paper_scene(120.0, 1);
  scene.contact.damping = model;
  scene.base.diameter = 100.0;
  Sphere sphere;
  // Resting on the base at the static Hertz overlap m g = (4/3) E* sqrt(R*) delta^{3/2}.
  const HertzMindlin l(scene.contact.law_params());
  const double r_eff = 0.5 * 50.0 / 50.5;
  const double overlap =
      std::pow(1.0 / (4.0 / 3.0 * l.effective_young_modulus() * std::sqrt(r_eff)), 2.0 / 3.0);
  sphere.position = Eigen::Vector3d(60.0, 50.5 - overlap, 60.0);
  sphere.velocity = Eigen::Vector3d(1.0, 0.0, 0.0);
  State state = testing::make_state(scene, {sphere}, false);
  state.base_position = {Eigen::Vector3d(60.0, 0.0, 60.0)};
  state.base_radius = 50.0;
  Simulation simulation(std::move(state), 1, InstabilityLimits{});
  simulation.advance(std::llround(time / simulation.dt()));
  const Particles& p = simulation.particles();
  return {p.velocity[0].x(), -p.radius[0] * p.angular_velocity[0].z()};
}

TEST(LiggghtsLaw, SlidingSphereDeceleratesAtMuGAndRollsAtFiveSevenths) {
  // Rigid-body Coulomb sliding on a flat: v = v0 - mu g t, r w = (5/2) mu g t, until rolling at
  // t* = 2 v0 / (7 mu g) = 0.571 with v = (5/7) v0, then constant. Both rules give this (the
  // damping is dropped while sliding in each). Tolerance 1 %: the support's slope (x / 50
  // <= 0.012 over the run) changes v by < 0.5 %, the elastic tangential spring by less.
  for (const DampingModel model : {DampingModel::kLiggghts, DampingModel::kCalibrated}) {
    const auto [v_mid, rw_mid] = slide(model, 0.3);
    EXPECT_NEAR(v_mid, 1.0 - kFriction * 0.3, 0.01) << static_cast<int>(model);
    EXPECT_NEAR(rw_mid, 2.5 * kFriction * 0.3, 0.01) << static_cast<int>(model);
    const auto [v_end, rw_end] = slide(model, 1.0);
    EXPECT_NEAR(v_end, 5.0 / 7.0, 0.01) << static_cast<int>(model);
    EXPECT_NEAR(rw_end, v_end, 0.005) << static_cast<int>(model);  // rolling without slip
  }
}

}  // namespace
}  // namespace chuteflow::dem
