// Writes docs/workflow-fields.md, the reference of every workflow key, from the code that
// validates the keys, so that the reference cannot drift from it:
// - the scene, flow, sample and fit-option keys and their defaults are the canonical JSON of
//   each library's config read from a minimal one (dem::SceneConfig, dem::FlowConfig and the
//   flow stage's settings, sample::SampleConfig, fit::FitOptions); a key is required when
//   leaving it out of the minimal config is refused;
// - the workflow's own keys are those its parser names when it refuses an unknown key.
// Each key's meaning is the table below; a key without one, or a meaning of no key, is an error.
//
// Usage: workflow_fields            print the reference
//        workflow_fields --check F  exit 1 (saying what differs) unless F is the reference
#include "pipeline/errors.h"
#include "pipeline/sample/sample_config.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/workflow.h"

#include "dem/scene.h"
#include "fit/fit.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace chuteflow::pipeline {
namespace {

using nlohmann::json;

// What each key means. The defaults and the required marks come from the code.
const std::map<std::string, std::string> kMeanings = {
    {"name", "names the run folder (`<catalog>.runs/<name>/`) and the report"},
    {"description", "free text"},
    {"scene", "the settle stage's config: the keys `scene.*` below"},
    {"flow", "the flow stage's config: the keys `flow.*` below"},
    {"sample", "the sample stage's config: the keys `sample.*` below"},
    {"studies", "the scenes: a list of studies, each `set ∘ (product of vary axes) × cases`"},
    {"studies[].name", "the study's label"},
    {"studies[].set", "`\"path\": value` applied to every scene of the study"},
    {"studies[].vary",
     "`\"path\": [values]` or `\"path\": {\"from\", \"to\", \"step\"}` (inclusive): the product "
     "over all axes"},
    {"studies[].cases", "a list of `\"path\": value` sets that change together (one more axis)"},
    {"stages", "the per-scene stages, a prefix of `[\"settle\", \"flow\", \"sample\"]`"},
    {"fits", "the fits: a list"},
    {"fits[].name", "the fit's name, for `predictions[].laws` (default `fit<i>`)"},
    {"fits[].where", "SQL over the `bulk` view choosing the steady runs fitted"},
    {"fits[].models", "friction laws fitted, each its own fit: `mk`, `jfp` (default `[\"mk\"]`)"},
    {"fits[].method",
     "`points` (the bulk averages), `profiles` (the global fit of the profiles) or `auto`: "
     "profiles from 3 steady runs on (docs/rheology.md)"},
    {"fits[].options", "the fit's options: the keys `fits[].options.*` below"},
    {"predictions", "steady flows predicted from laws: a list"},
    {"predictions[].laws", "`patro2024` or `\"<fit name>/<model>\"`"},
    {"predictions[].theta_deg", "angles: a list, or `{\"from\", \"to\", \"step\"}`"},
    {"predictions[].options",
     "read by the predict stage: `settled_height` (20), `slip_velocity` (0)"},
    {"report", "the HTML report ([report.md](report.md))"},
    {"report.enabled", "draw it (default true)"},
    {"report.output", "its folder (default `report/<name>`), relative to the working folder"},
    {"slurm", "sbatch options for `--executor slurm` ([slurm.md](slurm.md))"},
    {"slurm.partition", "`--partition`"},
    {"slurm.account", "`--account`"},
    {"slurm.time_limit", "`--time`"},
    {"slurm.extra", "more sbatch arguments, a list of strings"},
    {"slurm.arrays", "submit a study's scenes as job arrays (default true)"},

    {"scene.box_x", "periodic length along the flow [d]; a whole number of base spheres"},
    {"scene.box_z", "periodic length across the flow [d]; a whole number of base spheres"},
    {"scene.particle_count", "flowing grains; a layer of H d holds about H · box_x · box_z"},
    {"scene.polydispersity", "diameters uniform in 1 ± this [d]"},
    {"scene.seed", "the insertion's random seed"},
    {"scene.base.diameter", "the fixed base spheres' diameter [d]"},
    {"scene.base.layout", "`square`, `hexagonal` or `disordered` (docs/dem.md)"},
    {"scene.contact.young_modulus",
     "E [m g / d²]; give it, or `young_modulus_pa` in Pa (converted with `scene.reference`)"},
    {"scene.contact.poisson_ratio", "ν, 0 ≤ ν < 0.5"},
    {"scene.contact.restitution", "e_n, the normal restitution at impact speed √(gd)"},
    {"scene.contact.friction", "the sliding friction coefficient"},
    {"scene.contact.damping", "`calibrated` (e_n exact at √(gd)) or `liggghts` (LIGGGHTS 3.8's)"},
    {"scene.contact.rolling_friction", "rolling friction coefficient, 0: off"},
    {"scene.reference.diameter_m", "the grain diameter d in m, for `young_modulus_pa`"},
    {"scene.reference.density_kg_m3", "the grain density in kg/m³"},
    {"scene.reference.gravity_m_s2", "g in m/s²"},
    {"scene.time_step.dt_fraction",
     "dt as a fraction of the Hertz contact time t_c (or `dt` in √(d/g), not both)"},
    {"scene.neighbor.skin", "the neighbour list's skin [d]"},
    {"scene.insertion.height", "top of the insertion lattice above the base [d]"},
    {"scene.insertion.spacing", "lattice spacing / largest diameter, ≥ 1"},
    {"scene.settle.kinetic_energy_threshold", "settled once KE per grain is below this [m g d]"},
    {"scene.settle.max_time", "settling fails after this [√(d/g)]"},

    {"flow.theta_deg", "the inclination, 0 < θ < 90"},
    {"flow.duration", "run length [√(d/g)]; the cap when `target_error_I` stops it earlier"},
    {"flow.output_interval", "time-series sample interval [√(d/g)]"},
    {"flow.profile_interval", "interval of the frames measured into profiles [√(d/g)]"},
    {"flow.profile_start", "time of the first profile frame [√(d/g)]"},
    {"flow.checkpoint_interval", "checkpoint interval [√(d/g)], 0: none; not part of the key"},
    {"flow.threads", "engine threads; set by the runner, not part of the key"},
    {"flow.instability.max_kinetic_energy", "an unstable run above this KE per grain [m g d]"},
    {"flow.instability.max_overlap_fraction", "an unstable run above this overlap / d"},
    {"flow.instability.warn_overlap_fraction", "counted as a large overlap above this / d"},
    {"flow.snapshot.start", "engine snapshot window; set from `flow.vtk` by the flow stage"},
    {"flow.snapshot.end", "engine snapshot window; set from `flow.vtk` by the flow stage"},
    {"flow.snapshot.interval", "engine snapshot window; set from `flow.vtk` by the flow stage"},
    {"flow.measure.bin_width", "profile bin width [d]"},
    {"flow.measure.height", "profile height [d], 0: 2.5 × settled height + 10"},
    {"flow.vtk.interval", "VTK snapshot interval [√(d/g)], 0: none"},
    {"flow.vtk.start", "first snapshot time [√(d/g)]"},
    {"flow.vtk.end", "last snapshot time [√(d/g)], 0: the end of the flow"},
    {"flow.vtk.folder", "snapshot folder, relative to the catalog's folder"},
    {"flow.target_error_I",
     "0: run for `duration`; e > 0: stop once steady with error(I) ≤ e I (checked every 10 t₀)"},

    {"sample.balance_tolerance", "momentum balance check: relative error allowed"},
    {"sample.base_top", "top of the base spheres [d]; the slip layer starts here"},
    {"sample.bulk.lower_fraction",
     "bulk region: not below this fraction of the free surface height"},
    {"sample.bulk.upper_fraction",
     "bulk region: not above this fraction of the free surface height"},
    {"sample.bulk.margin", "bulk region: kept this far inside the plateau of φ [d]"},
    {"sample.bulk.plateau_fraction",
     "the plateau: the bins with φ at least this fraction of its median"},
    {"sample.bulk.surface_fraction",
     "the free surface: where φ falls to this fraction of the plateau"},
    {"sample.settled_height", "set by the pipeline from the settle, for h_bulk"},
    {"sample.settled_phi", "set by the pipeline from the settle, for h_bulk"},
    {"sample.shear_rate_half_window",
     "bins on each side of the quadratic fit giving the shear rate"},
    {"sample.slip_layer_thickness", "layer above the base that gives the slip velocity [d]"},
    {"sample.spectrum_max_frequency", "highest frequency of the stored spectra [√(g/d)]"},
    {"sample.steady.relative_tolerance", "a trend below this fraction is steady"},
    {"sample.steady.significance", "a trend counts only beyond this many standard errors too"},
    {"sample.steady.tail_fraction", "the last fraction of the run judged for a plateau"},
    {"sample.steady.arrest_fraction",
     "arrested below this fraction of the run's largest smoothed KE"},
    {"sample.steady.arrest_floor", "arrested when KE per grain falls below this [m g d]"},
};

struct Row {
  std::string key;
  std::string default_value;  // "" where the code has none to show
  bool required = false;
};

void flatten(const json& value, const std::string& prefix, std::vector<Row>& rows) {
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, item] : value.items()) flatten(item, prefix + "." + key, rows);
    return;
  }
  rows.push_back({prefix, value.dump(), false});
}

