// Resolution: what a stage request means against the catalogs. It computes the execution key
// (stage, canonical config, input hashes, engine version; db::ExecutionKey), and says whether
// the stage is up to date, already has a recorded outcome, must run (and why), or waits on an
// input that does not exist yet. The planner and the stages share it, so that `--dry-run` and
// the stage executables agree on every key.
//
// An input execution contributes its key hash followed by the hashes of its output artifacts
// (checkpoints excluded) in role order.
#pragma once

#include "pipeline/catalog_stack.h"
#include "pipeline/stage_request.h"

#include "db/records.h"

#include <nlohmann/json.hpp>

#include <any>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace chuteflow::pipeline {

/// A stage's config as parsed once, at the boundary: the stage's typed config (its type is the
/// registry's business: pipeline/stages/stage_configs.h) and the canonical form that is hashed
/// (validated, defaults filled, settings that do not change results removed).
struct ParsedConfig {
  std::any typed;
  nlohmann::json canonical;
};

/// Parses a stage's config; throws on invalid configs (the registry's parse_stage_config).
using ConfigParser = std::function<ParsedConfig(StageKind, const nlohmann::json&)>;

/// Picks, among the finished sampled runs, those a fit's `where` filter selects.
using RunSelector = std::function<std::vector<db::ExecutionId>(
    const db::Catalog& catalog, const std::string& where, const std::vector<db::ExecutionId>&)>;

enum class ResolutionState {
  kUpToDate,  // a `done` execution with this key exists
  kRecorded,  // an execution with this key ended unstable / accelerating / arrested: not rerun
  kToRun,     // no result with this key: it runs (reason says why)
  kWaiting,   // an input has no result yet: it runs after that input
  kBlocked,   // an input ended without the result this stage needs (e.g. an unstable flow)
};

std::string_view to_string(ResolutionState state);

struct InputExecution {
  std::string role;
  FoundExecution found;
};

struct Resolution {
  ResolutionState state = ResolutionState::kToRun;
  db::ExecutionKey key;  // complete unless kWaiting / kBlocked
  std::any config;       // the typed config (ParsedConfig::typed), set with the key
  std::string key_hash;
  std::optional<FoundExecution> existing;  // the execution found under key_hash, if any
  std::vector<InputExecution> inputs;      // the input executions (fit: the selected runs)
  std::string reason;
};

class Resolver {
 public:
  Resolver(const CatalogStack& catalogs, ConfigParser parse_config, RunSelector select_runs,
           std::string engine_version);

  /// Memoized by the request's JSON.
  const Resolution& resolve(const StageRequest& request);

 private:
  Resolution compute(const StageRequest& request);
  std::string why_not_in_catalog(const db::ExecutionKey& key, const std::string& key_hash) const;

  const CatalogStack& catalogs_;
  ConfigParser parse_config_;
  RunSelector select_runs_;
  std::string engine_version_;
  std::map<std::string, Resolution> memo_;
};

/// Whether a stage can take an input execution that ended with `status` (its InputPolicy): a
/// fit and the report take any recorded outcome, a sample also an unstable flow, every other
/// stage only `done`.
bool input_usable(StageKind consumer, db::Status status);

/// The first 12 hex digits of a key hash, for messages.
std::string short_hash(const std::string& hash);

}  // namespace chuteflow::pipeline
