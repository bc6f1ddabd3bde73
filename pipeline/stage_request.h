// A stage request: what one stage execution is asked to compute, as a value type with a JSON
// form that the runner writes and the stage executables read (`flow --request node.json`).
//
//   {"stage": "flow", "label": "theta_deg=26", "config": {...},
//    "inputs": {"settled": [<settle request>]}}
//
// Inputs are named by role; each role holds the upstream requests whose executions it consumes
// (one for flow and sample, the sampled runs for fit, the fit for predict). Requests nest, so a
// request names its whole provenance and can be resolved against any catalog.
#pragma once

#include "pipeline/stage_kind.h"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::pipeline {

struct StageRequest {
  StageKind stage{};  // value-initialized: the first stage, settle
  std::string label;  // human-readable, not part of the identity
  nlohmann::json config = nlohmann::json::object();
  std::map<std::string, std::vector<StageRequest>> inputs;

  nlohmann::json to_json() const;
  /// Throws InputError naming the field (`where` prefixes the path).
  static StageRequest from_json(const nlohmann::json& json, const std::string& where = "request");

  /// "flow theta_deg=26"
  std::string title() const;

  /// The requests under this stage's input role (the registry's input_role: "settled" for a
  /// flow, "flow" for a sample, "runs" for a fit, "laws" for a predict); the const form throws
  /// InputError when the request has none.
  std::vector<StageRequest>& upstream();
  const std::vector<StageRequest>& upstream() const;
};

/// Flattened differences between two configs: "theta_deg 24 -> 26", "contact.friction added".
std::vector<std::string> config_differences(const nlohmann::json& before,
                                            const nlohmann::json& after);

}  // namespace chuteflow::pipeline