// Marks the keys of `minimal` (leaves) whose absence `read` refuses.
void mark_required(const json& minimal, const std::string& prefix, json::json_pointer pointer,
                   const std::function<void(const json&)>& read, std::vector<Row>& rows) {
  const json& here = minimal.at(pointer);
  if (here.is_object()) {
    for (const auto& [key, item] : here.items()) {
      mark_required(minimal, prefix + "." + key, pointer / key, read, rows);
    }
    return;
  }
  json without = minimal;
  without.at(pointer.parent_pointer()).erase(pointer.back());
  try {
    read(without);
  } catch (const std::exception&) {
    for (Row& row : rows) {
      if (row.key == prefix) row.required = true;
    }
  }
}

// The keys a workflow parser accepts in one object, as its refusal of an unknown key names them.
std::vector<std::string> known_keys(json document, const json::json_pointer& object) {
  document.at(object)["zz_unknown_key"] = 1;
  try {
    parse_workflow(document, "probe");
  } catch (const std::exception& error) {
    static const std::regex kKnown("known keys here: ([^)]*)\\)");
    std::smatch match;
    const std::string message = error.what();
    if (std::regex_search(message, match, kKnown)) {
      std::vector<std::string> keys;
      std::stringstream list(match[1].str());
      for (std::string key; std::getline(list, key, ',');) {
        keys.push_back(key.substr(key.find_first_not_of(' ')));
      }
      return keys;
    }
    throw std::runtime_error("probe of " + object.to_string() + ": " + message);
  }
  throw std::runtime_error("probe of " + object.to_string() + ": an unknown key was accepted");
}

