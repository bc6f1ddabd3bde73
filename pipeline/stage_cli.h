// The command lines of the stage executables (settle, flow, sample, fit, predict): CLI11 parsing,
// building the stage request from flags or a --request file, opening the catalog (or a shard on
// a cluster), running the stage and turning errors into messages and exit codes.
//
// Exit codes: 0 done (or up to date), 4 unstable (the stage ran, or had run, and its result is
// recorded in the catalog with status `unstable` and the cause; like 0 it is a finished result,
// not rerun until the inputs change), 2 bad input (nothing written), 3 blocked (an input ended
// without the result this stage needs, e.g. an unstable settle; nothing written), 1 any other
// failure (the execution is marked failed). docs/workflows.md says what the executors make of
// them.
#pragma once

#include <string_view>

namespace chuteflow::pipeline {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitBlocked = 3;
inline constexpr int kExitUnstable = 4;

/// The main of the stage executable `name` (a registry name with options of its own).
int stage_main(std::string_view name, int argc, char** argv);

}  // namespace chuteflow::pipeline
