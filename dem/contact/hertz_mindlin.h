// Hertz–Mindlin contact law with history, viscous damping from a restitution coefficient, Coulomb
// friction and optional rolling resistance. Dimensionless, in the units of dem/units.h.
//
// Symbols (i: the particle the force acts on; partner: another particle or a fixed base sphere):
//   R* = Ri Rj / (Ri + Rj)             effective radius (Pair::r_eff)
//   m* = mi mj / (mi + mj)             effective mass (Pair::m_eff; m* = mi against a fixed sphere)
//   delta > 0                          overlap; n the unit normal from the partner's centre to i's
//   E* = E / (2 (1 - nu^2))            effective Young's modulus, like materials
//   G  = E / (2 (1 + nu)),  G* = G / (2 (2 - nu))   shear modulus and its effective value
//   v = Motion::relative_velocity      velocity of i's surface relative to the partner's at the
//                                      contact point; v_n = v.n, v_t = v - v_n n
//
// Normal (Hertz 1882; LIGGGHTS `model hertz`):
//   k_n = 2 E* sqrt(R* delta)                          the Hertz stiffness dF/d(delta)
//   F_n = (4/3) E* sqrt(R*) delta^{3/2} - gamma_n v_n,  gamma_n = c_n sqrt(m* k_n)
// Damping proportional to delta^{1/4} gives a restitution independent of impact speed (Tsuji,
// Tanaka & Ishida 1992). The coefficient c_n and the end-of-contact rule depend on DampingModel:
//   kCalibrated: F_n is clamped at zero (the contact ends when the total normal force vanishes,
//     no attraction), and c_n = c(e_n) is calibrated on the exact scaled Hertz collision
//     (dem/contact/restitution.h), so that the rebound velocity is e_n times the impact velocity.
//   kLiggghts: c_n = 2 sqrt(5/6) |beta|, beta = ln e / sqrt(ln^2 e + pi^2), and F_n may become
//     attractive at the end of the contact, exactly as LIGGGHTS 3.8 `model hertz` (limitForce off).
//     The restitution this really gives is measured in docs/contact.md. kLiggghts also selects
//     LIGGGHTS' tangential update and Coulomb rule (below): it is LIGGGHTS' whole law, for
//     cross-validation.
//
// Tangential (Mindlin 1949, Mindlin & Deresiewicz 1953, in the LIGGGHTS `tangential history` form):
//   k_t = 8 G* sqrt(R* delta),  gamma_t = 2 sqrt(5/6) |beta| sqrt(m* k_t)  (both damping models)
//   xi, the tangential spring (stored per contact by the engine, zero at first touch). The
//   Coulomb limit is mu |F_n| with F_n the total normal force (damping included) in both models;
//   the update and the cap depend on DampingModel:
//   kCalibrated: each call first turns the old xi into the current tangent plane (project out n,
//     restore |xi|), then adds v_t dt. Trial force F_t = -k_t xi - gamma_t v_t. If
//     |F_t| > mu |F_n|, the contact slides: F_t is scaled onto the cone,
//     F_t <- mu |F_n| F_t / |F_t|, and the spring is reset to carry that force alone,
//     xi <- -F_t / k_t, so |F_t| <= mu |F_n| always holds. (LAMMPS granular resets instead
//     xi <- -(F_t + gamma_t v_t) / k_t; where the damping alone exceeds the cone, at first touch at
//     speed, that turns the spring against the slip, which the rule here avoids.)
//   kLiggghts, exactly LIGGGHTS 3.8 `tangential history`: xi <- xi + v_t dt, then the normal
//     component is removed (|xi| not restored). Only the spring is tested: if k_t |xi| > mu |F_n|
//     the contact slides with F_t = -mu |F_n| xi / |xi| and xi <- -F_t / k_t, without damping;
//     otherwise F_t = -k_t xi - gamma_t v_t, which may exceed mu |F_n| (the damping is not
//     capped). In oblique impacts (v_t / v_n >~ mu) the damping then outweighs the cone early in
//     each contact, so LIGGGHTS dissipates more tangential energy than the strict cone; the chute
//     flow depends on it (docs/validation.md).
//   LIGGGHTS' lever arm is r - delta/2 where the engine uses r (a relative 1e-3 at chute overlaps).
//
// Rolling resistance (optional, rolling_friction = mu_r > 0; LIGGGHTS `rolling_friction cdt`,
// constant directional torque, Ai, Chen, Rotter & Ooi 2011):
//   w_r = omega_i - omega_partner projected onto the tangent plane (torsion excluded),
//   M_r = -mu_r R* F_el w_r / |w_r|  (zero when w_r = 0), F_el = (4/3) E* sqrt(R*) delta^{3/2}
//   the elastic normal force (LIGGGHTS' k_n delta).
//
// The engine integrates with velocity Verlet and passes the half-step velocity in Motion, so the
// damping force lags by dt/2; the restitution error this causes is measured in docs/contact.md.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace chuteflow::dem::contact {

enum class DampingModel { kCalibrated, kLiggghts };

class HertzMindlin {
 public:
  struct Params {            // dimensionless (dem/units.h)
    double young_modulus;    // E
    double poisson_ratio;    // nu
    double restitution;      // e_n
    double friction;         // mu (Coulomb)
    DampingModel damping = DampingModel::kCalibrated;
    double rolling_friction = 0.0;  // mu_r; off by default
    /// Throws dem::ConfigError (a std::invalid_argument) naming the field and its bound.
    void validate() const;
  };