std::vector<Row> workflow_rows() {
  const json document = {
      {"name", "probe"},
      {"studies", {{{"vary", {{"flow.theta_deg", {26}}}}}}},
      {"fits", {{{"name", "all"}}}},
      {"predictions", {{{"laws", "patro2024"}, {"theta_deg", 26}}}},
      {"report", json::object()},
      {"slurm", json::object()}};
  std::vector<Row> rows;
  const std::pair<const char*, const char*> objects[] = {{"", ""},
                                                         {"/studies/0", "studies[]."},
                                                         {"/fits/0", "fits[]."},
                                                         {"/predictions/0", "predictions[]."},
                                                         {"/report", "report."},
                                                         {"/slurm", "slurm."}};
  for (const auto& [pointer, prefix] : objects) {
    for (const std::string& key : known_keys(document, json::json_pointer(pointer))) {
      rows.push_back({prefix + key, "", false});
    }
  }
  // Required: the keys of the probe document whose absence the parser refuses.
  for (Row& row : rows) {
    std::string path = row.key;
    for (const auto& [list, first] : {std::pair{"studies[].", "studies/0/"},
                                      std::pair{"fits[].", "fits/0/"},
                                      std::pair{"predictions[].", "predictions/0/"}}) {
      if (path.starts_with(list)) path = first + path.substr(std::string(list).size());
    }
    std::replace(path.begin(), path.end(), '.', '/');
    const json::json_pointer pointer("/" + path);
    if (!document.contains(pointer)) continue;
    json without = document;
    without.at(pointer.parent_pointer()).erase(pointer.back());
    try {
      parse_workflow(without, "probe");
    } catch (const InputError&) {
      row.required = true;
    }
  }
  return rows;
}

std::vector<Row> scene_rows() {
  const json minimal = {{"box_x", 10},
                        {"box_z", 10},
                        {"particle_count", 1000},
                        {"contact", {{"young_modulus", 1.0e5}, {"restitution", 0.5},
                                     {"friction", 0.5}}}};
  std::vector<Row> rows;
  flatten(dem::SceneConfig::from_json(minimal).to_json(), "scene", rows);
  mark_required(minimal, "scene", json::json_pointer(""),
                [](const json& j) { dem::SceneConfig::from_json(j); }, rows);
  return rows;
}

std::vector<Row> flow_rows() {
  const json minimal = {{"theta_deg", 26}, {"duration", 100}};
  std::vector<Row> rows;
  flatten(dem::FlowConfig::from_json(minimal).to_json(), "flow", rows);
  mark_required(minimal, "flow", json::json_pointer(""),
                [](const json& j) { dem::FlowConfig::from_json(j); }, rows);
  flatten({{"measure", MeasureSettings{}.to_json()},
           {"vtk", VtkSettings{}.to_json()},
           {"target_error_I", StopSettings{}.target_error_I}},
          "flow", rows);
  return rows;
}

