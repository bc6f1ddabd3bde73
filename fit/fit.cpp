#include "fit/fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "fit/errors.h"
#include "fit/fit_problem.h"

namespace chuteflow::fit {
namespace {

using detail::kNone;
using detail::LawBlock;

/// (y - f(I)) / sigma_eff. With a fixed I, sigma_eff^2 = sigma_y^2 + (df/dI sigma_I)^2 (effective
/// variance; sigma_I = 0 ignores the error in I). With `latent`, I is the point's latent true I,
/// the second parameter block, and sigma_eff = sigma_y.
struct PointResidual {
  Law law;
  double inertial = 0.0;
  double inertial_err = 0.0;
  double value = 0.0;
  double error = 1.0;
  bool latent = false;

  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    using std::sqrt;
    const T i = latent ? parameters[1][0] : T(inertial);
    T variance(error * error);
    if (!latent && inertial_err > 0.0) {
      const T s = law_slope(law, i, parameters[0]);
      variance += s * s * T(inertial_err * inertial_err);
    }
    residual[0] = (T(value) - evaluate_law(law, i, parameters[0])) / sqrt(variance);
    return true;
  }
};

/// (I_measured - I_true) / sigma_I for a point's latent true I.
struct InertialResidual {
  double measured = 0.0;
  double error = 1.0;

  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    residual[0] = (T(measured) - parameters[0][0]) / T(error);
    return true;
  }
};

/// The measured value and error of a point for a quantity.
std::pair<double, double> measured(const RheologyPoint& p, Quantity q) {
  switch (q) {
    case Quantity::kFriction:
      return {p.mu, p.mu_err};
    case Quantity::kSolidsFraction:
      return {p.phi, p.phi_err};
    case Quantity::kFirstNormalStress:
      return {p.n1_over_p, p.n1_err};
    case Quantity::kSecondNormalStress:
      return {p.n2_over_p, p.n2_err};
  }
  return {0.0, 0.0};
}
}  // namespace

void FitOptions::validate() const {
  for (const auto& slot : detail::kSlots) {
    const std::string& name = laws.*slot.name;
    if (name == kNone) continue;
    const Law law = law_from_name(name);
    if (quantity_of(law) != slot.quantity) {
      throw FitInputError(std::string(slot.field) + " = '" + name + "': must be a law of " +
                          std::string(quantity_name(slot.quantity)));
    }
  }
  if (!(loss_scale > 0.0)) {
    throw FitInputError("fit.loss_scale = " + std::to_string(loss_scale) + ": must be > 0");
  }
  if (!(unidentifiable_ratio > 0.0)) {
    throw FitInputError("fit.unidentifiable_ratio = " + std::to_string(unidentifiable_ratio) +
                        ": must be > 0");
  }
  if (!(parameter_scale > 0.0)) {
    throw FitInputError("fit.parameter_scale = " + std::to_string(parameter_scale) +
                        ": must be > 0");
  }
  if (!(min_reciprocal_condition_number > 0.0 && min_reciprocal_condition_number < 1.0)) {
    throw FitInputError("fit.min_reciprocal_condition_number: must satisfy 0 < r < 1");
  }
  if (max_iterations < 1) throw FitInputError("fit.max_iterations: must be >= 1");
  if (!(misspecified_below_p > 0.0 && misspecified_below_p < 1.0)) {
    throw FitInputError("fit.misspecified_below_p = " + std::to_string(misspecified_below_p) +
                        ": must satisfy 0 < p < 1");
  }
  for (const auto& [label, b] : bounds) {
    if (!(b.lower < b.upper)) throw FitInputError("fit.bounds." + label + ": need lower < upper");
  }
  predict.validate();
}

const ParameterEstimate* FitResult::parameter(const std::string& label) const {
  for (const auto& law : laws) {
    for (const auto& p : law.parameters) {
      if (law.law + "." + p.name == label) return &p;
    }
  }
  return nullptr;
}
double FitResult::covariance_of(const std::string& a, const std::string& b) const {
  const auto index = [&](const std::string& label) {
    return static_cast<std::size_t>(
        std::find(correlation_labels.begin(), correlation_labels.end(), label) -
        correlation_labels.begin());
  };
  const std::size_t n = correlation_labels.size();
  const std::size_t i = index(a);
  const std::size_t j = index(b);
  if (i >= n || j >= n || covariance.size() != n * n) return std::nan("");
  return covariance[i * n + j];
}

