// The engine's verdicts: what makes a run `unstable` (a numerical failure), as against the
// accuracy figures of a hard scene (large overlaps, fast impacts: State::contact_statistics).
// docs/stability.md derives each bound.
//
// After every step (StabilityCheck::failed, from the step's tally):
//   - a non-finite velocity;
//   - a time step above velocity Verlet's stability bound for the fastest impact of the step:
//       dt > f(e_n) t_c,min(v),   t_c,min(v) = (1 - p) t_c(1) v^{-1/5},
//     t_c(1) the Hertz contact time of two mean spheres at sqrt(g d) (dem/time_step.h), 1 - p
//     the smallest diameter (t_c scales as d); f(e_n) = 0.496 (sqrt(1 + z^2) - z), where 0.496
//     = 2 / (omega_max t_c) is the undamped bound 2 / omega at the Hertz stiffness of the
//     deepest overlap (omega_max t_c = 4.03 for any speed) and sqrt(1 + z^2) - z the central
//     difference's reduction for damping ratio z = -ln e / sqrt(pi^2 + ln^2 e);
//   - the optional hard stops of InstabilityLimits (an overlap, one particle's kinetic energy).
// After every advance() (StabilityCheck::interval_cause, over that interval):
//   - collisions that gain energy: at least kGainingCollisions of them, and at least
//     kGainingShare of the interval's collisions (a collision is a first touch at >= 1 sqrt(g d);
//     it gains when it separates at more than 2x its impact speed). A neighbour's push can make
//     one such rebound physically; a failing integration makes them the rule;
//   - mechanical energy growing faster than gravity can supply: with w = sqrt(2 (KE + U) / M)
//     (U the Hertz elastic energy of the contacts, M the total mass), gravity's power
//     sum m g.v <= g sqrt(2 M KE) gives dw/dt <= g, and the contacts only dissipate; the run
//     fails when w_end > 2 (w_start + g dt_interval) + 1.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "dem/force_kernel.h"
#include "dem/scene.h"

namespace chuteflow::dem {

/// Collisions that gain energy in one interval: this many, and this share of its collisions.
inline constexpr std::int64_t kGainingCollisions = 10;
inline constexpr double kGainingShare = 0.1;

/// What an advance() did, for the interval checks.
struct IntervalFigures {
  double duration = 0.0;            // simulated time
  double energy_speed_start = 0.0;  // w = sqrt(2 (KE + U) / M) at its start, sqrt(g d)
  double energy_speed_end = 0.0;
  std::int64_t collisions = 0;
  std::int64_t gaining_collisions = 0;
};

class StabilityCheck {
 public:
  StabilityCheck(const SceneConfig& scene, double dt, const InstabilityLimits& limits);

  /// Whether the step's tally shows a numerical failure or trips a hard stop.
  bool failed(const kernels::StepTally& step) const;
  /// The cause of a failed step, for the message.
  std::string cause(const kernels::StepTally& step) const;
  /// The cause of a failed interval, or none.
  std::optional<std::string> interval_cause(const IntervalFigures& interval) const;

  /// The largest time step velocity Verlet keeps stable at this normal impact speed.
  double stable_dt(double impact_speed) const;
  /// The impact speed at which dt reaches that bound.
  double impact_speed_limit() const { return impact_speed_limit_; }
  /// Whether a failure is the time step's (a remedy naming dt) rather than a stop asked for.
  bool numerical(const kernels::StepTally& step) const;

 private:
  double dt_;
  InstabilityLimits limits_;
  double bound_factor_;         // f(e_n)
  double bound_at_unit_speed_;  // f(e_n) t_c,min(1)
  double impact_speed_limit_;
};

/// A figure for a message: four significant digits.
std::string format_figure(double value);

/// Damping ratio of a linear spring-dashpot with restitution e: -ln e / sqrt(pi^2 + ln^2 e).
double damping_ratio(double restitution);

}  // namespace chuteflow::dem
