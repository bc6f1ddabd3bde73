// fit: a joint point-wise fit of mu(I), phi(I), N1/P and N2/P over the bulk rows of the selected
// runs. Reads only the catalog: no simulation runs. The full fit (fit/ JSON form, Ceres report
// included) is the artifact "fit_result"; the catalog's fit rows hold laws, parameters and
// statistics.
#include "pipeline/errors.h"
#include "pipeline/stage_flags.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stages.h"

#include "fit/fit.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>

namespace chuteflow::pipeline {

namespace {

db::FitResult to_catalog(const fit::FitResult& result, const std::vector<db::ExecutionId>& runs,
                         const nlohmann::json& options) {
  db::FitResult stored;
  for (const fit::FittedLaw& law : result.laws) {
    db::FitLaw row;
    row.law = law.quantity;
    row.model = law.law;
    for (const fit::ParameterEstimate& p : law.parameters) {
      row.parameters.push_back({p.name, p.value.value_or(std::nan("")),
                                p.std_error.value_or(std::nan("")), p.identifiable});
    }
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
  stored.total = {
      result.chi2,
      static_cast<std::int64_t>(result.points),
      static_cast<std::int64_t>(result.residuals) - static_cast<std::int64_t>(result.parameters),
      result.chi2_per_dof,
      result.aic,
      result.bic};
  stored.covariance = result.covariance;  // scaled by chi^2/dof where judged misspecified
  stored.runs = runs;
  stored.options = options;
  stored.solver_report = result.ceres_report;
  return stored;
}

}  // namespace

void fit_options(CLI::App& app, StageFlags& flags) {
  app.add_option("--where", flags.where, "SQL filter over the bulk view, e.g. \"theta_deg <= 38\"");
  app.add_option("--model", flags.model, "friction law: mk or jfp")
      ->check(CLI::IsMember({"mk", "jfp"}));
  app.add_option("--config", flags.config_file, "fit JSON {\"options\": {...}} (fit/fit.h)");
}

void fit_request(const StageDeclaration& self, const StageFlags& flags,
                 const CatalogStack& catalogs, StageRequest& request) {
  request.config["where"] = flags.where;
  request.config["model"] = flags.model;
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
  std::vector<fit::RheologyPoint> points;
  std::vector<db::ExecutionId> runs;
  for (const InputExecution& input : work.resolution.inputs) {
    // Non-steady runs have a bulk row (their verdict) but no rheology: never a fit point.
    if (!feeds_fit(input.found)) continue;
    const std::optional<db::BulkResult> bulk = input.found.catalog->bulk(input.found.execution.id);
    fit::RheologyPoint point;
    point.inertial = bulk->inertial_number.value;
    point.inertial_err = bulk->inertial_number.err;
    point.mu = bulk->mu.value;
    point.mu_err = bulk->mu.err;
    point.phi = bulk->phi.value;
    point.phi_err = bulk->phi.err;
    point.n1_over_p = bulk->n1_over_p.value;
    point.n1_err = bulk->n1_over_p.err;
    point.n2_over_p = bulk->n2_over_p.value;
    point.n2_err = bulk->n2_over_p.err;
    point.run_id = std::to_string(input.found.execution.id.value);
    point.theta_deg = bulk->theta_deg.value;
    point.layer_height = bulk->layer_height.value;
    points.push_back(point);
    runs.push_back(input.found.execution.id);
  }
  work.context.log << work.request.title() << ": fitting " << points.size()
                   << " runs from the catalog (no simulation runs)\n";
  const fit::FitResult result = fit::fit_points(points, config.options);
  const std::string text = nlohmann::json(result).dump();
  db::StageOutputs outputs;
  outputs.artifacts.push_back(
      {"fit_result", store_text_artifact(work.context.catalogs.primary(), "fit_result", text)});
  outputs.fit = to_catalog(result, runs, work.resolution.key.config.at("options"));
  if (!result.solution_usable) outputs.message = "Ceres: " + result.termination;
  return outputs;
}

}  // namespace chuteflow::pipeline
