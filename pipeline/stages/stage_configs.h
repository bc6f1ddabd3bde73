// The identity rules of the real stages: each stage's canonical config (validated by the
// library that owns it, defaults filled in, settings that do not change results removed), and
// the run selection of a fit's `where` filter (the catalog's `bulk` view).
#pragma once

#include "pipeline/resolve.h"

#include "db/catalog.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace chuteflow::pipeline {

/// Throws the owning library's config error (dem::ConfigError, pipeline::InputError,
/// fit::FitInputError) naming the field.
nlohmann::json canonical_stage_config(StageKind stage, const nlohmann::json& config);

/// The runs among `candidates` whose `bulk` row is steady and matches `where` (an SQL expression
/// over the view's columns, e.g. "theta_deg <= 38"); an empty `where` selects every candidate
/// with a steady bulk row. Throws db::QueryRefusedError for a refused expression.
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

/// The engine's FlowConfig part of a flow request (the stage's own keys removed).
nlohmann::json engine_flow_config(const nlohmann::json& config);

/// A Resolver with the real stages' rules and the engine version.
Resolver make_resolver(const CatalogStack& catalogs);

}  // namespace chuteflow::pipeline
