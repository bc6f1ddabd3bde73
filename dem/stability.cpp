#include "dem/stability.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "dem/time_step.h"

namespace chuteflow::dem {
namespace {

/// 2 / (omega_max t_c): omega_max^2 = (3/2) K delta_max^{1/2} / m* at the deepest overlap of a
/// Hertz impact (F = K delta^{3/2}), with (2/5) K delta_max^{5/2} = m* v^2 / 2 and
/// t_c = 2.9432 delta_max / v, gives omega_max t_c = 2.9432 sqrt(15 / 8) = 4.030 at any v.
constexpr double kUndampedBound = 2.0 / (2.9432 * 1.3693064);

}  // namespace

std::string format_figure(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

double damping_ratio(double restitution) {
  const double log_e = std::log(restitution);
  return -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
}

StabilityCheck::StabilityCheck(const SceneConfig& scene, double dt, const InstabilityLimits& limits)
    : dt_(dt), limits_(limits) {
  const double z = damping_ratio(scene.contact.restitution);
  bound_factor_ = kUndampedBound * (std::sqrt(1.0 + z * z) - z);
  const double smallest_diameter = 1.0 - scene.polydispersity;
  bound_at_unit_speed_ =
      bound_factor_ * smallest_diameter * characteristic_contact_time(scene.contact);
  // dt = bound v^{-1/5}  <=>  v = (bound / dt)^5
  impact_speed_limit_ = std::pow(bound_at_unit_speed_ / dt_, 5.0);
}

double StabilityCheck::stable_dt(double impact_speed) const {
  return bound_at_unit_speed_ * std::pow(impact_speed, -0.2);
}

bool StabilityCheck::numerical(const kernels::StepTally& step) const {
  return step.non_finite || step.max_impact_speed > impact_speed_limit_;
}

bool StabilityCheck::failed(const kernels::StepTally& step) const {
  return numerical(step) ||
         (limits_.max_overlap_fraction && step.max_overlap > *limits_.max_overlap_fraction) ||
         step.max_kinetic_energy > limits_.max_kinetic_energy;
}

std::string StabilityCheck::cause(const kernels::StepTally& step) const {
  if (step.non_finite) return "a non-finite velocity";
  if (step.max_impact_speed > impact_speed_limit_) {
    const double v = step.max_impact_speed;
    return "a normal impact at " + format_figure(v) +
           " sqrt(g d), for which dt = " + format_figure(dt_) +
           " is above the stability bound of velocity Verlet, " + format_figure(stable_dt(v)) +
           " (" + format_figure(bound_factor_) +
           " times the Hertz contact time of the smallest grains at " + "that speed, " +
           format_figure(stable_dt(v) / bound_factor_) + ")";
  }
  if (limits_.max_overlap_fraction && step.max_overlap > *limits_.max_overlap_fraction) {
    return "an overlap of " + format_figure(step.max_overlap) + " d (limit " +
           format_figure(*limits_.max_overlap_fraction) +
           " d) set by instability.max_overlap_fraction";
  }
  return "a particle kinetic energy of " + format_figure(step.max_kinetic_energy) +
         " m g d (limit " + format_figure(limits_.max_kinetic_energy) + ")";
}

std::optional<std::string> StabilityCheck::interval_cause(const IntervalFigures& interval) const {
  if (interval.gaining_collisions >= kGainingCollisions &&
      static_cast<double>(interval.gaining_collisions) >=
          kGainingShare * static_cast<double>(interval.collisions)) {
    return std::to_string(interval.gaining_collisions) + " of " +
           std::to_string(interval.collisions) + " collisions in the last " +
           format_figure(interval.duration) + " sqrt(d/g) separated at more than " +
           format_figure(kernels::kGainFactor) + " times their impact speed (they gained energy)";
  }
  const double bound = 2.0 * (interval.energy_speed_start + interval.duration) + 1.0;
  if (!(interval.energy_speed_end <= bound)) {
    return "mechanical energy growing faster than gravity can supply: sqrt(2 (KE + U) / M) "
           "went from " +
           format_figure(interval.energy_speed_start) + " to " +
           format_figure(interval.energy_speed_end) + " sqrt(g d) in " +
           format_figure(interval.duration) + " sqrt(d/g), where gravity allows at most " +
           format_figure(interval.energy_speed_start + interval.duration);
  }
  return std::nullopt;
}

}  // namespace chuteflow::dem
