// Steady state from the kinetic-energy series KE(t).
//
// Rule (docs/sampling.md, "Steady state"):
//  1. arrested   when the mean KE of the last third of the run is below
//                arrest_fraction x the run's largest smoothed KE, or below arrest_floor;
//  2. the last third ("tail") is tested for a trend two ways, each with an error bar that counts
//     the autocorrelation of the series: a straight-line fit over the tail (relative change
//     slope x tail length / tail mean, slope error scaled by sqrt(tau) of the residuals), and the
//     difference between the tail mean and the mean of the third before it (block errors);
//     a trend is a relative change beyond `relative_tolerance` that is also beyond
//     `significance` standard errors;
//  3. accelerating for a rising trend (rate of growth stored), decelerating for a falling one
//     that has not arrested, steady otherwise;
//  4. for a steady run, KE_s = tail mean; KE is smoothed by a centred moving average over
//     ceil(kBlockFactor tau) samples; T95 = first time the smoothed KE is within 5 % of KE_s;
//     the onset is the first time after which the smoothed KE stays within
//     max(relative_tolerance KE_s, significance x std of the smoothed tail) of KE_s.
#pragma once

#include "pipeline/sample/statistics.h"
#include "pipeline/sample/time_series.h"

#include <string>
#include <string_view>

namespace chuteflow::pipeline::sample {

enum class FlowVerdict { steady, accelerating, decelerating, arrested };

std::string_view to_string(FlowVerdict verdict);
/// Throws DataError for an unknown name.
FlowVerdict flow_verdict_from_string(std::string_view name);

struct SteadyStateRule {
  double tail_fraction = 1.0 / 3.0;
  double relative_tolerance = 0.05;
  double significance = 3.0;
  double arrest_fraction = 1.0e-3;
  double arrest_floor = 1.0e-8;  ///< KE per particle in m g d
  /// Throws pipeline::InputError naming the field and the bound.
  void validate() const;
};

struct SteadyState {
  FlowVerdict verdict = FlowVerdict::steady;
  double onset_time = kNaN;        ///< start of the steady window (steady runs only)
  double t95 = kNaN;               ///< time to reach 95 % of the steady KE (steady runs only)
  Estimate steady_kinetic_energy;  ///< tail mean with its block error
  /// Slope of KE over the tail (m g d per particle per t0) and the same relative to the tail
  /// mean (per t0); for an accelerating run this is its rate of growth.
  Estimate growth_rate;
  Estimate relative_growth_rate;
  /// (mean KE of the tail - mean KE of the window before it) / mean KE of the tail: the other
  /// test of a trend; a run can be still rising by it while the tail's own slope is flat.
  Estimate rise_over_previous_window;
  double tail_start_time = kNaN;
  double end_time = kNaN;
};

SteadyState detect_steady_state(const TimeSeries& series, const SteadyStateRule& rule = {});

}  // namespace chuteflow::pipeline::sample
