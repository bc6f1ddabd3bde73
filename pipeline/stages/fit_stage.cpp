// fit: the joint fit of mu(I), phi(I), N1/P and N2/P over the selected steady runs, by one of two
// methods: "points" fits the runs' bulk averages, "profiles" (the global fit) every law at once
// to the runs' profiles through the momentum balance, started from the points fit. "auto" is
// profiles from kProfilesFromRuns steady runs on, points below (docs/rheology.md, "Which
// method"). Every fit is also judged out of sample, leaving each run out, by both methods.
// Reads only the catalog: no simulation runs. The full fit (fit/ JSON form, Ceres report
// included) is the artifact "fit_result", the judgement "out_of_sample"; the catalog's fit rows
// hold laws, parameters, the full covariance and statistics.
#include "pipeline/errors.h"
#include "pipeline/sample/sample_result.h"
#include "pipeline/stage_flags.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stages.h"

#include "fit/fit.h"
#include "fit/out_of_sample.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>

namespace chuteflow::pipeline {

namespace {

/// From this many steady runs on, "auto" takes the profile fit.
constexpr std::size_t kProfilesFromRuns = 3;

db::FitResult to_catalog(const fit::FitResult& result, const std::vector<db::ExecutionId>& runs,
                         const nlohmann::json& options) {
  db::FitResult stored;
  stored.method = result.method;
  for (const fit::FittedLaw& law : result.laws) {
    db::FitLaw row;
    row.law = law.quantity;
    row.model = law.law;
    for (const fit::ParameterEstimate& p : law.parameters) {
      row.parameters.push_back({p.name, p.value.value_or(std::nan("")),
                                p.std_error.value_or(std::nan("")), p.identifiable});
    }
    // A profile fit's residuals are profile samples, not one law's: it has no per-law chi^2.
    row.residuals.chi2 = law.chi2.value_or(std::nan(""));
    row.residuals.points = static_cast<std::int64_t>(law.residuals);
    row.residuals.dof =
        static_cast<std::int64_t>(law.residuals) - static_cast<std::int64_t>(law.parameters.size());
    row.residuals.chi2_per_dof = row.residuals.dof > 0
                                     ? row.residuals.chi2 / static_cast<double>(row.residuals.dof)
                                     : std::nan("");
    row.residuals.aic = law.aic.value_or(std::nan(""));
    row.residuals.bic = law.bic.value_or(std::nan(""));
    stored.laws.push_back(std::move(row));
  }
  stored.covariance = result.covariance;  // scaled by chi^2/dof where judged misspecified
  stored.total = {
      result.chi2,
      static_cast<std::int64_t>(result.points),
      static_cast<std::int64_t>(result.residuals) - static_cast<std::int64_t>(result.parameters),
      result.chi2_per_dof,
      result.aic,
      result.bic};
  stored.runs = runs;
  stored.options = options;
  stored.solver_report = result.ceres_report;
  return stored;
}

fit::RheologyPoint bulk_point(const db::BulkResult& bulk, db::ExecutionId id) {
  fit::RheologyPoint point;
  point.inertial = bulk.inertial_number.value;
  point.inertial_err = bulk.inertial_number.err;
  point.mu = bulk.mu.value;
  point.mu_err = bulk.mu.err;
  point.phi = bulk.phi.value;
  point.phi_err = bulk.phi.err;
  point.n1_over_p = bulk.n1_over_p.value;
  point.n1_err = bulk.n1_over_p.err;
  point.n2_over_p = bulk.n2_over_p.value;
  point.n2_err = bulk.n2_over_p.err;
  point.run_id = std::to_string(id.value);
  point.theta_deg = bulk.theta_deg.value;
  point.layer_height = bulk.layer_height.value;
  return point;
}

/// The run's steady profiles and bulk window from its sample result, as the profile fit takes
/// them: the settled height H_min and the measured slip velocity are taken as given.
fit::RunProfile run_profile(const InputExecution& input, const fit::RheologyPoint& point) {
  const std::vector<std::byte> bytes = read_input_artifact(input.found, "sample_result");
  const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const sample::SampleResult result = nlohmann::json::parse(text).get<sample::SampleResult>();
  const sample::ProfileColumns& values = result.profiles;
  const sample::ProfileColumns& errors = result.profile_errors;
  fit::RunProfile run;
  run.run_id = point.run_id;
  run.theta_deg = point.theta_deg;
  run.h_min = point.layer_height;
  run.v_slip = result.slip_velocity.value;
  run.bulk_y_min = result.bulk.y_lo;
  run.bulk_y_max = result.bulk.y_hi;
  run.y = values.y;
  const auto series = [](const std::vector<double>& value, const std::vector<double>& error) {
    return fit::ProfileSeries{
        value, error.size() == value.size() ? error : std::vector<double>(value.size(), 0.0)};
  };
  run.velocity = series(values.vx, errors.vx);
  run.solids_fraction = series(values.phi, errors.phi);
  run.pressure = series(values.pressure, errors.pressure);
  std::vector<double> shear(values.tau_yx.size());
  for (std::size_t i = 0; i < shear.size(); ++i) shear[i] = std::abs(values.tau_yx[i]);
  run.shear_stress = series(shear, errors.tau_yx);
  run.n1 = series(values.n1, errors.n1);
  run.n2 = series(values.n2, errors.n2);
  run.inertial = series(values.inertial_number, errors.inertial_number);
  if (!std::isfinite(run.v_slip)) run.v_slip = 0.0;
  return run;
}

fit::FitMethod chosen_method(const std::string& method, std::size_t steady_runs) {
  if (method == "auto") {
    return steady_runs >= kProfilesFromRuns ? fit::FitMethod::kProfiles : fit::FitMethod::kPoints;
  }
  return fit::method_from_name(method, "fit.method");
}

void add_out_of_sample(const fit::OutOfSample& o, db::StageOutputs& outputs) {
  const std::string prefix = "out_of_sample." + o.method + ".";
  outputs.scalars.push_back({prefix + "chi2_per_sample", {o.chi2_per_sample, 0.0}});
  outputs.scalars.push_back({prefix + "rms_bulk_pull", {o.rms_bulk_pull, 0.0}});
  outputs.scalars.push_back(
      {prefix + "predicted_runs", {static_cast<double>(o.predicted_runs), 0.0}});
}

}  // namespace

void fit_options(CLI::App& app, StageFlags& flags) {
  app.add_option("--where", flags.where, "SQL filter over the bulk view, e.g. \"theta_deg <= 38\"");
  app.add_option("--model", flags.model, "friction law: mk or jfp")
      ->check(CLI::IsMember({"mk", "jfp"}));
  app.add_option("--name", flags.name,
                 "the fit's name: predict --laws NAME/MODEL finds it, as workflows name fits");
  app.add_option("--method", flags.method,
                 "points (bulk averages), profiles (the global fit) or auto (profiles from 3 "
                 "steady runs on)")
      ->check(CLI::IsMember({"points", "profiles", "auto"}));
  app.add_option("--config", flags.config_file, "fit JSON {\"options\": {...}} (fit/fit.h)");
}

void fit_request(const StageDeclaration& self, const StageFlags& flags,
                 const CatalogStack& catalogs, StageRequest& request) {
  request.config["where"] = flags.where;
  request.config["model"] = flags.model;
  request.config["method"] = flags.method;
  request.config["name"] = flags.name;
  if (!request.config.contains("options")) request.config["options"] = nlohmann::json::object();
  db::ExecutionFilter filter;
  filter.stage = std::string(stage_name(*self.upstream));
  filter.statuses = {db::Status::kDone};
  for (const db::Catalog* catalog : catalogs.all()) {
    for (const db::Execution& execution : catalog->executions(filter)) {
      request.upstream().push_back(request_of(catalogs, {catalog, execution}));
    }
  }
}

void check_fit_inputs(const StageRequest& request, const Resolution& resolution) {
  const bool any = std::any_of(resolution.inputs.begin(), resolution.inputs.end(),
                               [](const InputExecution& input) { return feeds_fit(input.found); });
  if (!any) {
    throw InputError(request.title() + ": no steady sampled run matches where \"" +
                     std::any_cast<const FitStageConfig&>(resolution.config).where + "\" (" +
                     std::to_string(resolution.inputs.size()) + " runs selected)");
  }
}

db::StageOutputs fit_stage(const StageWork& work) {
  const FitStageConfig& config = work.config<FitStageConfig>();
  std::vector<fit::RunData> runs;
  std::vector<db::ExecutionId> ids;
  std::string without_profiles;  // why the profile fit cannot run, if it cannot
  for (const InputExecution& input : work.resolution.inputs) {
    // Non-steady runs have a bulk row (their verdict) but no rheology: never a fit point.
    if (!feeds_fit(input.found)) continue;
    const std::optional<db::BulkResult> bulk = input.found.catalog->bulk(input.found.execution.id);
    fit::RunData run;
    run.bulk = bulk_point(*bulk, input.found.execution.id);
    try {
      run.profile = run_profile(input, run.bulk);
      run.profile.validate();
    } catch (const std::exception& error) {
      // Without its profiles a run can still be a point; only the profile fit needs them.
      without_profiles = work.request.title() + ": run " + run.bulk.run_id +
                         " has no usable profiles (" + error.what() + ")";
    }
    runs.push_back(std::move(run));
    ids.push_back(input.found.execution.id);
  }
  fit::FitMethod method = chosen_method(config.method, runs.size());
  if (!without_profiles.empty()) {
    if (config.method == "profiles") throw InputError(without_profiles);
    method = fit::FitMethod::kPoints;
  }
  work.context.log << work.request.title() << ": fitting " << runs.size() << " runs by "
                   << fit::method_name(method) << " from the catalog (no simulation runs)\n";
  const fit::FitResult result = fit::fit_runs(runs, method, config.options);
  db::StageOutputs outputs;
  db::Catalog& catalog = work.context.catalogs.primary();
  outputs.artifacts.push_back(
      {"fit_result", store_text_artifact(catalog, "fit_result", nlohmann::json(result).dump())});
  if (runs.size() >= 2 && without_profiles.empty()) {
    const fit::OutOfSample points =
        fit::leave_one_out(runs, fit::FitMethod::kPoints, config.options);
    const fit::OutOfSample profiles =
        fit::leave_one_out(runs, fit::FitMethod::kProfiles, config.options);
    add_out_of_sample(points, outputs);
    add_out_of_sample(profiles, outputs);
    const nlohmann::json judgement = {{"points", points},
                                      {"profiles", profiles},
                                      {"better", fit::better_predictor(points, profiles)}};
    outputs.artifacts.push_back(
        {"out_of_sample", store_text_artifact(catalog, "out_of_sample", judgement.dump())});
  }
  outputs.fit = to_catalog(result, ids, work.resolution.key.config.at("options"));
  if (!result.solution_usable) outputs.message = "Ceres: " + result.termination;
  if (!without_profiles.empty()) outputs.message = without_profiles + ": fitted by points";
  return outputs;
}

}  // namespace chuteflow::pipeline
