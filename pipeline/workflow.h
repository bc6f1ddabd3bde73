// A workflow file: the scenes of a study as sweeps, the stages to run on each scene, the fits
// over a chosen set of runs, the predictions, the report, and the cluster options.
//
// Schema (docs/workflows.md has the full description):
//   name, description                         strings
//   scene, flow, sample                       base configs of the settle, flow and sample stages
//   studies: [{name, set, vary, cases}]       each study is  set ∘ (product of vary axes) × cases;
//                                             keys are dotted paths "scene.x", "flow.theta_deg",
//                                             ... a vary axis is a list or a range {from, to, step}
//   stages: ["settle", "flow", "sample"]      which per-scene stages run (a prefix of that chain)
//   fits: [{name, where, models, method, options}]  one fit per model over the runs matching
//                                             `where`, by method points | profiles | auto
//   predictions: [{laws, theta_deg, options}] laws "patro2024" or "<fit name>/<model>"
//   report: {enabled, output}
//   slurm: {partition, account, time_limit, extra, arrays}
#pragma once

#include "pipeline/stage_kind.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace chuteflow::pipeline {

/// One swept parameter: a dotted path ("flow.theta_deg") and the values it takes.
struct SweepAxis {
  std::string path;
  std::vector<nlohmann::json> values;
};

struct Study {
  std::string name;
  nlohmann::json set = nlohmann::json::object();  // path -> value, applied to every scene
  std::vector<SweepAxis> vary;                      // cartesian product
  std::vector<nlohmann::json> cases;                // each: path -> value; one more product axis
};

struct FitSpec {
  std::string name;
  std::string where;  // a filter over the catalog's runs, e.g. "theta_deg <= 38"; empty: all
  std::vector<std::string> models;
  /// "points", "profiles", or "auto": profiles from 3 steady runs on (docs/rheology.md).
  std::string method = "auto";
  nlohmann::json options = nlohmann::json::object();
};

struct PredictSpec {
  std::string laws;  // "patro2024" or "<fit name>/<model>"
  std::vector<double> theta_deg;
  nlohmann::json options = nlohmann::json::object();
};

struct ReportSpec {
  bool enabled = true;
  std::string output;  // folder of the HTML report; default report/<workflow name>
};

struct SlurmSpec {
  std::string partition;
  std::string account;
  std::string time_limit;          // sbatch --time, e.g. "02:00:00"; empty: the cluster's default
  std::vector<std::string> extra;  // further sbatch options, passed as they are
  bool arrays = true;              // submit identical independent stages as one job array
};

struct Workflow {
  std::string name;
  std::string description;
  nlohmann::json scene = nlohmann::json::object();
  nlohmann::json flow = nlohmann::json::object();
  nlohmann::json sample = nlohmann::json::object();
  std::vector<Study> studies;
  std::vector<StageKind> stages;  // per-scene stages, a prefix of settle -> flow -> sample
  std::vector<FitSpec> fits;
  std::vector<PredictSpec> predictions;
  ReportSpec report;
  SlurmSpec slurm;
};

/// One expanded scene: the configs of its per-scene stages and what distinguishes it.
struct Scene {
  std::string study;
  std::string label;        // all varied values, e.g. "theta_deg=26 particle_count=8000"
  std::string scene_label;  // the varied scene.* values only (what settle sees)
  std::string flow_label;   // the varied scene.* and flow.* values (what flow sees)
  nlohmann::json parameters = nlohmann::json::object();  // varied path -> value
  nlohmann::json scene;
  nlohmann::json flow;
  nlohmann::json sample;
};

/// Parses and validates; throws InputError naming the field (`source` prefixes messages).
Workflow parse_workflow(const nlohmann::json& document, const std::string& source);
/// Reads a workflow file; throws InputError naming the file, the line of a JSON syntax
/// error, or the field.
Workflow load_workflow(const std::filesystem::path& file);

/// The scenes of all studies, in file order, duplicates (identical configs) removed.
std::vector<Scene> expand_scenes(const Workflow& workflow);

/// Expands a list or a range object {from, to, step} (inclusive) at `path` into values.
std::vector<nlohmann::json> expand_values(const nlohmann::json& spec, const std::string& path);

}  // namespace chuteflow::pipeline