  /// Validates, then derives E*, G* and the damping coefficients once.
  explicit HertzMindlin(const Params& params);

  struct Pair {
    double r_eff;  // R*
    double m_eff;  // m*
  };
  struct Geometry {
    double overlap;          // delta > 0
    Eigen::Vector3d normal;  // unit, from the partner's centre to i's centre
  };
  struct Motion {
    Eigen::Vector3d relative_velocity;          // of i's surface relative to the partner's
    Eigen::Vector3d relative_angular_velocity;  // omega_i - omega_partner
  };
  struct Result {
    Eigen::Vector3d force_on_i;
    Eigen::Vector3d rolling_torque_on_i;
  };

  /// The contact force on i (the partner gets minus it) and the rolling torque on i; updates the
  /// contact's tangential spring xi in place. No allocation, no I/O.
  Result evaluate(const Pair& pair, const Geometry& geometry, const Motion& motion, double dt,
                  Eigen::Vector3d& tangential_spring) const;

  /// Duration of an elastic Hertz contact at the given impact speed,
  /// t_c = 2.868 (m*^2 / (R* E*^2 v))^{1/5}.
  double contact_time(const Pair& pair, double impact_speed) const;

  const Params& params() const { return params_; }
  double effective_young_modulus() const { return e_star_; }
  double effective_shear_modulus() const { return g_star_; }
  /// c_n in gamma_n = c_n sqrt(m* k_n).
  double normal_damping_coefficient() const { return normal_damping_; }

 private:
  Params params_;
  double e_star_;            // E*
  double g_star_;            // G*
  double normal_damping_;    // c_n
  double tangential_damping_over_normal_stiffness_;  // gamma_t / sqrt(m* k_n) = c_t sqrt(4 G*/E*)
  double tangential_over_normal_stiffness_;          // k_t / k_n = 4 G* / E*
  bool clamp_normal_force_;  // kCalibrated: F_n >= 0
  bool cap_spring_only_;     // kLiggghts: Coulomb tests the spring alone
};

inline HertzMindlin::Result HertzMindlin::evaluate(const Pair& pair, const Geometry& geometry,
                                                   const Motion& motion, double dt,
                                                   Eigen::Vector3d& tangential_spring) const {
  const Eigen::Vector3d& n = geometry.normal;
  const double delta = geometry.overlap;
  const double sqrt_r_delta = std::sqrt(pair.r_eff * delta);
  const double k_n = 2.0 * e_star_ * sqrt_r_delta;
  const double sqrt_m_k_n = std::sqrt(pair.m_eff * k_n);

  const double v_n = motion.relative_velocity.dot(n);
  const double f_elastic = (k_n * delta) * (2.0 / 3.0);
  double f_n = f_elastic - normal_damping_ * sqrt_m_k_n * v_n;
  if (clamp_normal_force_ && f_n < 0.0) f_n = 0.0;  // not std::fmax: that is a libm call
  const double coulomb_limit = params_.friction * std::fabs(f_n);

  const Eigen::Vector3d v_t = motion.relative_velocity - v_n * n;
  const double k_t = tangential_over_normal_stiffness_ * k_n;
  const double gamma_t = tangential_damping_over_normal_stiffness_ * sqrt_m_k_n;
  Eigen::Vector3d f_t;
  if (cap_spring_only_) {
    tangential_spring += v_t * dt;
    tangential_spring -= tangential_spring.dot(n) * n;
    f_t = -k_t * tangential_spring;
    const double spring_force_sq = f_t.squaredNorm();
    if (spring_force_sq > coulomb_limit * coulomb_limit) {
      f_t *= coulomb_limit / std::sqrt(spring_force_sq);
      tangential_spring = -f_t / k_t;
    } else {
      f_t -= gamma_t * v_t;
    }
  } else {
    // Turn the spring into the current tangent plane, keeping its length.
    const double spring_sq = tangential_spring.squaredNorm();
    tangential_spring -= tangential_spring.dot(n) * n;
    const double projected_sq = tangential_spring.squaredNorm();
    tangential_spring *= projected_sq > 0.0 ? std::sqrt(spring_sq / projected_sq) : 0.0;
    tangential_spring += v_t * dt;
    f_t = -k_t * tangential_spring - gamma_t * v_t;
    const double f_t_sq = f_t.squaredNorm();
    if (f_t_sq > coulomb_limit * coulomb_limit) {
      f_t *= coulomb_limit / std::sqrt(f_t_sq);
      tangential_spring = -f_t / k_t;
    }
  }

  Result result{f_n * n + f_t, Eigen::Vector3d::Zero()};
  if (params_.rolling_friction > 0.0) {
    const Eigen::Vector3d& w = motion.relative_angular_velocity;
    const Eigen::Vector3d w_r = w - w.dot(n) * n;
    const double w_r_sq = w_r.squaredNorm();
    if (w_r_sq > 0.0) {
      result.rolling_torque_on_i =
          (-params_.rolling_friction * pair.r_eff * f_elastic / std::sqrt(w_r_sq)) * w_r;
    }
  }
  return result;
}

}  // namespace chuteflow::dem::contact
