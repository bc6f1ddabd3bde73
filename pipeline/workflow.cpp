#include "pipeline/workflow.h"

#include "pipeline/errors.h"

#include "core/config_reader.h"
#include "dem/scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace chuteflow::pipeline {

namespace {

// Ranges are at most this long: a longer sweep is almost certainly a typo in `step`.
constexpr double kMaxRangeValues = 10000;

/// A range value rounded to 12 significant digits, so that 22 + 3 * 0.1 hashes the same as 22.3.
double rounded(double value) {
  if (value == 0.0) return 0.0;
  const double scale = std::pow(10.0, 11 - std::floor(std::log10(std::abs(value))));
  return std::round(value * scale) / scale;
}

nlohmann::json::json_pointer pointer_of(const std::string& dotted) {
  std::string pointer;
  std::istringstream parts(dotted);
  for (std::string part; std::getline(parts, part, '.');) pointer += "/" + part;
  return nlohmann::json::json_pointer(pointer);
}

std::string shown_text(const std::string& text);

/// Checks a dotted override path "scene.a.b" and returns its root ("scene", "flow", "sample").
/// Each segment is a config key (letters, digits, '_'): no JSON-pointer syntax ('/', '~').
std::string check_override_path(const std::string& dotted, const std::string& where) {
  static const std::set<std::string> kRoots = {"scene", "flow", "sample"};
  const std::size_t dot = dotted.find('.');
  const std::string root = dotted.substr(0, dot);
  const bool plain = dotted.find_first_not_of(
                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.") ==
                     std::string::npos;
  if (dot == std::string::npos || dot + 1 == dotted.size() || !kRoots.contains(root) ||
      dotted.find("..") != std::string::npos || dotted.back() == '.' || !plain) {
    throw InputError(where + ": key \"" + shown_text(dotted) +
                        "\" must be a dotted path of config keys (letters, digits, _) starting "
                        "with scene., flow. or sample.");
  }
  return root;
}

/// A string as a message quotes it: at most 80 characters.
std::string shown_text(const std::string& text) {
  return text.size() <= 80 ? text : text.substr(0, 80) + "...";
}

// Plans larger than this are refused: a typo (a list pasted twice, a step of 0.0001), not a
// study; each scene is at least a settle, a flow and a sample.
constexpr double kMaxScenes = 10000;

nlohmann::json parse_overrides(const nlohmann::json& object, const std::string& where) {
  core::ConfigReader fields(object, where);
  for (const auto& [key, value] : object.items()) {
    check_override_path(key, fields.field_path(key));
    if (value.is_null()) core::fail_field(fields.field_path(key), value, "must not be null");
  }
  return object;
}

Study parse_study(const nlohmann::json& object, const std::string& where, std::size_t index) {
  core::ConfigReader fields(object, where);
  Study study;
  study.name = fields.string("name", "study" + std::to_string(index));
  study.set = parse_overrides(fields.object("set"), fields.field_path("set"));
  const nlohmann::json vary = fields.object("vary");
  for (const auto& [key, spec] : vary.items()) {
    const std::string axis_path = fields.field_path("vary") + "." + key;
    check_override_path(key, axis_path);
    if (!spec.is_array() && !spec.is_object()) {
      core::fail_field(axis_path, spec,
                       "must be a list of values or a range {from, to, step} (a single value "
                       "belongs in the study's \"set\")");
    }
    study.vary.push_back({key, expand_values(spec, axis_path)});
  }
  if (const nlohmann::json* cases = fields.optional("cases")) {
    if (!cases->is_array() || cases->empty()) {
      core::fail_field(fields.field_path("cases"), *cases, "must be a non-empty list of objects");
    }
    for (std::size_t i = 0; i < cases->size(); ++i) {
      study.cases.push_back(
          parse_overrides((*cases)[i], core::index_path(fields.field_path("cases"), i)));
    }
  }
  fields.reject_unknown();
  return study;
}

std::vector<StageKind> parse_scene_stages(core::ConfigReader& fields) {
  const std::vector<std::string> names = fields.strings("stages", {"settle", "flow", "sample"});
  const std::vector<StageKind> chain = {StageKind::settle, StageKind::flow, StageKind::sample};
  std::vector<StageKind> stages;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string where = core::index_path(fields.field_path("stages"), i);
    if (i >= chain.size() || parse_stage(names[i]) != chain[i]) {
      core::fail_field(where, names[i],
                        "per-scene stages must be a prefix of [\"settle\", \"flow\", \"sample\"] "
                        "(fit, predict and report have their own sections)");
    }
    stages.push_back(chain[i]);
  }
  return stages;
}

FitSpec parse_fit(const nlohmann::json& object, const std::string& where, std::size_t index) {
  static const std::set<std::string> kModels = {"mk", "jfp"};
  core::ConfigReader fields(object, where);
  FitSpec fit;
  fit.name = fields.string("name", "fit" + std::to_string(index));
  fit.where = fields.string("where", "");
  fit.models = fields.strings("models", {"mk"});
  if (fit.models.empty()) {
    core::fail_field(fields.field_path("models"), object.at("models"), "must name a model");
  }
  for (std::size_t i = 0; i < fit.models.size(); ++i) {
    if (!kModels.contains(fit.models[i])) {
      core::fail_field(core::index_path(fields.field_path("models"), i), fit.models[i],
                        "must be one of \"mk\", \"jfp\"");
    }
  }
  fit.method = fields.string("method", fit.method);
  if (fit.method != "auto" && fit.method != "points" && fit.method != "profiles") {
    core::fail_field(fields.field_path("method"), fit.method,
                      "must be one of \"points\", \"profiles\", \"auto\"");
  }
  fit.options = fields.object("options");
  fields.reject_unknown();
  return fit;
}

PredictSpec parse_prediction(const nlohmann::json& object, const std::string& where,
                             const std::vector<FitSpec>& fits) {
  core::ConfigReader fields(object, where);
  PredictSpec prediction;
  prediction.laws = fields.required_string("laws");
  if (prediction.laws != "patro2024") {
    const std::size_t slash = prediction.laws.find('/');
    const std::string fit_name = prediction.laws.substr(0, slash);
    const std::string model = slash == std::string::npos ? "" : prediction.laws.substr(slash + 1);
    bool found = false;
    for (const FitSpec& fit : fits) {
      if (fit.name != fit_name) continue;
      for (const std::string& fitted : fit.models) found = found || fitted == model;
    }
    if (!found) {
      core::fail_field(fields.field_path("laws"), prediction.laws,
                        "must be \"patro2024\" or \"<fit name>/<model>\" naming a fit of this "
                        "workflow and one of its models");
    }
  }
  const std::string theta_path = fields.field_path("theta_deg");
  const nlohmann::json& theta_spec = fields.required("theta_deg");
  const std::vector<nlohmann::json> angles = expand_values(theta_spec, theta_path);
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const nlohmann::json& value = angles[i];
    if (!value.is_number() || value.get<double>() <= 0.0 ||
        value.get<double>() >= dem::kMaxThetaDeg) {
      // A range's first or last value is its "from" or "to".
      const std::string path = theta_spec.is_array() ? core::index_path(theta_path, i)
                               : !theta_spec.is_object() ? theta_path
                               : i == 0                  ? theta_path + ".from"
                                                         : theta_path + ".to";
      core::fail_field(path, value, "must satisfy 0 < theta_deg < 90");
    }
    prediction.theta_deg.push_back(value.get<double>());
  }
  prediction.options = fields.object("options");
  fields.reject_unknown();
  return prediction;
}

