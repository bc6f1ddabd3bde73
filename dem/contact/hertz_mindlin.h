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
  struct Params {          // dimensionless (dem/units.h)
    double young_modulus;  // E
    double poisson_ratio;  // nu
    double restitution;    // e_n
    double friction;       // mu (Coulomb)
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

  /// The tangential update and Coulomb rule (above): kCalibrated's strict cone or kLiggghts'
  /// test of the spring alone.
  enum class TangentialRule { kStrictCone, kSpringOnly };
  TangentialRule tangential_rule() const {
    return cap_spring_only_ ? TangentialRule::kSpringOnly : TangentialRule::kStrictCone;
  }

  /// One contact on plain components: what evaluate() computes, rolling resistance aside, with
  /// no branch (both sides of every choice are computed and one is selected), so that the
  /// engine's loop over a batch of contacts runs it in SIMD lanes. kRule must be
  /// tangential_rule() (a template argument, so that the choice is made outside such a loop).
  /// Vectors are (x, y, z).
  struct Lane {
    double overlap, n_x, n_y, n_z;  // in: delta > 0, the unit normal
    double v_x, v_y, v_z;           // in: relative surface velocity
    double r_eff, m_eff;            // in: R*, m*
    double s_x, s_y, s_z;           // in/out: the tangential spring xi
    double f_x, f_y, f_z;           // out: force on i
    double f_elastic;               // out: (4/3) E* sqrt(R*) delta^{3/2}
  };
  template <TangentialRule kRule>
  void evaluate_lane(Lane& lane, double dt) const;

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
  double e_star_;                                    // E*
  double g_star_;                                    // G*
  double normal_damping_;                            // c_n
  double tangential_damping_over_normal_stiffness_;  // gamma_t / sqrt(m* k_n) = c_t sqrt(4 G*/E*)
  double tangential_over_normal_stiffness_;          // k_t / k_n = 4 G* / E*
  bool clamp_normal_force_;                          // kCalibrated: F_n >= 0
  double normal_force_floor_;  // 0 when clamped, else -infinity (a select, not a branch)
  bool cap_spring_only_;       // kLiggghts: Coulomb tests the spring alone
};

