#include "fit/out_of_sample.h"

#include <algorithm>

#include <cmath>
#include <exception>
#include <limits>
#include <optional>

#include "fit/errors.h"
#include "fit/fit_problem.h"

namespace chuteflow::fit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

/// Whether the laws of `options` say anything about a profile field.
bool described(ProfileField field, const LawSelection& laws) {
  if (field == ProfileField::kN1) return laws.first_normal != detail::kNone;
  if (field == ProfileField::kN2) return laws.second_normal != detail::kNone;
  return true;
}

void add_profile_chi2(const RunProfile& run, const BulkPrediction& prediction,
                      const LawSelection& laws, HeldOutRun& out) {
  const ProfilePrediction predicted = predict_profiles(prediction, run.y);
  for (const auto field : kProfileFields) {
    if (!described(field, laws)) continue;
    const auto& series = run.series(field);
    for (std::size_t i = 0; i < series.value.size(); ++i) {
      if (run.y[i] < run.bulk_y_min || run.y[i] > run.bulk_y_max) continue;
      if (!detail::usable_sample(series.value[i], series.error[i])) continue;
      const double r = (predicted.field(field)[i] - series.value[i]) / series.error[i];
      out.profile_chi2 += r * r;
      ++out.profile_samples;
    }
  }
}

void add_bulk_pulls(const RheologyPoint& measured, const BulkState<double>& state,
                    const LawSelection& laws, HeldOutRun& out) {
  const auto pull = [&](const char* name, double predicted, double value, double error) {
    if (detail::usable_sample(value, error)) out.bulk_pulls[name] = (predicted - value) / error;
  };
  pull("I", state.inertial, measured.inertial, measured.inertial_err);
  pull("phi", state.phi, measured.phi, measured.phi_err);
  pull("mu", state.mu, measured.mu, measured.mu_err);
  if (laws.first_normal != detail::kNone) {
    pull("n1_over_p", state.f1, measured.n1_over_p, measured.n1_err);
  }
  if (laws.second_normal != detail::kNone) {
    pull("n2_over_p", state.f2, measured.n2_over_p, measured.n2_err);
  }
}

HeldOutRun predict_held_out(std::span<const RunData> runs, std::size_t held_out,
                            FitMethod method, const FitOptions& options) {
  const RunData& run = runs[held_out];
  HeldOutRun out{run.profile.run_id, run.profile.theta_deg, "predicted", 0.0, 0, {}, 0};
  std::vector<RunData> rest;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (k != held_out) rest.push_back(runs[k]);
  }
  std::optional<Rheology> laws;
  try {
    // The best fit, unidentifiable parameters included: a few runs may leave single parameters
    // undetermined while the curve through them is determined, and the curve is what predicts.
    const FitResult fit = fit_runs(rest, method, options);
    laws = best_fit_rheology(fit);
    for (const FittedLaw& law : fit.laws) {
      out.unidentifiable_parameters += static_cast<std::size_t>(
          std::count_if(law.parameters.begin(), law.parameters.end(),
                        [](const ParameterEstimate& e) { return !e.identifiable; }));
    }
  } catch (const std::exception& error) {
    // An unidentifiable law or a fit that cannot run is this run's outcome, not a failure of
    // the judgement as a whole.
    out.outcome = error.what();
    return out;
  }
  const BulkPrediction prediction = predict_bulk(
      *laws, Scene{run.profile.theta_deg, run.profile.h_min, run.profile.v_slip}, options.predict);
  if (!prediction.state) {
    out.outcome = std::string(status_text(prediction.solution.status));
    return out;
  }
  add_profile_chi2(run.profile, prediction, options.laws, out);
  add_bulk_pulls(run.bulk, *prediction.state, options.laws, out);
  return out;
}

}  // namespace

OutOfSample leave_one_out(std::span<const RunData> runs, FitMethod method,
                          const FitOptions& options) {
  options.validate();
  if (runs.size() < 2) {
    throw FitInputError("leave_one_out: " + std::to_string(runs.size()) +
                        " run(s): needs at least 2, one to leave out and one to fit");
  }
  OutOfSample result{std::string(method_name(method)), {}, kNaN, kNaN, 0};
  double chi2 = 0.0;
  std::size_t samples = 0;
  double squared_pulls = 0.0;
  std::size_t pulls = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    HeldOutRun run = predict_held_out(runs, k, method, options);
    if (run.predicted()) {
      ++result.predicted_runs;
      chi2 += run.profile_chi2;
      samples += run.profile_samples;
      for (const auto& [name, pull] : run.bulk_pulls) {
        squared_pulls += pull * pull;
        ++pulls;
      }
    }
    result.runs.push_back(std::move(run));
  }
  if (samples > 0) result.chi2_per_sample = chi2 / static_cast<double>(samples);
  if (pulls > 0) result.rms_bulk_pull = std::sqrt(squared_pulls / static_cast<double>(pulls));
  return result;
}

std::string better_predictor(const OutOfSample& a, const OutOfSample& b) {
  // A run a method cannot predict at all is a worse miss than any chi^2: count first.
  if (a.predicted_runs != b.predicted_runs) {
    return a.predicted_runs > b.predicted_runs ? a.method : b.method;
  }
  double chi2_a = 0.0;
  double chi2_b = 0.0;
  std::size_t samples_a = 0;
  std::size_t samples_b = 0;
  for (const auto& ra : a.runs) {
    for (const auto& rb : b.runs) {
      if (ra.run_id != rb.run_id || !ra.predicted() || !rb.predicted()) continue;
      chi2_a += ra.profile_chi2;
      chi2_b += rb.profile_chi2;
      samples_a += ra.profile_samples;
      samples_b += rb.profile_samples;
    }
  }
  if (samples_a > 0 && samples_b > 0) {
    const double per_a = chi2_a / static_cast<double>(samples_a);
    const double per_b = chi2_b / static_cast<double>(samples_b);
    if (per_a != per_b) return per_a < per_b ? a.method : b.method;
  }
  return "";
}

void to_json(nlohmann::json& j, const OutOfSample& o) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : o.runs) {
    nlohmann::json pulls = nlohmann::json::object();
    for (const auto& [name, pull] : r.bulk_pulls) pulls[name] = number_or_null(pull);
    runs.push_back({{"run_id", r.run_id},
                    {"theta_deg", r.theta_deg},
                    {"outcome", r.outcome},
                    {"profile_chi2", number_or_null(r.profile_chi2)},
                    {"profile_samples", r.profile_samples},
                    {"bulk_pulls", pulls},
                    {"unidentifiable_parameters", r.unidentifiable_parameters}});
  }
  j = {{"method", o.method},
       {"chi2_per_sample", number_or_null(o.chi2_per_sample)},
       {"rms_bulk_pull", number_or_null(o.rms_bulk_pull)},
       {"predicted_runs", o.predicted_runs},
       {"runs", runs}};
}

}  // namespace chuteflow::fit
