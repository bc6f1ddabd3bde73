// The stages a workflow is made of. What each stage is (its name, input role, config, options,
// body, policies) is declared once, in the registry (pipeline/stage_registry.h).
#pragma once

#include <optional>
#include <string_view>

namespace chuteflow::pipeline {

enum class StageKind { settle, flow, sample, fit, predict, report };

/// The registry name ("settle", "flow", ...), also the stage executable's name.
std::string_view stage_name(StageKind stage);
std::optional<StageKind> parse_stage(std::string_view name);

}  // namespace chuteflow::pipeline
