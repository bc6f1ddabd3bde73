// The command lines of the stage executables (settle, flow, sample, fit, predict): CLI11
// parsing, the stage's own options from the registry, building the stage request from flags or a
// --request file, opening the catalog (or a shard on a cluster), running the stage and turning
// errors into messages and exit codes (pipeline/exit_codes.h).
#pragma once

#include "pipeline/exit_codes.h"

#include <string>
#include <string_view>

namespace chuteflow::pipeline {

/// What `--version` prints: "chuteflow 0.1.0 (engine 0.1.0+dem.8)".
std::string version_text();

/// The main of the stage executable `name` (a registry name with options of its own).
int stage_main(std::string_view name, int argc, char** argv);

}  // namespace chuteflow::pipeline