SlurmSpec parse_slurm(const nlohmann::json& object, const std::string& where) {
  core::ConfigReader fields(object, where);
  SlurmSpec slurm;
  slurm.partition = fields.string("partition", "");
  slurm.account = fields.string("account", "");
  slurm.time_limit = fields.string("time_limit", "");
  slurm.extra = fields.strings("extra", {});
  slurm.arrays = fields.boolean("arrays", true);
  fields.reject_unknown();
  return slurm;
}

void apply_overrides(Scene& scene, const nlohmann::json& overrides) {
  nlohmann::json configs = {{"scene", scene.scene}, {"flow", scene.flow}, {"sample", scene.sample}};
  for (const auto& [path, value] : overrides.items()) {
    // Every segment but the last must be an object (or absent): "scene.box_x.foo" cannot set a
    // key inside the number box_x.
    const nlohmann::json::json_pointer full = pointer_of(path);
    for (nlohmann::json::json_pointer parent = full.parent_pointer(); !parent.empty();
         parent = parent.parent_pointer()) {
      if (configs.contains(parent) && !configs.at(parent).is_object()) {
        std::string dotted = parent.to_string().substr(1);
        std::replace(dotted.begin(), dotted.end(), '/', '.');
        throw InputError("key \"" + path + "\": " + dotted + " holds " +
                            core::show(configs.at(parent)) + ", not an object");
      }
    }
    configs[full] = value;
  }
  scene.scene = configs["scene"];
  scene.flow = configs["flow"];
  scene.sample = configs["sample"];
}

