// Joint fits of the rheology laws with Ceres.
//
// fit_points: ONE Ceres problem over every selected law, from data points (bin-level points
//   from the bulk of each run, or bulk averages). Each residual is weighted by its measured
//   error bar; the error in I enters through the effective variance
//   sigma_eff^2 = sigma_y^2 + (df/dI)^2 sigma_I^2 (Orear, Am. J. Phys. 50, 912, 1982), or, the
//   default, as errors in variables: one latent true I per point shared by its four ratios, so
//   that the laws' parameters are correlated as the shared I makes them.
// fit_profiles: the global fit: the laws' parameters are fitted so that the profiles predicted
//   through fit/bulk_model.h (v_x(y), phi, P, |tau_yx|, N1, N2) match the DEM profiles of every
//   run at once. The bulk I of each run is the root of the bulk balance; its derivative with
//   respect to the parameters comes from the implicit function theorem.
// Both report the full covariance of the laws' parameters from ceres::Covariance, scaled by
// chi^2/dof where chi^2's p-value judges the model misspecified, standard errors and
// correlations from it, chi^2/dof, AIC, BIC, and flag the parameters the data do not determine
// (docs/rheology.md, "Covariance" and "Unidentifiable").
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fit/laws.h"
#include "fit/predict.h"
#include "fit/profiles.h"
#include "fit/rheology.h"

namespace chuteflow::fit {

/// One measured point: the bulk (or one bin) of one run. An error <= 0 or a non-finite value
/// leaves that ratio out; i_err may be 0 (no error in I).
struct RheologyPoint {
  double inertial = 0.0;
  double inertial_err = 0.0;
  double mu = 0.0;
  double mu_err = 0.0;
  double phi = 0.0;
  double phi_err = 0.0;
  double n1_over_p = 0.0;
  double n1_err = 0.0;
  double n2_over_p = 0.0;
  double n2_err = 0.0;
  std::string run_id;
  double theta_deg = 0.0;
  double layer_height = 0.0;  // settled height H_min of the run
};

/// How errors in I enter the point-wise fit: not at all; through the effective variance
/// sigma_y^2 + (df/dI)^2 sigma_I^2, which treats the one measured I as independent for each
/// ratio (no residual touches two laws: every cross-law covariance is 0); or, the default, as
/// errors in variables, with one latent true I per point (a nuisance parameter shared by that
/// point's four ratios, tied to the measured I by (I_measured - I) / sigma_I).
enum class InertialErrors { kIgnore, kEffectiveVariance, kLatent };
enum class LossKind { kNone, kHuber, kCauchy };

/// The law fitted for each ratio, by registry name; "none" leaves a ratio out.
struct LawSelection {
  std::string friction = "mk";
  std::string dilatancy = "phi_power";
  std::string first_normal = "n1_linear";
  std::string second_normal = "n2_quadratic";
};

struct FitOptions {
  LawSelection laws;
  InertialErrors inertial_errors = InertialErrors::kLatent;
  LossKind loss = LossKind::kNone;
  double loss_scale = 1.0;  // in units of the error bar (residuals are normalised)
  /// Overrides of a law's default bounds and start values, keyed "law.parameter" ("mk.c2").
  std::map<std::string, Bounds> bounds;
  std::map<std::string, double> initial;
  /// A parameter is unidentifiable when its std error exceeds
  /// unidentifiable_ratio * max(|value|, parameter_scale) (docs/rheology.md).
  double unidentifiable_ratio = 0.5;
  double parameter_scale = 0.1;
  /// Jacobian rank test: eigenvalues of J^T J below this times the largest span the null space.
  double min_reciprocal_condition_number = 1.0e-12;
  int max_iterations = 500;
  /// The model is judged misspecified, and the covariance scaled by chi^2/dof, when the
  /// probability of a chi^2 at least as large as the one found, for a correct model with
  /// correct error bars, is below this (docs/rheology.md, "Covariance").
  double misspecified_below_p = 0.01;
  PredictOptions predict;  // the profile fit's root search

