// Out-of-sample judgement of a fit method: leave one run (one angle) out, fit the others, and
// predict the run left out, its profiles over the bulk window and its bulk values. What a
// method's laws are for is predicting runs they were not fitted to; this measures exactly that,
// with the same yardstick for both methods (docs/rheology.md, "Out of sample").
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "fit/fit.h"

namespace chuteflow::fit {

/// One run predicted by the laws fitted to all the others.
struct HeldOutRun {
  std::string run_id;
  double theta_deg = 0.0;
  /// "predicted"; or why not: the fit's error, an unidentifiable parameter, or the predicted
  /// flow's status ("no steady flow: ...").
  std::string outcome;
  /// sum ((predicted - measured) / error)^2 over the run's usable bulk-window profile samples
  /// (every field of kProfileFields that the laws describe), and their count.
  double profile_chi2 = 0.0;
  std::size_t profile_samples = 0;
  /// (predicted - measured) / measured error of the bulk values "I", "phi", "mu",
  /// "n1_over_p", "n2_over_p" (those measured with an error and described by a law).
  std::map<std::string, double> bulk_pulls;
  /// Parameters of the fit of the other runs that are unidentifiable, taken at their best fit.
  std::size_t unidentifiable_parameters = 0;

  bool predicted() const { return outcome == "predicted"; }
};

struct OutOfSample {
  std::string method;  // method_name
  std::vector<HeldOutRun> runs;
  /// Over the predicted runs: total profile chi^2 per sample, RMS of every bulk pull; NaN when
  /// no run was predicted.
  double chi2_per_sample = 0.0;
  double rms_bulk_pull = 0.0;
  std::size_t predicted_runs = 0;
};

/// Each run is predicted from the best fit of the others (best_fit_rheology), so that a method
/// is judged by its curves even where few runs leave single parameters unidentifiable.
/// Needs at least two runs; throws FitInputError otherwise or on invalid options.
OutOfSample leave_one_out(std::span<const RunData> runs, FitMethod method,
                          const FitOptions& options);

/// The method whose laws predict better: the one that predicted more of the left-out runs; of
/// two that predicted as many, the lower profile chi^2 per sample over the runs both predicted;
/// "" for a tie or when neither predicted a run.
std::string better_predictor(const OutOfSample& a, const OutOfSample& b);

/// {method, chi2_per_sample, rms_bulk_pull, predicted_runs, runs: [{run_id, theta_deg, outcome,
/// profile_chi2, profile_samples, bulk_pulls}]}, NaN as null.
void to_json(nlohmann::json& j, const OutOfSample& o);

}  // namespace chuteflow::fit