/// "theta_deg=26 particles=8000": the last path segment of each varied key, unless two varied
/// keys share it, then the whole path.
std::string label_of(const nlohmann::json& parameters, const std::vector<std::string>& roots) {
  std::multiset<std::string> leaves;
  auto leaf = [](const std::string& path) { return path.substr(path.rfind('.') + 1); };
  for (const auto& [path, value] : parameters.items()) leaves.insert(leaf(path));
  std::string label;
  for (const auto& [path, value] : parameters.items()) {
    const std::string root = path.substr(0, path.find('.'));
    if (std::find(roots.begin(), roots.end(), root) == roots.end()) continue;
    if (!label.empty()) label += " ";
    const std::string name = leaves.count(leaf(path)) > 1 ? path : leaf(path);
    label += name + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  }
  return label.empty() ? "base" : label;
}

/// A workflow's name names its folder beside the catalog (`<catalog>.runs/<name>`) and its default
/// report folder: a plain file name.
void check_name(const std::string& name) {
  const bool plain =
      !name.empty() && name.size() <= 100 && name.front() != '.' && name.front() != '-' &&
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") ==
          std::string::npos;
  if (!plain) {
    core::fail_field("name", name,
                      "must be 1 to 100 letters, digits, '_', '-' or '.', not starting with '.' "
                      "or '-' (it names the workflow's folders)");
  }
}

/// The report folder stays where it is given: no ".." may lead it outside.
void check_output_folder(const std::string& output) {
  const std::filesystem::path path(output);
  const bool climbs =
      std::any_of(path.begin(), path.end(), [](const auto& part) { return part == ".."; });
  if (output.empty() || climbs || output.find('\0') != std::string::npos) {
    core::fail_field("report.output", output,
                      "must be a folder path without \"..\" (the report is written there)");
  }
}

}  // namespace

std::vector<nlohmann::json> expand_values(const nlohmann::json& spec, const std::string& path) {
  if (spec.is_array()) {
    if (spec.empty()) core::fail_field(path, spec, "must list at least one value");
    if (static_cast<double>(spec.size()) > kMaxRangeValues) {
      core::fail_field(path, spec,
                        "lists " + std::to_string(spec.size()) + " values, more than 10000");
    }
    std::vector<nlohmann::json> values;
    for (std::size_t i = 0; i < spec.size(); ++i) {
      if (spec[i].is_null()) core::fail_field(core::index_path(path, i), spec[i], "must not be null");
      values.push_back(spec[i]);
    }
    return values;
  }
  if (spec.is_object()) {
    core::ConfigReader fields(spec, path);
    const double from = fields.number("from", 0.0, -1e300, 1e300);
    const double to = fields.number("to", 0.0, -1e300, 1e300);
    fields.required("from");
    fields.required("to");
    const double step = fields.number("step", 1.0, -1e300, 1e300);
    fields.reject_unknown();
    if (!(step > 0.0)) core::fail_field(fields.field_path("step"), spec.at("step"), "must be > 0");
    if (to < from) core::fail_field(fields.field_path("to"), spec.at("to"), "must be >= from");
    const double count = std::floor((to - from) / step + 1e-9) + 1.0;
    if (count > kMaxRangeValues) {
      core::fail_field(fields.field_path("step"), spec.at("step"),
                        "gives more than 10000 values between from and to");
    }
    const bool integral = from == std::floor(from) && step == std::floor(step);
    std::vector<nlohmann::json> values;
    for (int i = 0; i < static_cast<int>(count); ++i) {
      const double value = rounded(from + i * step);
      if (integral) {
        values.emplace_back(static_cast<long long>(value));
      } else {
        values.emplace_back(value);
      }
    }
    return values;
  }
  if (spec.is_null()) core::fail_field(path, spec, "must not be null");
  return {spec};
}