template <HertzMindlin::TangentialRule kRule>
inline void HertzMindlin::evaluate_lane(Lane& c, double dt) const {
  const double sqrt_r_delta = std::sqrt(c.r_eff * c.overlap);
  const double k_n = 2.0 * e_star_ * sqrt_r_delta;
  const double sqrt_m_k_n = std::sqrt(c.m_eff * k_n);

  const double v_n = c.v_x * c.n_x + c.v_y * c.n_y + c.v_z * c.n_z;
  c.f_elastic = (k_n * c.overlap) * (2.0 / 3.0);
  const double f_n_damped = c.f_elastic - normal_damping_ * sqrt_m_k_n * v_n;
  const double f_n = f_n_damped < normal_force_floor_ ? normal_force_floor_ : f_n_damped;
  const double coulomb_limit = params_.friction * std::fabs(f_n);

  const double vt_x = c.v_x - v_n * c.n_x;
  const double vt_y = c.v_y - v_n * c.n_y;
  const double vt_z = c.v_z - v_n * c.n_z;
  const double k_t = tangential_over_normal_stiffness_ * k_n;
  const double gamma_t = tangential_damping_over_normal_stiffness_ * sqrt_m_k_n;
  double xi_x, xi_y, xi_z;           // the updated spring, before the Coulomb test
  double trial_x, trial_y, trial_z;  // the force the Coulomb test looks at
  if constexpr (kRule == TangentialRule::kSpringOnly) {
    // xi + v_t dt, its normal component removed; the spring force alone is tested.
    const double a_x = c.s_x + vt_x * dt;
    const double a_y = c.s_y + vt_y * dt;
    const double a_z = c.s_z + vt_z * dt;
    const double a_n = a_x * c.n_x + a_y * c.n_y + a_z * c.n_z;
    xi_x = a_x - a_n * c.n_x;
    xi_y = a_y - a_n * c.n_y;
    xi_z = a_z - a_n * c.n_z;
    trial_x = -k_t * xi_x;
    trial_y = -k_t * xi_y;
    trial_z = -k_t * xi_z;
  } else {
    // Turn the spring into the current tangent plane, keeping its length (a zero spring stays
    // zero: the ratio is then 0/0 and not selected), then add v_t dt; spring and damping
    // together are tested.
    const double spring_sq = c.s_x * c.s_x + c.s_y * c.s_y + c.s_z * c.s_z;
    const double s_n = c.s_x * c.n_x + c.s_y * c.n_y + c.s_z * c.n_z;
    const double p_x = c.s_x - s_n * c.n_x;
    const double p_y = c.s_y - s_n * c.n_y;
    const double p_z = c.s_z - s_n * c.n_z;
    const double projected_sq = p_x * p_x + p_y * p_y + p_z * p_z;
    const double restore_ratio = std::sqrt(spring_sq / projected_sq);
    const double restore = projected_sq > 0.0 ? restore_ratio : 0.0;
    xi_x = p_x * restore + vt_x * dt;
    xi_y = p_y * restore + vt_y * dt;
    xi_z = p_z * restore + vt_z * dt;
    trial_x = -k_t * xi_x - gamma_t * vt_x;
    trial_y = -k_t * xi_y - gamma_t * vt_y;
    trial_z = -k_t * xi_z - gamma_t * vt_z;
  }
  const double trial_sq = trial_x * trial_x + trial_y * trial_y + trial_z * trial_z;
  // Sliding: the tested force onto the cone, the spring carrying it alone, no damping.
  const bool sliding = trial_sq > coulomb_limit * coulomb_limit;
  const double cone_scale = coulomb_limit / std::sqrt(trial_sq);
  const double slide_x = trial_x * cone_scale;
  const double slide_y = trial_y * cone_scale;
  const double slide_z = trial_z * cone_scale;
  double stick_x = trial_x, stick_y = trial_y, stick_z = trial_z;
  if constexpr (kRule == TangentialRule::kSpringOnly) {  // sticking: the damping, uncapped
    stick_x = trial_x - gamma_t * vt_x;
    stick_y = trial_y - gamma_t * vt_y;
    stick_z = trial_z - gamma_t * vt_z;
  }
  const double f_t_x = sliding ? slide_x : stick_x;
  const double f_t_y = sliding ? slide_y : stick_y;
  const double f_t_z = sliding ? slide_z : stick_z;
  const double slid_x = -slide_x / k_t;
  const double slid_y = -slide_y / k_t;
  const double slid_z = -slide_z / k_t;
  c.s_x = sliding ? slid_x : xi_x;
  c.s_y = sliding ? slid_y : xi_y;
  c.s_z = sliding ? slid_z : xi_z;
  c.f_x = f_n * c.n_x + f_t_x;
  c.f_y = f_n * c.n_y + f_t_y;
  c.f_z = f_n * c.n_z + f_t_z;
}

inline HertzMindlin::Result HertzMindlin::evaluate(const Pair& pair, const Geometry& geometry,
                                                   const Motion& motion, double dt,
                                                   Eigen::Vector3d& tangential_spring) const {
  const Eigen::Vector3d& n = geometry.normal;
  const Eigen::Vector3d& v = motion.relative_velocity;
  Lane lane{geometry.overlap,
            n.x(),
            n.y(),
            n.z(),
            v.x(),
            v.y(),
            v.z(),
            pair.r_eff,
            pair.m_eff,
            tangential_spring.x(),
            tangential_spring.y(),
            tangential_spring.z(),
            0.0,
            0.0,
            0.0,
            0.0};
  if (cap_spring_only_) {
    evaluate_lane<TangentialRule::kSpringOnly>(lane, dt);
  } else {
    evaluate_lane<TangentialRule::kStrictCone>(lane, dt);
  }
  tangential_spring = Eigen::Vector3d(lane.s_x, lane.s_y, lane.s_z);
  Result result{Eigen::Vector3d(lane.f_x, lane.f_y, lane.f_z), Eigen::Vector3d::Zero()};
  if (params_.rolling_friction > 0.0) {
    const Eigen::Vector3d& w = motion.relative_angular_velocity;
    const Eigen::Vector3d w_r = w - w.dot(n) * n;
    const double w_r_sq = w_r.squaredNorm();
    if (w_r_sq > 0.0) {
      result.rolling_torque_on_i =
          (-params_.rolling_friction * pair.r_eff * lane.f_elastic / std::sqrt(w_r_sq)) * w_r;
    }
  }
  return result;
}

}  // namespace chuteflow::dem::contact