FitResult fit_points(std::span<const RheologyPoint> points, const FitOptions& options) {
  options.validate();
  std::vector<LawBlock> blocks = detail::selected_blocks(options);
  if (blocks.empty()) throw FitInputError("fit.laws: every law is 'none': nothing to fit");
  ceres::Problem problem;
  detail::add_blocks(problem, blocks);
  ceres::LossFunction* loss = detail::make_loss(options);

  std::vector<std::pair<std::string, std::vector<ceres::ResidualBlockId>>> groups;
  std::set<std::string> runs;
  std::set<double> heights;
  CalibratedRange range{std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity(),
                        std::nullopt,
                        std::nullopt};
  std::size_t used_points = 0;
  std::vector<bool> used(points.size(), false);
  // Latent true I of each point (errors in variables); sized once, so the addresses stay put.
  std::vector<double> latent;
  for (const auto& p : points) latent.push_back(p.inertial);
  const auto is_latent = [&](const RheologyPoint& p) {
    return options.inertial_errors == InertialErrors::kLatent && p.inertial_err > 0.0;
  };
  for (auto& block : blocks) {
    const Quantity q = quantity_of(block.law);
    auto& group =
        groups.emplace_back(std::string(quantity_name(q)), std::vector<ceres::ResidualBlockId>{});
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto& p = points[k];
      if (!(p.inertial > 0.0) || !std::isfinite(p.inertial)) {
        throw FitInputError("points[" + std::to_string(k) +
                            "].inertial = " + std::to_string(p.inertial) + ": must be > 0");
      }
      const auto [value, error] = measured(p, q);
      if (!detail::usable_sample(value, error)) continue;
      auto* functor = new PointResidual{
          block.law,
          p.inertial,
          options.inertial_errors == InertialErrors::kEffectiveVariance ? p.inertial_err : 0.0,
          value,
          error,
          is_latent(p)};
      auto* cost = new ceres::DynamicAutoDiffCostFunction<PointResidual, 4>(functor);
      cost->AddParameterBlock(static_cast<int>(block.values.size()));
      std::vector<double*> parameters{block.values.data()};
      if (functor->latent) {
        cost->AddParameterBlock(1);
        parameters.push_back(&latent[k]);
      }
      cost->SetNumResiduals(1);
      group.second.push_back(problem.AddResidualBlock(cost, loss, parameters));
      used[k] = true;
    }
  }
  std::size_t latent_parameters = 0;
  std::vector<ceres::ResidualBlockId> inertial_group;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!used[k]) continue;
    const auto& p = points[k];
    ++used_points;
    if (is_latent(p)) {
      problem.SetParameterLowerBound(&latent[k], 0, kInertialFloor);
      auto* cost = new ceres::DynamicAutoDiffCostFunction<InertialResidual, 4>(
          new InertialResidual{p.inertial, p.inertial_err});
      cost->AddParameterBlock(1);
      cost->SetNumResiduals(1);
      inertial_group.push_back(problem.AddResidualBlock(cost, loss, &latent[k]));
      ++latent_parameters;
    }
    runs.insert(p.run_id);
    range.inertial_min = std::min(range.inertial_min, p.inertial);
    range.inertial_max = std::max(range.inertial_max, p.inertial);
    range.theta_min_deg = std::min(range.theta_min_deg, p.theta_deg);
    range.theta_max_deg = std::max(range.theta_max_deg, p.theta_deg);
    if (p.layer_height > 0.0) heights.insert(p.layer_height);
  }
  if (!inertial_group.empty()) groups.emplace_back("I", std::move(inertial_group));
  std::size_t residuals = 0;
  for (const auto& g : groups) residuals += g.second.size();
  detail::check_residuals(residuals);
  if (!heights.empty()) {
    range.layer_height_min = *heights.begin();
    range.layer_height_max = *heights.rbegin();
  }

  ceres::Solver::Summary summary;
  ceres::Solve(detail::solver_options(options), &problem, &summary);
  FitResult result = detail::assemble(problem, blocks, groups, summary, options, latent_parameters);
  result.method = "points";
  result.points = used_points;
  result.runs.assign(runs.begin(), runs.end());
  result.calibrated = range;
  for (std::size_t b = 0; b < result.laws.size(); ++b) {
    auto& law = result.laws[b];
    const auto& g = result.groups[b];
    const double k = static_cast<double>(law.parameters.size());
    law.chi2 = g.chi2;
    law.residuals = g.residuals;
    law.aic = g.chi2 + 2.0 * k;
    law.bic = g.chi2 + k * std::log(static_cast<double>(g.residuals));
  }
  return result;
}
std::string_view method_name(FitMethod method) {
  return method == FitMethod::kPoints ? "points" : "profiles";
}

