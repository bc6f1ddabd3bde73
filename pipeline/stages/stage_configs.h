// The typed configs of the real stages, each parsed once from a request's config and carried
// typed to the stage's body, with its canonical form (validated by the library that owns it,
// defaults filled in, settings that do not change results removed): what the execution key
// hashes. Settle's config is dem::SceneConfig and sample's sample::SampleConfig; the report's is
// its canonical JSON. The run selection of a fit's `where` filter (the catalog's `bulk` view).
#pragma once

#include "pipeline/resolve.h"
#include "pipeline/sample/sample_config.h"

#include "db/catalog.h"
#include "dem/scene.h"
#include "fit/fit.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace chuteflow::pipeline {

/// The runs among `candidates` whose `bulk` row is steady (feeds_fit's rule, as the view states
/// it) and matches `where` (an SQL expression over the view's columns, e.g. "theta_deg <= 38");
/// an empty `where` selects every candidate with a steady bulk row. Throws
/// db::QueryRefusedError for a refused expression.
std::vector<db::ExecutionId> select_runs(const db::Catalog& catalog, const std::string& where,
                                         const std::vector<db::ExecutionId>& candidates);

/// The flow's measurement settings, kept beside the engine's FlowConfig in a flow request:
///   "measure": {"bin_width": 0.5, "height": 0}   height 0: 2.5 x settled height + 10
struct MeasureSettings {
  double bin_width = 0.5;
  double height = 0.0;
  static MeasureSettings from_json(const nlohmann::json& config);
  nlohmann::json to_json() const;
};

/// Particle snapshots for ParaView written by the flow stage (pipeline/report/vtk_writer.h):
///   "vtk": {"interval": 0, "start": 0, "end": 0, "folder": "vtk"}
/// interval in sqrt(d/g), 0: none (the default); snapshots for start <= t <= end, end 0: to the
/// end of the flow. A relative folder is taken from the catalog's folder; each run writes
/// FOLDER/<first 12 hex of its key>/flow_<n>.vtk and the index flow.vtk.series.
struct VtkSettings {
  double interval = 0.0;
  double start = 0.0;
  double end = 0.0;
  std::string folder = "vtk";
  /// Where the run with this key writes: FOLDER/<first 12 hex of the key>, absolute.
  std::filesystem::path run_folder(const std::filesystem::path& catalog,
                                   const std::string& key_hash) const;
  /// Throws InputError naming the field and the bound.
  static VtkSettings from_json(const nlohmann::json& config);
  nlohmann::json to_json() const;
};

/// The flow's stop rule (pipeline/accuracy/convergence.h):
///   "target_error_I": 0   0: run for `duration`; e in (0, 1): stop once the run is steady, has
///                         rheology rows and the block error of bulk I is <= e I (checked every
///                         10 sqrt(d/g) from t = 30), `duration` being the cap.
struct StopSettings {
  double target_error_I = 0.0;
  /// Throws InputError naming the field and the bound.
  static StopSettings from_json(const nlohmann::json& config);
};

/// A flow request's config: the engine's FlowConfig and the stage's own keys beside it.
struct FlowStageConfig {
  dem::FlowConfig engine;
  MeasureSettings measure;
  VtkSettings vtk;
  StopSettings stop;

  static FlowStageConfig from_json(const nlohmann::json& config);
  /// The engine's canonical FlowConfig without threads and checkpoint_interval (neither changes a
  /// result), with "measure", and "vtk" and "target_error_I" only when they are on.
  nlohmann::json canonical_json() const;
};

/// A fit request's config:
///   {"where": "theta_deg <= 38", "model"*: "mk" | "jfp", "options": {...}}   (fit/fit.h)
/// options.laws.friction is the model.
struct FitStageConfig {
  std::string name;  // as a workflow names the fit: predictions take "<name>/<model>"
  std::string where;
  std::string model;
  std::string method = "auto";  // "points", "profiles", or "auto" (fit_stage.cpp)
  fit::FitOptions options;

  static FitStageConfig from_json(const nlohmann::json& config);
  nlohmann::json canonical_json() const;
};

/// A predict request's config:
///   {"laws"*: "patro2024" | "<fit>", "theta_deg"*: 30,
///    "options": {"settled_height": 20, "slip_velocity": 0}}
/// The canonical form keeps options as given (the keys of recorded predictions hash them so).
struct PredictStageConfig {
  std::string laws;
  double theta_deg = 0.0;
  double settled_height = 20.0;  // H_min in d
  double slip_velocity = 0.0;    // in sqrt(g d)
  nlohmann::json options = nlohmann::json::object();

  static PredictStageConfig from_json(const nlohmann::json& config);
  nlohmann::json canonical_json() const;
};

/// The config parsers of the registry's rows: the typed config and its canonical JSON.
template <class Config>
ParsedConfig parse_typed_config(const nlohmann::json& config) {
  Config typed = Config::from_json(config);
  nlohmann::json canonical = typed.canonical_json();
  return {std::move(typed), std::move(canonical)};
}
ParsedConfig parse_settle_config(const nlohmann::json& config);
ParsedConfig parse_sample_config(const nlohmann::json& config);
ParsedConfig parse_report_config(const nlohmann::json& config);

/// A Resolver with the real stages' rules and the engine version.
Resolver make_resolver(const CatalogStack& catalogs);

}  // namespace chuteflow::pipeline
