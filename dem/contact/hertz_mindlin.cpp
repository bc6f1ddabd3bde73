#include "dem/contact/hertz_mindlin.h"

#include "dem/contact/restitution.h"
#include "dem/errors.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

namespace chuteflow::dem::contact {
namespace {

void require(bool holds, const char* field, double value, const char* bound) {
  if (holds) return;
  std::ostringstream message;
  message << "contact." << field << " = " << value << ": must satisfy " << bound;
  throw ConfigError(message.str());
}

}  // namespace

void HertzMindlin::Params::validate() const {
  require(young_modulus > 0.0 && std::isfinite(young_modulus), "young_modulus", young_modulus,
          "0 < E < inf");
  require(poisson_ratio >= 0.0 && poisson_ratio < 0.5, "poisson_ratio", poisson_ratio,
          "0 <= nu < 0.5");
  require(restitution >= kMinCalibratedRestitution && restitution <= 1.0, "restitution",
          restitution, "0.05 <= e_n <= 1");
  require(friction >= 0.0 && std::isfinite(friction), "friction", friction, "0 <= mu < inf");
  require(rolling_friction >= 0.0 && std::isfinite(rolling_friction), "rolling_friction",
          rolling_friction, "0 <= mu_r < inf");
  require(damping == DampingModel::kCalibrated || damping == DampingModel::kLiggghts, "damping",
          static_cast<double>(damping), "kCalibrated or kLiggghts");
}

HertzMindlin::HertzMindlin(const Params& params) : params_(params) {
  params_.validate();
  const double nu = params_.poisson_ratio;
  e_star_ = params_.young_modulus / (2.0 * (1.0 - nu * nu));
  const double shear_modulus = params_.young_modulus / (2.0 * (1.0 + nu));
  g_star_ = shear_modulus / (2.0 * (2.0 - nu));
  tangential_over_normal_stiffness_ = 4.0 * g_star_ / e_star_;
  const double linear_spring_damping = liggghts_damping_coefficient(params_.restitution);
  tangential_damping_over_normal_stiffness_ =
      linear_spring_damping * std::sqrt(tangential_over_normal_stiffness_);
  clamp_normal_force_ = params_.damping == DampingModel::kCalibrated;
  cap_spring_only_ = params_.damping == DampingModel::kLiggghts;
  normal_force_floor_ = clamp_normal_force_ ? 0.0 : -std::numeric_limits<double>::infinity();
  normal_damping_ = clamp_normal_force_
                        ? hertz_damping_coefficient(params_.restitution, ContactEnd::kForceZero)
                        : linear_spring_damping;
}

double HertzMindlin::contact_time(const Pair& pair, double impact_speed) const {
  // t_c = 2 (L / v0) x_max I with the scaled peak x_max = (5/4)^{2/5} and
  // I = int_0^1 du / sqrt(1 - u^{5/2}) = (2/5) Gamma(2/5) Gamma(1/2) / Gamma(9/10);
  // L / v0 = (m* / ((4/3) E* sqrt(R*)))^{2/5} v0^{-1/5}. The prefactor is 2.8683.
  const double integral = 0.4 * std::tgamma(0.4) * std::sqrt(std::numbers::pi) / std::tgamma(0.9);
  const double hertz_constant = (4.0 / 3.0) * e_star_ * std::sqrt(pair.r_eff);
  const double time_scale =
      std::pow(pair.m_eff / hertz_constant, 0.4) * std::pow(impact_speed, -0.2);
  return 2.0 * std::pow(1.25, 0.4) * integral * time_scale;
}

}  // namespace chuteflow::dem::contact