std::vector<Row> sample_rows() {
  std::vector<Row> rows;
  flatten(json(sample::SampleConfig{}), "sample", rows);
  return rows;
}

std::vector<Row> fit_option_rows() {
  std::vector<Row> rows;
  flatten(json(fit::FitOptions{}), "fits[].options", rows);
  return rows;
}

std::string table(const std::vector<Row>& rows, std::vector<std::string>& missing) {
  std::ostringstream out;
  out << "| key | default | meaning |\n|---|---|---|\n";
  for (const Row& row : rows) {
    const auto meaning = kMeanings.find(row.key);
    if (meaning == kMeanings.end() && !row.key.starts_with("fits[].options.")) {
      missing.push_back(row.key);
    }
    std::string shown = row.required ? "**required**" : row.default_value;
    if (shown.empty()) shown = "—";
    // The fit's options are fit/'s (its FitOptions); rheology.md says what each does.
    const std::string text = meaning != kMeanings.end() ? meaning->second
                                                        : "see [rheology.md](rheology.md)";
    out << "| `" << row.key << "` | " << (row.required || shown == "—" ? shown : "`" + shown + "`")
        << " | " << text << " |\n";
  }
  return out.str();
}

std::string reference(std::vector<std::string>& problems) {
  std::vector<std::string> missing;
  const std::vector<Row> sections[] = {workflow_rows(), scene_rows(), flow_rows(), sample_rows(),
                                       fit_option_rows()};
  std::ostringstream out;
  out << "# Workflow keys\n\n"
         "<!-- Generated by `build/bin/workflow_fields > docs/workflow-fields.md` from the code "
         "that validates the keys (tests/pipeline/workflow_fields.cpp); the test "
         "`docs_workflow_fields_test` fails when this file is stale. Do not edit by hand. -->\n\n"
         "Every key a workflow file takes, with its default (the value of its canonical config "
         "when the key is left out) or **required**. How to use them: "
         "[your-study.md](your-study.md); the workflow's structure: "
         "[workflows.md](workflows.md). Paths are dotted; a study's `set`, `vary` and `cases` "
         "name them the same way (`scene.contact.friction`). Units: [units.md](units.md). A "
         "value out of its bounds is refused with the bound named.\n\n"
         "## The workflow\n\n"
      << table(sections[0], missing)
      << "\n## `scene`: the settled bed\n\n"
         "The canonical form holds `contact.young_modulus` in the engine's units; a workflow "
         "may give `contact.young_modulus_pa` instead, and `time_step.dt` instead of "
         "`dt_fraction`.\n\n"
      << table(sections[1], missing) << "\n## `flow`: the flow on the incline\n\n"
      << table(sections[2], missing) << "\n## `sample`: the analysis of a flow\n\n"
      << table(sections[3], missing)
      << "\n## `fits[].options`: the global fit\n\n"
         "The fit's options ([rheology.md](rheology.md)).\n\n"
      << table(sections[4], missing);
  for (const auto& key : missing) problems.push_back(key + ": no meaning in kMeanings");
  for (const auto& [key, meaning] : kMeanings) {
    bool used = false;
    for (const auto& rows : sections) {
      for (const Row& row : rows) used = used || row.key == key;
    }
    if (!used) problems.push_back(key + ": in kMeanings but no longer a key");
  }
  return out.str();
}

}  // namespace
}  // namespace chuteflow::pipeline

int main(int argc, char** argv) {
  std::vector<std::string> problems;
  std::string text;
  try {
    text = chuteflow::pipeline::reference(problems);
  } catch (const std::exception& error) {
    std::cerr << "workflow_fields: " << error.what() << "\n";
    return 1;
  }
  for (const auto& problem : problems) std::cerr << "workflow_fields: " << problem << "\n";
  if (argc == 3 && std::string(argv[1]) == "--check") {
    std::ifstream in(argv[2]);
    std::stringstream file;
    file << in.rdbuf();
    if (file.str() != text) {
      std::cerr << "workflow_fields: " << argv[2]
                << " is stale: regenerate it with build/bin/workflow_fields > " << argv[2] << "\n";
      return 1;
    }
    return problems.empty() ? 0 : 1;
  }
  if (argc != 1) {
    std::cerr << "usage: workflow_fields [--check FILE]\n";
    return 2;
  }
  std::cout << text;
  return problems.empty() ? 0 : 1;
}
