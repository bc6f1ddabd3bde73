#include "pipeline/stages/stage_configs.h"

#include "pipeline/errors.h"
#include "pipeline/sample/sample_config.h"
#include "pipeline/stage_registry.h"
#include "pipeline/stages/report_stage.h"
#include "pipeline/stages/stage_runner.h"

#include "core/config_reader.h"
#include "db/query.h"
#include "dem/scene.h"
#include "dem/version.h"
#include "fit/fit.h"

#include <algorithm>
#include <set>

namespace chuteflow::pipeline {

MeasureSettings MeasureSettings::from_json(const nlohmann::json& config) {
  MeasureSettings settings;
  if (!config.contains("measure")) return settings;
  {
    core::ConfigReader fields(config.at("measure"), "flow.measure");
    settings.bin_width = fields.number("bin_width", settings.bin_width, 0.05, 10.0);
    settings.height = fields.number("height", settings.height, 0.0, 1.0e4);
    fields.reject_unknown();
  }
  return settings;
}

nlohmann::json MeasureSettings::to_json() const {
  return {{"bin_width", bin_width}, {"height", height}};
}

VtkSettings VtkSettings::from_json(const nlohmann::json& config) {
  VtkSettings settings;
  if (!config.contains("vtk")) return settings;
  {
    core::ConfigReader fields(config.at("vtk"), "flow.vtk");
    settings.interval = fields.number("interval", settings.interval, 0.0, 1.0e6);
    settings.start = fields.number("start", settings.start, 0.0, 1.0e9);
    settings.end = fields.number("end", settings.end, 0.0, 1.0e9);
    settings.folder = fields.string("folder", settings.folder);
    fields.reject_unknown();
    if (settings.end > 0.0 && settings.end < settings.start) {
      core::fail_field("flow.vtk.end", settings.end,
                        "must be 0 (to the end) or >= flow.vtk.start");
    }
    if (settings.folder.empty()) core::fail_field("flow.vtk.folder", "", "must not be empty");
  }
  return settings;
}

std::filesystem::path VtkSettings::run_folder(const std::filesystem::path& catalog,
                                              const std::string& key_hash) const {
  std::filesystem::path base = folder;
  if (base.is_relative()) base = catalog.parent_path() / base;
  return std::filesystem::absolute(base / key_hash.substr(0, 12));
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

namespace {

/// The engine's FlowConfig part of a flow request (the stage's own keys removed).
nlohmann::json engine_flow_config(const nlohmann::json& config) {
  nlohmann::json engine = config;
  for (const char* key : {"measure", "vtk", "target_error_I"}) engine.erase(key);
  return engine;
}

template <class Config>
ParsedConfig parsed(Config config, nlohmann::json canonical) {
  return {std::move(config), std::move(canonical)};
}

}  // namespace

FlowStageConfig FlowStageConfig::from_json(const nlohmann::json& config) {
  return {dem::FlowConfig::from_json(engine_flow_config(config)),
          MeasureSettings::from_json(config), VtkSettings::from_json(config),
          StopSettings::from_json(config)};
}

nlohmann::json FlowStageConfig::canonical_json() const {
  nlohmann::json canonical = engine.to_json();
  // Neither changes a result: the engine is bitwise identical for any thread count and a resumed
  // run equals an uninterrupted one.
  canonical.erase("threads");
  canonical.erase("checkpoint_interval");
  canonical["measure"] = measure.to_json();
  // Both change what the run records (snapshot files; where the flow ends). Absent when off, so
  // the keys of runs made before they existed stay the same.
  if (vtk.interval > 0.0) canonical["vtk"] = vtk.to_json();
  if (stop.target_error_I > 0.0) canonical["target_error_I"] = stop.target_error_I;
  return canonical;
}

FitStageConfig FitStageConfig::from_json(const nlohmann::json& config) {
  core::ConfigReader fields(config, "fit");
  FitStageConfig parsed;
  parsed.name = fields.string("name", "");
  parsed.where = fields.string("where", "");
  try {
    db::check_where("bulk", parsed.where);
  } catch (const db::QueryRefusedError& error) {
    core::fail_field("fit.where", parsed.where, error.what());
  }
  parsed.model = fields.required_string("model");
  if (parsed.model != "mk" && parsed.model != "jfp") {
    core::fail_field("fit.model", parsed.model, "must be \"mk\" or \"jfp\"");
  }
  parsed.method = fields.string("method", parsed.method);
  if (parsed.method != "auto") fit::method_from_name(parsed.method, "fit.method");
  parsed.options = fields.object("options").get<fit::FitOptions>();
  parsed.options.laws.friction = parsed.model;
  fields.reject_unknown();
  return parsed;
}

nlohmann::json FitStageConfig::canonical_json() const {
  return {
      {"name", name}, {"where", where}, {"model", model}, {"method", method}, {"options", options}};
}

PredictStageConfig PredictStageConfig::from_json(const nlohmann::json& config) {
  core::ConfigReader fields(config, "predict");
  PredictStageConfig parsed;
  parsed.laws = fields.required_string("laws");
  parsed.theta_deg = fields.number("theta_deg", std::nullopt);
  if (!(parsed.theta_deg > 0.0 && parsed.theta_deg < dem::kMaxThetaDeg)) {
    core::fail_field(fields.field_path("theta_deg"), parsed.theta_deg,
                     "must satisfy 0 < theta_deg < 90");
  }
  parsed.options = fields.object("options");
  fields.reject_unknown();
  core::ConfigReader options(parsed.options, "predict.options");
  parsed.settled_height = options.number("settled_height", parsed.settled_height, 1.0e-6, 1.0e6);
  parsed.slip_velocity = options.number("slip_velocity", parsed.slip_velocity, -1.0e6, 1.0e6);
  options.reject_unknown();
  return parsed;
}

nlohmann::json PredictStageConfig::canonical_json() const {
  return {{"laws", laws}, {"theta_deg", theta_deg}, {"options", options}};
}

ParsedConfig parse_settle_config(const nlohmann::json& config) {
  dem::SceneConfig scene = dem::SceneConfig::from_json(config);
  nlohmann::json canonical = scene.to_json();
  return parsed(std::move(scene), std::move(canonical));
}

ParsedConfig parse_sample_config(const nlohmann::json& config) {
  sample::SampleConfig sample = config.get<sample::SampleConfig>();
  sample.validate();
  nlohmann::json canonical = sample;
  return parsed(std::move(sample), std::move(canonical));
}

ParsedConfig parse_report_config(const nlohmann::json& config) {
  nlohmann::json canonical = canonical_report_config(config);
  return parsed(canonical, canonical);
}

std::vector<db::ExecutionId> select_runs(const db::Catalog& catalog, const std::string& where,
                                         const std::vector<db::ExecutionId>& candidates) {
  std::set<std::int64_t> matching;
  for (const nlohmann::ordered_json& row : db::query_rows(catalog.path(), "bulk", where)) {
    // The view's status is feeds_fit's rule in SQL: only steady rows carry rheology.
    if (row.at("status") == kSteadyVerdict) matching.insert(row.at("run_id").get<std::int64_t>());
  }
  std::vector<db::ExecutionId> selected;
  for (db::ExecutionId id : candidates) {
    if (matching.contains(id.value)) selected.push_back(id);
  }
  return selected;
}

Resolver make_resolver(const CatalogStack& catalogs) {
  return Resolver(catalogs, parse_stage_config, select_runs,
                  std::string(dem::engine_version()));
}

}  // namespace chuteflow::pipeline
