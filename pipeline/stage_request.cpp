#include "pipeline/stage_request.h"

#include "pipeline/errors.h"
#include "pipeline/stage_registry.h"

#include "core/config_reader.h"

namespace chuteflow::pipeline {

namespace {

std::string input_role(StageKind stage) { return std::string(declaration_of(stage).input_role); }

}  // namespace

nlohmann::json StageRequest::to_json() const {
  nlohmann::json inputs_json = nlohmann::json::object();
  for (const auto& [role, requests] : inputs) {
    nlohmann::json list = nlohmann::json::array();
    for (const StageRequest& request : requests) list.push_back(request.to_json());
    inputs_json[role] = std::move(list);
  }
  return {{"stage", stage_name(stage)}, {"label", label}, {"config", config},
          {"inputs", std::move(inputs_json)}};
}

std::vector<StageRequest>& StageRequest::upstream() {
  return inputs[input_role(stage)];
}

const std::vector<StageRequest>& StageRequest::upstream() const {
  const auto it = inputs.find(input_role(stage));
  if (it == inputs.end()) {
    throw InputError(title() + ": the request has no '" + input_role(stage) + "' inputs");
  }
  return it->second;
}

StageRequest StageRequest::from_json(const nlohmann::json& json, const std::string& where) {
  core::ConfigReader fields(json, where);
  StageRequest request;
  const std::string stage = fields.required_string("stage");
  const auto kind = parse_stage(stage);
  if (!kind) core::fail_field(fields.field_path("stage"), stage, "must name a stage");
  request.stage = *kind;
  request.label = fields.string("label", "");
  request.config = fields.object("config");
  const nlohmann::json inputs = fields.object("inputs");
  for (const auto& [role, list] : inputs.items()) {
    const std::string path = fields.field_path("inputs") + "." + role;
    if (!list.is_array()) core::fail_field(path, list, "must be a list of requests");
    for (std::size_t i = 0; i < list.size(); ++i) {
      request.inputs[role].push_back(
          from_json(list[i], core::index_path(path, i)));
    }
  }
  fields.reject_unknown();
  return request;
}

std::string StageRequest::title() const {
  return label.empty() ? std::string(stage_name(stage))
                       : std::string(stage_name(stage)) + " " + label;
}

namespace {

void flatten(const nlohmann::json& value, const std::string& path,
             std::map<std::string, nlohmann::json>& out) {
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, item] : value.items()) {
      flatten(item, path.empty() ? key : path + "." + key, out);
    }
  } else {
    out[path] = value;
  }
}

}  // namespace

std::vector<std::string> config_differences(const nlohmann::json& before,
                                            const nlohmann::json& after) {
  std::map<std::string, nlohmann::json> old_fields;
  std::map<std::string, nlohmann::json> new_fields;
  flatten(before, "", old_fields);
  flatten(after, "", new_fields);
  std::vector<std::string> differences;
  for (const auto& [path, value] : new_fields) {
    auto it = old_fields.find(path);
    if (it == old_fields.end()) {
      differences.push_back(path + " added");
    } else if (it->second != value) {
      differences.push_back(path + " " + it->second.dump() + " -> " + value.dump());
    }
  }
  for (const auto& [path, value] : old_fields) {
    if (!new_fields.contains(path)) differences.push_back(path + " removed");
  }
  return differences;
}

}  // namespace chuteflow::pipeline