FitMethod method_from_name(const std::string& name, const std::string& field) {
  if (name == "points") return FitMethod::kPoints;
  if (name == "profiles") return FitMethod::kProfiles;
  throw FitInputError(field + " = '" + name + "': must be one of {points, profiles}");
}

FitResult fit_runs(std::span<const RunData> runs, FitMethod method, const FitOptions& options) {
  std::vector<RheologyPoint> points;
  for (const auto& run : runs) points.push_back(run.bulk);
  FitResult start = fit_points(points, options);
  if (method == FitMethod::kPoints) return start;
  FitOptions profile_options = options;
  for (const auto& law : start.laws) {
    for (const auto& p : law.parameters) {
      if (p.identifiable) profile_options.initial.try_emplace(law.law + "." + p.name, *p.value);
    }
  }
  std::vector<RunProfile> profiles;
  for (const auto& run : runs) profiles.push_back(run.profile);
  return fit_profiles(profiles, profile_options);
}

nlohmann::json compare_fits(const FitResult& a, const FitResult& b) {
  nlohmann::json rows = nlohmann::json::array();
  const auto cell = [](const ParameterEstimate* e) {
    if (!e || !e->identifiable) return nlohmann::json(nullptr);
    return nlohmann::json({{"value", *e->value}, {"std_error", *e->std_error}});
  };
  for (const auto& label : a.correlation_labels) {
    const auto* ea = a.parameter(label);
    const auto* eb = b.parameter(label);
    nlohmann::json row = {{"parameter", label}, {a.method, cell(ea)}, {b.method, cell(eb)}};
    if (ea && eb && ea->identifiable && eb->identifiable) {
      row["difference_in_sigma"] =
          (*ea->value - *eb->value) / std::hypot(*ea->std_error, *eb->std_error);
    }
    rows.push_back(row);
  }
  const auto summary = [](const FitResult& r) {
    return nlohmann::json({{"chi2_per_dof", r.chi2_per_dof},
                           {"aic", r.aic},
                           {"bic", r.bic},
                           {"residuals", r.residuals},
                           {"runs", r.runs.size()}});
  };
  return {{"parameters", rows}, {"fits", {{a.method, summary(a)}, {b.method, summary(b)}}}};
}

namespace {

/// The fit's laws, each parameter's value taken by `value_of(law, parameter)`.
template <typename ValueOf>
Rheology rheology_of(const FitResult& fit, ValueOf value_of) {
  Rheology r;
  bool has_friction = false;
  bool has_dilatancy = false;
  for (const auto& law : fit.laws) {
    LawParameters p{law_from_name(law.law), {}};
    for (const auto& e : law.parameters) p.values.push_back(value_of(law, e));
    switch (quantity_of(p.law)) {
      case Quantity::kFriction:
        r.friction = std::move(p);
        has_friction = true;
        break;
      case Quantity::kSolidsFraction:
        r.dilatancy = std::move(p);
        has_dilatancy = true;
        break;
      case Quantity::kFirstNormalStress:
        r.first_normal = std::move(p);
        break;
      case Quantity::kSecondNormalStress:
        r.second_normal = std::move(p);
        break;
    }
  }
  if (!has_friction || !has_dilatancy) {
    throw FitInputError("rheology_from_fit: the fit has no friction or no dilatancy law");
  }
  r.source = "fit:" + fit.method + " over " + std::to_string(fit.runs.size()) + " runs";
  r.calibrated = fit.calibrated;
  r.validate();
  return r;
}

}  // namespace

Rheology rheology_from_fit(const FitResult& fit) {
  return rheology_of(fit, [](const FittedLaw& law, const ParameterEstimate& e) {
    if (!e.identifiable || !e.value) {
      throw UnidentifiableError("fit parameter " + law.law + "." + e.name + " is " +
                                (e.note.empty() ? std::string("unidentifiable") : e.note) +
                                ": the fit cannot predict");
    }
    return *e.value;
  });
}

Rheology best_fit_rheology(const FitResult& fit) {
  return rheology_of(fit, [&fit](const FittedLaw& law, const ParameterEstimate& e) {
    if (!fit.solution_usable || !e.estimate) {
      throw UnidentifiableError("fit parameter " + law.law + "." + e.name +
                                " has no best-fit value (" + fit.termination +
                                "): the fit cannot predict");
    }
    return *e.estimate;
  });
}
}  // namespace chuteflow::fit
