#include "pipeline/resolve.h"

#include "pipeline/stage_registry.h"

#include <algorithm>

namespace chuteflow::pipeline {

std::string_view to_string(ResolutionState state) {
  switch (state) {
    case ResolutionState::kUpToDate:
      return "up to date";
    case ResolutionState::kRecorded:
      return "recorded";
    case ResolutionState::kToRun:
      return "runs";
    case ResolutionState::kWaiting:
      return "runs after its inputs";
    case ResolutionState::kBlocked:
      return "blocked";
  }
  return "unknown";
}

std::string short_hash(const std::string& hash) {
  return hash.substr(0, 12) + "…";
}

Resolver::Resolver(const CatalogStack& catalogs, ConfigParser parse_config,
                   RunSelector select_runs, std::string engine_version)
    : catalogs_(catalogs),
      parse_config_(std::move(parse_config)),
      select_runs_(std::move(select_runs)),
      engine_version_(std::move(engine_version)) {}

const Resolution& Resolver::resolve(const StageRequest& request) {
  const std::string memo_key = request.to_json().dump();
  auto it = memo_.find(memo_key);
  if (it == memo_.end()) it = memo_.emplace(memo_key, compute(request)).first;
  return it->second;
}

namespace {

std::vector<std::string> contribution(const FoundExecution& input) {
  std::vector<std::string> hashes = {input.execution.key_hash};
  std::vector<db::OutputArtifact> artifacts = input.catalog->artifacts(input.execution.id);
  std::sort(artifacts.begin(), artifacts.end(),
            [](const auto& a, const auto& b) { return a.role < b.role; });
  for (const db::OutputArtifact& artifact : artifacts) {
    if (artifact.artifact.kind != "checkpoint") hashes.push_back(artifact.artifact.hash);
  }
  return hashes;
}

}  // namespace

bool input_usable(StageKind consumer, db::Status status) {
  switch (declaration_of(consumer).input_policy) {
    case InputPolicy::kGathered:
      return has_result(status);
    case InputPolicy::kDoneOrUnstable:
      return status == db::Status::kDone || status == db::Status::kUnstable;
    case InputPolicy::kDone:
      break;
  }
  return status == db::Status::kDone;
}

Resolution Resolver::compute(const StageRequest& request) {
  Resolution resolution;
  const StageDeclaration& stage = declaration_of(request.stage);
  const bool gathers = stage.input_policy == InputPolicy::kGathered;
  std::vector<InputExecution> candidates;
  for (const auto& [role, requests] : request.inputs) {
    for (const StageRequest& input : requests) {
      const Resolution& upstream = resolve(input);
      const bool has_outcome = upstream.state == ResolutionState::kUpToDate ||
                               upstream.state == ResolutionState::kRecorded;
      if (upstream.state == ResolutionState::kBlocked && gathers) continue;  // left out
      if (!has_outcome) {
        const bool blocked = upstream.state == ResolutionState::kBlocked;
        resolution.state = blocked ? ResolutionState::kBlocked : ResolutionState::kWaiting;
        resolution.reason =
            (blocked ? "input " : "waits on ") + input.title() + (blocked ? " is blocked" : "");
        return resolution;
      }
      const FoundExecution& found = *upstream.existing;
      if (!input_usable(request.stage, found.execution.status)) {
        resolution.state = ResolutionState::kBlocked;
        resolution.reason = "input " + input.title() + " ended " +
                            std::string(db::to_string(found.execution.status)) + ": " +
                            found.execution.message;
        return resolution;
      }
      candidates.push_back({role, found});
    }
  }

  if (stage.selects_runs) {
    // Each run's bulk row lives in the catalog that holds the run.
    const std::string where = request.config.value("where", "");
    std::map<const db::Catalog*, std::vector<db::ExecutionId>> by_catalog;
    for (const InputExecution& input : candidates) {
      by_catalog[input.found.catalog].push_back(input.found.execution.id);
    }
    std::map<const db::Catalog*, std::vector<db::ExecutionId>> selected;
    for (const auto& [catalog, ids] : by_catalog) {
      selected[catalog] = select_runs_(*catalog, where, ids);
    }
    for (const InputExecution& input : candidates) {
      const std::vector<db::ExecutionId>& chosen = selected[input.found.catalog];
      if (std::find(chosen.begin(), chosen.end(), input.found.execution.id) != chosen.end())
        resolution.inputs.push_back(input);
    }
    // The runs' order does not change the fit: sort by key so that the key does not depend on
    // the order of the workflow's scenes.
    std::sort(resolution.inputs.begin(), resolution.inputs.end(), [](const auto& a, const auto& b) {
      return a.found.execution.key_hash < b.found.execution.key_hash;
    });
  } else {
    resolution.inputs = std::move(candidates);
  }

  ParsedConfig parsed = parse_config_(request.stage, request.config);
  resolution.key.stage = std::string(stage.name);
  resolution.key.config = std::move(parsed.canonical);
  resolution.config = std::move(parsed.typed);
  resolution.key.engine_version = engine_version_;
  for (const InputExecution& input : resolution.inputs) {
    for (std::string& hash : contribution(input.found)) {
      resolution.key.input_hashes.push_back(std::move(hash));
    }
  }
  resolution.key_hash = resolution.key.key_hash();
  resolution.existing = catalogs_.find(resolution.key_hash);

  if (!resolution.existing) {
    resolution.state = ResolutionState::kToRun;
    resolution.reason = why_not_in_catalog(resolution.key, resolution.key_hash);
    return resolution;
  }
  const db::Execution& execution = resolution.existing->execution;
  switch (execution.status) {
    case db::Status::kDone:
      resolution.state = ResolutionState::kUpToDate;
      resolution.reason = "key " + short_hash(resolution.key_hash) + " done (execution " +
                          std::to_string(execution.id.value) + ")";
      break;
    case db::Status::kUnstable:
    case db::Status::kAccelerating:
    case db::Status::kArrested:
      resolution.state = ResolutionState::kRecorded;
      resolution.reason = "key " + short_hash(resolution.key_hash) + " ended " +
                          std::string(db::to_string(execution.status)) +
                          (execution.message.empty() ? "" : ": " + execution.message);
      break;
    case db::Status::kRunning:
      resolution.state = ResolutionState::kToRun;
      resolution.reason = "key " + short_hash(resolution.key_hash) + " is recorded running (pid " +
                          std::to_string(execution.pid) + " on " + execution.host +
                          "); resumes from its last checkpoint if that died";
      break;
    case db::Status::kFailed:
    case db::Status::kCancelled:
      resolution.state = ResolutionState::kToRun;
      resolution.reason = "key " + short_hash(resolution.key_hash) + " ended " +
                          std::string(db::to_string(execution.status)) +
                          (execution.message.empty() ? "" : " (" + execution.message + ")") +
                          "; reruns, from its last checkpoint where there is one";
      break;
  }
  return resolution;
}

std::string Resolver::why_not_in_catalog(const db::ExecutionKey& key,
                                         const std::string& key_hash) const {
  const std::string head = "key " + short_hash(key_hash) + " not in catalog";
  std::optional<std::vector<std::string>> best;
  bool same_config_seen = false;
  bool other_engine = false;
  for (const db::Catalog* catalog : catalogs_.all()) {
    db::ExecutionFilter filter;
    filter.stage = key.stage;
    for (const db::Execution& execution : catalog->executions(filter)) {
      std::vector<std::string> changes = config_differences(execution.key.config, key.config);
      if (changes.empty()) {
        same_config_seen = true;
        other_engine = other_engine || execution.key.engine_version != key.engine_version;
        continue;
      }
      if (!best || changes.size() < best->size()) best = std::move(changes);
    }
  }
  if (same_config_seen) {
    return head + (other_engine ? " (engine version changed)" : " (an input changed)");
  }
  if (!best) return head + " (no earlier " + key.stage + " execution)";
  std::string joined;
  const std::size_t shown = std::min<std::size_t>(best->size(), 3);
  for (std::size_t i = 0; i < shown; ++i) joined += (i ? "; " : "") + (*best)[i];
  if (best->size() > shown) joined += "; +" + std::to_string(best->size() - shown) + " more";
  return head + " (config changed: " + joined + ")";
}

}  // namespace chuteflow::pipeline