Workflow parse_workflow(const nlohmann::json& document, const std::string& source) {
  try {
    core::ConfigReader fields(document, "");
    Workflow workflow;
    workflow.name = fields.required_string("name");
    check_name(workflow.name);
    workflow.description = fields.string("description", "");
    workflow.scene = fields.object("scene");
    workflow.flow = fields.object("flow");
    workflow.sample = fields.object("sample");
    const nlohmann::json& studies = fields.required("studies");
    if (!studies.is_array() || studies.empty()) {
      core::fail_field("studies", studies, "must be a non-empty list of studies");
    }
    double scenes = 0.0;
    for (std::size_t i = 0; i < studies.size(); ++i) {
      workflow.studies.push_back(parse_study(studies[i], core::index_path("studies", i), i));
      const Study& study = workflow.studies.back();
      double product = static_cast<double>(std::max<std::size_t>(1, study.cases.size()));
      for (const SweepAxis& axis : study.vary) product *= static_cast<double>(axis.values.size());
      scenes += product;
      if (scenes > kMaxScenes) {
        const std::string count = scenes > 1e15
                                      ? std::string("over 1e15")
                                      : std::to_string(static_cast<long long>(scenes));
        throw InputError(core::index_path("studies", i) + ": the studies give " + count +
                            " scenes, more than 10000 (each one a settle, a flow and a sample)");
      }
    }
    workflow.stages = parse_scene_stages(fields);
    if (const nlohmann::json* fits = fields.optional("fits")) {
      if (!fits->is_array()) core::fail_field("fits", *fits, "must be a list of fits");
      std::set<std::string> names;
      for (std::size_t i = 0; i < fits->size(); ++i) {
        FitSpec fit = parse_fit((*fits)[i], core::index_path("fits", i), i);
        if (!names.insert(fit.name).second) {
          core::fail_field(core::index_path("fits", i) + ".name", fit.name, "must be unique");
        }
        workflow.fits.push_back(std::move(fit));
      }
      const bool samples = workflow.stages.size() == 3;
      if (!workflow.fits.empty() && !samples) {
        core::fail_field("fits", *fits, "needs \"sample\" among the stages");
      }
    }
    if (const nlohmann::json* predictions = fields.optional("predictions")) {
      if (!predictions->is_array()) {
        core::fail_field("predictions", *predictions, "must be a list of predictions");
      }
      for (std::size_t i = 0; i < predictions->size(); ++i) {
        workflow.predictions.push_back(
            parse_prediction((*predictions)[i], core::index_path("predictions", i), workflow.fits));
      }
    }
    const nlohmann::json report_json = fields.object("report");
    core::ConfigReader report(report_json, "report");
    workflow.report.enabled = report.boolean("enabled", true);
    workflow.report.output = report.string("output", "report/" + workflow.name);
    check_output_folder(workflow.report.output);
    report.reject_unknown();
    workflow.slurm = parse_slurm(fields.object("slurm"), "slurm");
    fields.reject_unknown();
    expand_scenes(workflow);  // every study's keys can be set (a key inside a number cannot)
    return workflow;
  } catch (const InputError& error) {
    throw InputError(source + ": " + error.what());
  }
}

Workflow load_workflow(const std::filesystem::path& file) {
  return parse_workflow(core::read_document(file, ""), file.string());
}

std::vector<Scene> expand_scenes(const Workflow& workflow) {
  std::vector<Scene> scenes;
  std::set<std::string> seen;
  for (const Study& study : workflow.studies) {
    // Odometer over the vary axes, then over the cases.
    std::vector<std::size_t> digit(study.vary.size(), 0);
    const std::size_t case_count = std::max<std::size_t>(1, study.cases.size());
    for (bool more = true; more;) {
      for (std::size_t c = 0; c < case_count; ++c) {
        Scene scene;
        scene.study = study.name;
        scene.scene = workflow.scene;
        scene.flow = workflow.flow;
        scene.sample = workflow.sample;
        apply_overrides(scene, study.set);
        for (std::size_t a = 0; a < study.vary.size(); ++a) {
          scene.parameters[study.vary[a].path] = study.vary[a].values[digit[a]];
        }
        if (!study.cases.empty()) {
          for (const auto& [path, value] : study.cases[c].items()) scene.parameters[path] = value;
        }
        apply_overrides(scene, scene.parameters);
        // Labels name the study's `set` values too: two studies that differ only there (e.g.
        // two layer heights) must not print the same titles.
        nlohmann::json named = study.set;
        for (const auto& [path, value] : scene.parameters.items()) named[path] = value;
        scene.label = label_of(named, {"scene", "flow", "sample"});
        scene.scene_label = label_of(named, {"scene"});
        scene.flow_label = label_of(named, {"scene", "flow"});
        const std::string identity = nlohmann::json{scene.scene, scene.flow, scene.sample}.dump();
        if (seen.insert(identity).second) scenes.push_back(std::move(scene));
      }
      more = false;
      for (std::size_t a = study.vary.size(); a-- > 0;) {
        if (++digit[a] < study.vary[a].values.size()) {
          more = true;
          break;
        }
        digit[a] = 0;
      }
    }
  }
  return scenes;
}

}  // namespace chuteflow::pipeline
