#include "pipeline/stages/stage_configs.h"

#include "pipeline/errors.h"
#include "pipeline/json_fields.h"
#include "pipeline/sample/sample_config.h"
#include "pipeline/stages/report_stage.h"

#include "db/query.h"
#include "dem/scene.h"
#include "dem/version.h"
#include "fit/fit.h"

#include <algorithm>
#include <set>
#include <sstream>

namespace chuteflow::pipeline {
namespace {

/// Runs `read` over a stage config; the workflow's field errors become the stage's input errors.
template <typename Read>
auto as_stage_input(Read read) {
  try {
    return read();
  } catch (const WorkflowError& error) {
    throw InputError(error.what());
  }
}

}  // namespace

MeasureSettings MeasureSettings::from_json(const nlohmann::json& config) {
  MeasureSettings settings;
  if (!config.contains("measure")) return settings;
  as_stage_input([&] {
    JsonFields fields(config.at("measure"), "flow.measure");
    settings.bin_width = fields.number("bin_width", settings.bin_width, 0.05, 10.0);
    settings.height = fields.number("height", settings.height, 0.0, 1.0e4);
    fields.reject_unknown();
  });
  return settings;
}

nlohmann::json MeasureSettings::to_json() const {
  return {{"bin_width", bin_width}, {"height", height}};
}

VtkSettings VtkSettings::from_json(const nlohmann::json& config) {
  VtkSettings settings;
  if (!config.contains("vtk")) return settings;
  as_stage_input([&] {
    JsonFields fields(config.at("vtk"), "flow.vtk");
    settings.interval = fields.number("interval", settings.interval, 0.0, 1.0e6);
    settings.start = fields.number("start", settings.start, 0.0, 1.0e9);
    settings.end = fields.number("end", settings.end, 0.0, 1.0e9);
    settings.folder = fields.string("folder", settings.folder);
    fields.reject_unknown();
    if (settings.end > 0.0 && settings.end < settings.start) {
      throw_field_error("flow.vtk.end", settings.end,
                        "must be 0 (to the end) or >= flow.vtk.start");
    }
    if (settings.folder.empty()) throw_field_error("flow.vtk.folder", "", "must not be empty");
  });
  return settings;
}

nlohmann::json VtkSettings::to_json() const {
  return {{"interval", interval}, {"start", start}, {"end", end}, {"folder", folder}};
}

StopSettings StopSettings::from_json(const nlohmann::json& config) {
  StopSettings settings;
  if (!config.contains("target_error_I")) return settings;
  const nlohmann::json& value = config.at("target_error_I");
  if (!value.is_number() || value.get<double>() < 0.0 || value.get<double>() >= 1.0) {
    throw InputError("flow.target_error_I = " + value.dump() +
                     ": must be a number with 0 <= e < 1 (0: no early stop)");
  }
  settings.target_error_I = value.get<double>();
  return settings;
}

nlohmann::json engine_flow_config(const nlohmann::json& config) {
  nlohmann::json engine = config;
  for (const char* key : {"measure", "vtk", "target_error_I"}) engine.erase(key);
  return engine;
}

namespace {

nlohmann::json canonical_flow(const nlohmann::json& config) {
  nlohmann::json canonical = dem::FlowConfig::from_json(engine_flow_config(config)).to_json();
  // Neither changes a result: the engine is bitwise identical for any thread count and a resumed
  // run equals an uninterrupted one.
  canonical.erase("threads");
  canonical.erase("checkpoint_interval");
  canonical["measure"] = MeasureSettings::from_json(config).to_json();
  // Both change what the run records (snapshot files; where the flow ends). Absent when off, so
  // the keys of runs made before they existed stay the same.
  if (const VtkSettings vtk = VtkSettings::from_json(config); vtk.interval > 0.0) {
    canonical["vtk"] = vtk.to_json();
  }
  if (const StopSettings stop = StopSettings::from_json(config); stop.target_error_I > 0.0) {
    canonical["target_error_I"] = stop.target_error_I;
  }
  return canonical;
}

nlohmann::json canonical_fit(const nlohmann::json& config) {
  return as_stage_input([&]() -> nlohmann::json {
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
  });
}

nlohmann::json canonical_predict(const nlohmann::json& config) {
  return as_stage_input([&]() -> nlohmann::json {
    JsonFields fields(config, "predict");
    const std::string laws = fields.required_string("laws");
    const double theta = fields.number("theta_deg", 0.0, 1.0e-6, 89.999);
    fields.required("theta_deg");
    const nlohmann::json options = fields.object("options");
    fields.reject_unknown();
    return {{"laws", laws}, {"theta_deg", theta}, {"options", options}};
  });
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
      return canonical_report_config(config);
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
