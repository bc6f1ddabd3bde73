// Catalog::import_execution: copying a finished execution between catalogs, with the ids its
// outputs refer to mapped by run identity (key hash).
#include "db/canonical_json.h"
#include "db/catalog.h"
#include "db/catalog_impl.h"
#include "db/results.h"

namespace chuteflow::db {
namespace {

using sqlite::Statement;

bool has_result(Status status) {
  return status == Status::kDone || status == Status::kUnstable ||
         status == Status::kAccelerating || status == Status::kArrested;
}

/// Maps an execution id of the source catalog to this catalog's finished execution of the same
/// key.
ExecutionId map_execution(const Catalog& source, const Catalog& target, ExecutionId id,
                          const Execution& importing) {
  const auto original = source.execution(id);
  const auto mapped = original ? target.find_execution(original->key_hash) : std::nullopt;
  if (!mapped || !has_result(mapped->status)) {
    throw RecordStateError(
        "import of execution " + std::to_string(importing.id.value) + " (" + importing.key.stage +
        ") from '" + source.path().string() + "': it refers to execution " +
        std::to_string(id.value) + (original ? " (" + original->key.stage + ")" : std::string()) +
        ", which '" + target.path().string() + "' does not hold finished; import that one first");
  }
  return mapped->id;
}

FitId map_fit(const Catalog& source, const Catalog& target, FitId id, const Execution& importing) {
  const auto fit = source.fit(id);
  if (!fit) {
    throw RecordStateError("import of execution " + std::to_string(importing.id.value) +
                           ": its prediction refers to fit " + std::to_string(id.value) +
                           ", which '" + source.path().string() + "' does not hold");
  }
  const auto mapped = target.fit_of(map_execution(source, target, fit->execution, importing));
  if (!mapped) {
    throw RecordStateError("import of execution " + std::to_string(importing.id.value) +
                           ": the fit it refers to has no counterpart in '" +
                           target.path().string() + "'");
  }
  return mapped->id;
}

}  // namespace

ExecutionId Catalog::import_execution(const Catalog& source, ExecutionId id,
                                     const Catalog* references) {
  impl_->require_writable("import_execution");
  const auto execution = source.execution(id);
  if (!execution) {
    throw RecordStateError("import_execution: catalog '" + source.path().string() +
                           "' has no execution " + std::to_string(id.value));
  }
  if (execution->status == Status::kRunning) {
    throw RecordStateError("import_execution: execution " + std::to_string(id.value) + " of '" +
                           source.path().string() + "' is still running");
  }
  if (const auto existing = find_execution(execution->key_hash);
      existing && has_result(existing->status)) {
    return existing->id;
  }

  StageOutputs outputs = source.outputs(id);
  const Catalog& ids = references ? *references : source;
  if (outputs.fit) {
    for (ExecutionId& run : outputs.fit->runs) run = map_execution(ids, *this, run, *execution);
  }
  for (Prediction& prediction : outputs.predictions) {
    if (prediction.fit) prediction.fit = map_fit(ids, *this, *prediction.fit, *execution);
    if (prediction.compared_run) {
      prediction.compared_run = map_execution(ids, *this, *prediction.compared_run, *execution);
    }
  }
  results::validate_records(outputs);
  for (const OutputArtifact& output : outputs.artifacts) {
    const ArtifactRef stored =
        impl_->store.write(output.artifact.kind, source.read_artifact(output.artifact.hash));
    if (stored.hash != output.artifact.hash) {  // read_artifact verified it: a broken invariant
      throw StorageError("import_execution: artifact " + output.artifact.hash + " was stored as " +
                         stored.hash);
    }
  }
  const std::optional<nlohmann::json> scene =
      execution->scene_hash ? source.scene(*execution->scene_hash) : std::nullopt;

  ExecutionId imported;
  auto& connection = impl_->connection;
  connection.write_transaction([&] {
    // Another importer may have copied the same run since the check above.
    Statement existing(connection,
                       "SELECT id FROM execution WHERE key_hash = ? AND status IN ('done', "
                       "'unstable', 'accelerating', 'arrested') ORDER BY id DESC LIMIT 1");
    existing.bind_all(execution->key_hash);
    if (existing.step()) {
      imported = ExecutionId{existing.integer(0)};
      return;
    }
    if (scene) {
      Statement insert(connection,
                       "INSERT INTO scene (hash, canonical_json) VALUES (?, ?) "
                       "ON CONFLICT (hash) DO NOTHING");
      insert.bind_all(*execution->scene_hash, canonical_json(*scene)).run();
    }
    Statement insert(connection,
                     "INSERT INTO execution (stage, key_hash, config_json, input_hashes_json, "
                     "engine_version, scene_hash, status, started_at, ended_at, heartbeat_at, "
                     "threads, wall_time, particle_steps_per_second, host, pid, message) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    const Execution& e = *execution;
    insert
        .bind_all(e.key.stage, e.key_hash, canonical_json(e.key.config),
                  nlohmann::json(e.key.input_hashes).dump(), e.key.engine_version, e.scene_hash,
                  to_string(e.status), e.started_at, e.ended_at, e.heartbeat_at, e.threads,
                  e.wall_time, e.particle_steps_per_second, e.host, e.pid, e.message)
        .run();
    imported = ExecutionId{sqlite::last_insert_id(connection)};
    results::write(connection, imported, outputs);
  });
  return imported;
}

}  // namespace chuteflow::db