  /// Throws FitInputError naming the field and bound; also rejects unknown law names and a law
  /// of the wrong quantity.
  void validate() const;
};

struct ParameterEstimate {
  std::string name;
  std::optional<double> value;      // null when unidentifiable
  std::optional<double> std_error;  // null when unidentifiable
  /// The solver's value wherever the solution is usable, identifiable or not: a curve's
  /// prediction needs the best fit, not each parameter determined (out_of_sample.h).
  std::optional<double> estimate;
  bool identifiable = false;
  bool at_bound = false;
  std::string note;  // why a parameter is unidentifiable or at a bound
};

struct FittedLaw {
  std::string law;
  std::string quantity;
  std::vector<ParameterEstimate> parameters;
  /// The law's own residuals (point-wise fit only): chi^2, count, AIC, BIC.
  std::optional<double> chi2;
  std::size_t residuals = 0;
  std::optional<double> aic;
  std::optional<double> bic;
};

/// chi^2 and residual count of one group of residuals: a ratio (point-wise) or a profile field.
struct ResidualGroup {
  std::string name;
  double chi2 = 0.0;
  std::size_t residuals = 0;
};

struct FitResult {
  std::string method;  // "points" or "profiles" (method_name of FitMethod)
  std::vector<FittedLaw> laws;
  /// Labels "law.parameter" of the rows and columns of `covariance` and `correlation`.
  std::vector<std::string> correlation_labels;
  /// Row-major covariance of the laws' parameters, marginal over any latent I, already
  /// multiplied by covariance_scale; NaN in the rows and columns of unidentifiable parameters.
  std::vector<double> covariance;
  /// Null where either parameter is unidentifiable.
  std::vector<std::vector<std::optional<double>>> correlation;
  std::vector<ResidualGroup> groups;
  double chi2 = 0.0;  // sum of squared normalised residuals, without the robust loss
  double chi2_per_dof = 0.0;
  /// P(chi^2_dof >= chi2): NaN without degrees of freedom.
  double chi2_p_value = 0.0;
  /// chi2_per_dof where chi2_p_value < options.misspecified_below_p, else 1: the factor the
  /// covariance and (squared) the standard errors carry.
  double covariance_scale = 1.0;
  double aic = 0.0;        // chi2 + 2k
  double bic = 0.0;        // chi2 + k ln(n)
  std::size_t points = 0;  // data points (point-wise) or profile samples (profile)
  std::size_t residuals = 0;
  std::size_t parameters = 0;  // law parameters, plus the latent I of an errors-in-variables fit
  std::vector<std::string> runs;
  CalibratedRange calibrated;
  FitOptions options;
  bool solution_usable = false;  // ceres::Solver::Summary::IsSolutionUsable()
  bool covariance_computed = false;
  std::string termination;
  std::string ceres_report;  // Summary::FullReport()

  /// The estimate of "law.parameter"; nullptr if there is none.
  const ParameterEstimate* parameter(const std::string& label) const;
  /// The covariance between "law.parameter" labels a and b; NaN if either is absent or
  /// unidentifiable.
  double covariance_of(const std::string& a, const std::string& b) const;
  /// Whether the covariance was scaled by chi^2/dof (the model judged misspecified).
  bool misspecified() const { return covariance_scale != 1.0; }
};

/// One steady run as both methods take it: its bulk averages and its profiles.
struct RunData {
  RheologyPoint bulk;
  RunProfile profile;
};

/// kPoints fits the runs' bulk points; kProfiles is the global fit of their profiles.
enum class FitMethod { kPoints, kProfiles };
/// "points", "profiles".
std::string_view method_name(FitMethod method);
/// Throws FitInputError naming `field` unless `name` is "points" or "profiles".
FitMethod method_from_name(const std::string& name, const std::string& field);

/// Throws FitInputError on invalid options or points, or when no residual remains.
FitResult fit_points(std::span<const RheologyPoint> points, const FitOptions& options);

/// Needs friction and dilatancy laws; throws FitInputError on invalid options or profiles.
FitResult fit_profiles(std::span<const RunProfile> runs, const FitOptions& options);

/// The fit of the runs by `method`. kProfiles starts from the points fit: its identifiable
/// values are the start values of the parameters the options do not start themselves.
FitResult fit_runs(std::span<const RunData> runs, FitMethod method, const FitOptions& options);

/// The laws of a fit, for predict. Throws UnidentifiableError naming the first unidentifiable
/// parameter, FitInputError when the fit lacks a friction or dilatancy law.
Rheology rheology_from_fit(const FitResult& fit);

/// The laws at the fit's best-fit point, every parameter at its estimate, identifiable or not:
/// what a curve fitted to some runs predicts for another (out_of_sample.h). Throws
/// UnidentifiableError when the fit has no usable solution.
Rheology best_fit_rheology(const FitResult& fit);

/// Two fits side by side (the point-wise and the profile fit, say): per parameter of `a` the
/// value and std error in each (null where unidentifiable or absent) and their difference in
/// combined std errors; chi^2/dof, AIC, BIC of each. Keys are the fits' method names.
nlohmann::json compare_fits(const FitResult& a, const FitResult& b);

/// Reads fit options through the config reader: unknown keys, wrong types and bad bounds are
/// refused with the field's path under `path` ("fits[0].options.loss"); then validates.
FitOptions read_fit_options(const nlohmann::json& json, const std::string& path);
void to_json(nlohmann::json& j, const FitOptions& o);
/// read_fit_options at the path "fit.options".
void from_json(const nlohmann::json& j, FitOptions& o);
void to_json(nlohmann::json& j, const FitResult& r);
void from_json(const nlohmann::json& j, FitResult& r);

}  // namespace chuteflow::fit
