// The stage registry: one declaration per stage, all of them in one table (stage_registry.cpp),
// as the LAMMPS GRANULAR package declares its sub-models in one table. A declaration holds the
// stage's name and input role, how its config is parsed (once, into a typed value) and made
// canonical, its command-line options, the function that runs it and its policies. The planner,
// the resolver, the runner and the stage executables ask the registry; none of them switches on
// a stage. docs/architecture.md has the recipe for adding a stage.
#pragma once

#include "pipeline/stage_kind.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <span>
#include <string_view>

namespace CLI {
class App;
}

namespace chuteflow::db {
struct StageOutputs;
}

namespace chuteflow::pipeline {

class CatalogStack;
struct ParsedConfig;
struct Resolution;
struct StageFlags;
struct StageRequest;
struct StageWork;

/// Which recorded outcomes of its inputs a stage takes (input_usable).
enum class InputPolicy {
  kDone,            // only `done` inputs
  kDoneOrUnstable,  // also an unstable input, whose angle it records as unstable
  kGathered,        // every input with a recorded outcome; blocked inputs are left out
};

/// On a cluster (shards), where a stage reads its inputs from.
enum class MergePolicy {
  kReadsShards,  // from its inputs' shards (--read-catalog), submitted as a dependent job
  kAfterMerge,   // from the main catalog, submitted once its inputs' shards are merged into it
};

struct StageDeclaration {
  StageKind kind{};
  std::string_view name = {};        // the catalog's and the command lines' name
  std::string_view input_role = {};  // the role its inputs are named by in a request; "": none
  std::optional<StageKind> upstream = {};  // the stage whose executions the role holds
  std::string_view command = {};     // the executable (and subcommand) that runs it, in bin/
  std::string_view description = {};  // the stage executable's --help
  bool runs_simulation = false;
  bool records_scene = false;    // its execution is recorded with its config's scene hash
  bool creates_catalog = false;  // the stage executable creates a missing catalog
  bool runs_after_failed_inputs = false;  // it runs (on whatever finished) when an input failed
  bool selects_runs = false;  // its config's "where" picks its inputs among the runs (RunSelector)
  InputPolicy input_policy = InputPolicy::kDone;
  MergePolicy merge_policy = MergePolicy::kReadsShards;
  std::string_view printed_artifact = {};  // the output artifact `--json` prints; "": none

  /// Parses and validates a request's config into the stage's typed config and its canonical
  /// JSON (what the key hashes); throws the owning library's bad-input error naming the field.
  ParsedConfig (*parse_config)(const nlohmann::json& config) = nullptr;
  /// Checks the resolved inputs before anything is recorded (bad input, not a failed run);
  /// nullptr when any resolved inputs will do.
  void (*check_inputs)(const StageRequest& request, const Resolution& resolution) = nullptr;
  std::string_view example = {};  // one command line, the last line of its --help
  /// The stage executable's own options and how they make a request; nullptr: no executable of
  /// its own (the report is `chuteflow report`).
  void (*add_options)(CLI::App& app, StageFlags& flags) = nullptr;
  void (*complete_request)(const StageDeclaration& self, const StageFlags& flags,
                           const CatalogStack& catalogs, StageRequest& request) = nullptr;
  /// Computes the stage's outputs; nullptr when it is not run by run_stage (the report).
  db::StageOutputs (*run)(const StageWork& work) = nullptr;
};

/// Every stage, in pipeline order.
std::span<const StageDeclaration> stage_registry();
const StageDeclaration& declaration_of(StageKind stage);
/// nullptr when no stage has that name.
const StageDeclaration* find_stage(std::string_view name);

/// The stage's typed config and canonical JSON (declaration_of(stage).parse_config).
ParsedConfig parse_stage_config(StageKind stage, const nlohmann::json& config);
/// The canonical JSON alone.
nlohmann::json canonical_stage_config(StageKind stage, const nlohmann::json& config);

}  // namespace chuteflow::pipeline
