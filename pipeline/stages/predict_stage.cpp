// predict: the steady bulk flow at theta from fitted laws ("<fit>" input) or the paper's
// ("patro2024"): I, phi, H and mu. Reads only the catalog. The fit/ JSON form of the prediction
// is the artifact "prediction".
#include "pipeline/cli_checks.h"
#include "pipeline/errors.h"
#include "pipeline/stage_flags.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stages.h"

#include "dem/scene.h"
#include "fit/errors.h"
#include "fit/fit.h"
#include "fit/predict.h"
#include "fit/rheology.h"

#include <CLI/CLI.hpp>

#include <limits>
#include <optional>
#include <set>
#include <string>

namespace chuteflow::pipeline {
namespace {

/// A prediction row without an answer yet: its NaN values are stored as NULL, so a prediction
/// that found no steady flow never reads as I = phi = H = mu = 0.
db::Prediction unanswered_row(double theta_deg) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  db::Prediction row;
  row.theta_deg = theta_deg;
  row.inertial_number = row.phi = row.flowing_height = row.mu = kNone;
  return row;
}

}  // namespace

void predict_options(CLI::App& app, StageFlags& flags) {
  app.add_option("--laws", flags.laws,
                 "patro2024, a fit's NAME/MODEL as a workflow names it (all/mk), or the "
                 "execution id of a fit");
  app.add_option("--theta", flags.theta_deg, "inclination in degrees")
      ->check(finite_between(0.0, dem::kMaxThetaDeg));
  app.add_option("--settled-height", flags.settled_height, "settled layer height H_min in d")
      ->check(finite_above(0.0, 1.0e6));
}

namespace {

/// The latest done fit named "<name>/<model>" (its config's name and model); throws InputError
/// listing the named fits there are.
FoundExecution named_fit(const CatalogStack& catalogs, const std::string& reference) {
  const std::size_t slash = reference.find('/');
  const std::string name = reference.substr(0, slash);
  const std::string model = reference.substr(slash + 1);
  db::ExecutionFilter filter;
  filter.stage = "fit";
  filter.statuses = {db::Status::kDone};
  std::optional<FoundExecution> latest;
  std::set<std::string> known;
  for (const db::Catalog* catalog : catalogs.all()) {
    for (const db::Execution& execution : catalog->executions(filter)) {
      const nlohmann::json& config = execution.key.config;
      const std::string fit_name = config.value("name", "");
      const std::string fit_model = config.value("model", "");
      if (fit_name.empty()) continue;
      known.insert(fit_name + "/" + fit_model);
      if (fit_name == name && fit_model == model &&
          (!latest || execution.started_at > latest->execution.started_at)) {
        latest = FoundExecution{catalog, execution};
      }
    }
  }
  if (!latest) {
    std::string names;
    for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
    throw InputError("--laws " + reference + ": no done fit of that name in the catalog (" +
                     (names.empty() ? std::string("it has no named fit") : "named fits: " + names) +
                     ")");
  }
  return *latest;
}

}  // namespace

void predict_request(const StageDeclaration& self, const StageFlags& flags,
                     const CatalogStack& catalogs, StageRequest& request) {
  if (!flags.theta_deg) throw InputError("--theta is required");
  request.config["laws"] = flags.laws;
  request.config["theta_deg"] = *flags.theta_deg;
  request.config["options"] = nlohmann::json::object();
  if (flags.settled_height) request.config["options"]["settled_height"] = *flags.settled_height;
  if (flags.laws.find('/') != std::string::npos) {
    // "<fit name>/<model>", as a workflow's predictions name them: the same config and key.
    request.upstream() = {request_of(catalogs, named_fit(catalogs, flags.laws))};
  } else if (flags.laws != "patro2024") {
    const FoundExecution fitted = require_input(self, catalogs, flags.laws, "--laws");
    request.upstream() = {request_of(catalogs, fitted)};
    request.config["laws"] = "fit execution " + std::to_string(fitted.execution.id.value);
  }
}

db::StageOutputs predict_stage(const StageWork& work) {
  const PredictStageConfig& config = work.config<PredictStageConfig>();
  fit::Rheology rheology;
  std::optional<db::FitId> fit_id;
  if (work.resolution.inputs.empty()) {
    rheology = fit::builtin_rheology(config.laws);
  } else {
    const FoundExecution& fitted = work.resolution.inputs.at(0).found;
    const std::vector<std::byte> bytes = read_input_artifact(fitted, "fit_result");
    const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (auto record = fitted.catalog->fit_of(fitted.execution.id)) fit_id = record->id;
    try {
      rheology = fit::rheology_from_fit(nlohmann::json::parse(text).get<fit::FitResult>());
    } catch (const fit::UnidentifiableError& error) {
      // A result, not a failure: these data do not determine the laws well enough to predict.
      // The artifact says so in the prediction's place, so `predict --json` has it to print.
      db::Prediction row = unanswered_row(config.theta_deg);
      row.inputs = {{"laws", config.laws}};
      row.outcome = "unidentifiable laws";
      row.fit = fit_id;
      const std::string text = nlohmann::json{
          {"theta_deg", row.theta_deg},
          {"status", row.outcome},
          {"reason", error.what()}}.dump();
      db::StageOutputs outputs;
      outputs.artifacts.push_back(
          {"prediction", store_text_artifact(work.context.catalogs.primary(), "prediction", text)});
      outputs.predictions.push_back(std::move(row));
      outputs.message = error.what();
      return outputs;
    }
  }
  fit::Scene scene;
  scene.theta_deg = config.theta_deg;
  scene.h_min = config.settled_height;
  scene.v_slip = config.slip_velocity;
  const fit::BulkPrediction prediction = fit::predict_bulk(rheology, scene);
  const nlohmann::json document = fit::prediction_to_json(prediction);
  const std::string text = document.dump();

  db::Prediction row = unanswered_row(scene.theta_deg);
  row.inputs = {{"laws", config.laws}, {"settled_height", scene.h_min}};
  row.outcome = std::string(fit::status_text(prediction.solution.status));
  if (prediction.state) {
    row.inertial_number = prediction.state->inertial;
    row.phi = prediction.state->phi;
    row.flowing_height = prediction.state->height;
    row.mu = prediction.state->mu;
  }
  row.fit = fit_id;
  db::StageOutputs outputs;
  outputs.message = prediction.calibration.message;  // inside the fitted range or not: say so
  outputs.artifacts.push_back(
      {"prediction", store_text_artifact(work.context.catalogs.primary(), "prediction", text)});
  outputs.predictions.push_back(std::move(row));
  return outputs;
}

}  // namespace chuteflow::pipeline
