#include "pipeline/stages/stage_configs.h"

#include "pipeline/errors.h"
#include "pipeline/json_fields.h"
#include "pipeline/sample/sample_config.h"

#include "db/query.h"
#include "dem/scene.h"
#include "dem/version.h"
#include "fit/fit.h"

#include <algorithm>
#include <set>
#include <sstream>

namespace chuteflow::pipeline {

MeasureSettings MeasureSettings::from_json(const nlohmann::json& config) {
  MeasureSettings settings;
  if (!config.contains("measure")) return settings;
  try {
    JsonFields fields(config.at("measure"), "flow.measure");
    settings.bin_width = fields.number("bin_width", settings.bin_width, 0.05, 10.0);
    settings.height = fields.number("height", settings.height, 0.0, 1.0e4);
    fields.reject_unknown();
  } catch (const WorkflowError& error) {
    throw InputError(error.what());
  }
  return settings;
}

nlohmann::json MeasureSettings::to_json() const {
  return {{"bin_width", bin_width}, {"height", height}};
}

namespace {

nlohmann::json canonical_flow(const nlohmann::json& config) {
  nlohmann::json engine = config;
  engine.erase("measure");
  nlohmann::json canonical = dem::FlowConfig::from_json(engine).to_json();
  // Neither changes a result: the engine is bitwise identical for any thread count and a resumed
  // run equals an uninterrupted one.
  canonical.erase("threads");
  canonical.erase("checkpoint_interval");
  canonical["measure"] = MeasureSettings::from_json(config).to_json();
  return canonical;
}

nlohmann::json canonical_fit(const nlohmann::json& config) {
  try {
    JsonFields fields(config, "fit");
    const std::string where = fields.string("where", "");
    const std::string model = fields.required_string("model");
    if (model != "mk" && model != "jfp") {
      throw_field_error("fit.model", model, "must be \"mk\" or \"jfp\"");
    }
    fit::FitOptions options = fields.object("options").get<fit::FitOptions>();
    options.laws.friction = model;
    fields.reject_unknown();
    return {{"where", where}, {"model", model}, {"options", options}};
  } catch (const WorkflowError& error) {
    throw InputError(error.what());
  }
}

nlohmann::json canonical_predict(const nlohmann::json& config) {
  try {
    JsonFields fields(config, "predict");
    const std::string laws = fields.required_string("laws");
    const double theta = fields.number("theta_deg", 0.0, 1.0e-6, 89.999);
    fields.required("theta_deg");
    const nlohmann::json options = fields.object("options");
    fields.reject_unknown();
    return {{"laws", laws}, {"theta_deg", theta}, {"options", options}};
  } catch (const WorkflowError& error) {
    throw InputError(error.what());
  }
}

}  // namespace

nlohmann::json canonical_stage_config(StageKind stage, const nlohmann::json& config) {
  switch (stage) {
    case StageKind::settle:
      return dem::SceneConfig::from_json(config).to_json();
    case StageKind::flow:
      return canonical_flow(config);
    case StageKind::sample: {
      const sample::SampleConfig parsed = config.get<sample::SampleConfig>();
      parsed.validate();
      return parsed;
    }
    case StageKind::fit:
      return canonical_fit(config);
    case StageKind::predict:
      return canonical_predict(config);
    case StageKind::report:
      return config;
  }
  return config;
}

std::vector<db::ExecutionId> select_runs(const db::Catalog& catalog, const std::string& where,
                                         const std::vector<db::ExecutionId>& candidates) {
  std::ostringstream rows;
  db::run_query(catalog.path(), "bulk", where, db::QueryFormat::kJson, rows);
  const nlohmann::json table = nlohmann::json::parse(rows.str());
  std::set<std::int64_t> matching;
  for (const nlohmann::json& row : table) {
    // Only steady rows carry rheology: the others (accelerating, arrested, ...) never feed a fit.
    if (row.at("status") == "steady") matching.insert(row.at("run_id").get<std::int64_t>());
  }
  std::vector<db::ExecutionId> selected;
  for (db::ExecutionId id : candidates) {
    if (matching.contains(id.value)) selected.push_back(id);
  }
  return selected;
}

Resolver make_resolver(const CatalogStack& catalogs) {
  return Resolver(catalogs, canonical_stage_config, select_runs,
                  std::string(dem::engine_version()));
}

}  // namespace chuteflow::pipeline
