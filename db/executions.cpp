// The life of a stage execution: begin (running), heartbeat, commit or fail, and the recovery of
// executions whose process died.
#include "db/artifact_store.h"
#include "db/canonical_json.h"
#include "db/catalog.h"
#include "db/catalog_impl.h"
#include "db/results.h"

namespace chuteflow::db {
namespace {

using sqlite::Connection;
using sqlite::Statement;

constexpr const char* kExecutionColumns =
    "id, stage, key_hash, config_json, input_hashes_json, engine_version, scene_hash, status, "
    "started_at, ended_at, heartbeat_at, threads, wall_time, particle_steps_per_second, host, "
    "pid, message, pid_start_ticks";

Execution read_execution(const Statement& row) {
  Execution execution;
  execution.id = ExecutionId{row.integer(0)};
  execution.key.stage = row.text(1);
  execution.key_hash = row.text(2);
  execution.key.config = nlohmann::json::parse(row.text(3));
  execution.key.input_hashes = nlohmann::json::parse(row.text(4)).get<std::vector<std::string>>();
  execution.key.engine_version = row.text(5);
  execution.scene_hash = row.optional_text(6);
  execution.status = status_from_string(row.text(7));
  execution.started_at = row.real(8);
  execution.ended_at = row.optional_real(9);
  execution.heartbeat_at = row.real(10);
  execution.threads = static_cast<int>(row.integer(11));
  execution.wall_time = row.optional_real(12);
  execution.particle_steps_per_second = row.optional_real(13);
  execution.host = row.text(14);
  execution.pid = row.integer(15);
  execution.message = row.text(16);
  return execution;
}

std::vector<Execution> select_executions(Connection& connection, const std::string& where,
                                         const std::function<void(Statement&)>& bind) {
  Statement select(connection,
                   std::string("SELECT ") + kExecutionColumns + " FROM execution WHERE " + where);
  bind(select);
  std::vector<Execution> found;
  while (select.step()) found.push_back(read_execution(select));
  return found;
}

/// Why a running execution is stale, or an empty string when its process may still be working.
std::string stale_reason(const Statement& row, const ProcessIdentity& self,
                         std::chrono::milliseconds lease, double now) {
  const std::string host = row.text(14);
  const std::int64_t pid = row.integer(15);
  if (host == self.host) {
    if (process_alive(pid, row.optional_integer(17))) return {};
    return "interrupted: process " + std::to_string(pid) + " on " + host + " is gone";
  }
  const double silent = now - row.real(10);
  if (silent * 1000.0 <= static_cast<double>(lease.count())) return {};
  return "interrupted: no heartbeat from process " + std::to_string(pid) + " on " + host + " for " +
         std::to_string(static_cast<std::int64_t>(silent)) + " s (lease " +
         std::to_string(lease.count() / 1000) + " s)";
}

/// Inside a write transaction: marks every stale running execution failed; returns them as they
/// were.
std::vector<Execution> mark_stale(Connection& connection, const ProcessIdentity& self,
                                  std::chrono::milliseconds lease) {
  const double now = unix_now();
  std::vector<std::pair<Execution, std::string>> stale;
  {
    Statement select(connection, std::string("SELECT ") + kExecutionColumns +
                                     " FROM execution WHERE status = 'running'");
    while (select.step()) {
      std::string reason = stale_reason(select, self, lease, now);
      if (!reason.empty()) stale.emplace_back(read_execution(select), std::move(reason));
    }
  }
  Statement update(connection,
                   "UPDATE execution SET status = 'failed', message = ?, ended_at = ? "
                   "WHERE id = ? AND status = 'running'");
  std::vector<Execution> marked;
  for (auto& [execution, reason] : stale) {
    update.bind_all(reason, now, execution.id.value).run();
    marked.push_back(std::move(execution));
  }
  return marked;
}

/// Inside a transaction: throws RecordStateError unless the execution exists and is running.
void require_running(Connection& connection, ExecutionId id, std::string_view operation) {
  Statement select(connection, "SELECT status, message FROM execution WHERE id = ?");
  select.bind_all(id.value);
  if (!select.step()) {
    throw RecordStateError(std::string(operation) + ": catalog '" + connection.file().string() +
                           "' has no execution " + std::to_string(id.value));
  }
  if (select.text(0) != "running") {
    throw RecordStateError(std::string(operation) + ": execution " + std::to_string(id.value) +
                           " is '" + select.text(0) + "' (" + select.text(1) +
                           "), not running; nothing was written");
  }
}

void validate_key(const ExecutionKey& key, const BeginOptions& options) {
  if (key.stage.empty()) throw InvalidArgumentError("execution_key.stage is empty");
  if (key.engine_version.empty()) {
    throw InvalidArgumentError("execution_key.engine_version is empty");
  }
  for (const std::string& hash : key.input_hashes) check_hash(hash);
  if (options.threads < 1) {
    throw InvalidArgumentError("begin_options.threads = " + std::to_string(options.threads) +
                               ": must be >= 1");
  }
}

}  // namespace

std::optional<Execution> Catalog::find_execution(std::string_view key_hash) const {
  auto found = select_executions(
      impl_->connection,
      "key_hash = ? ORDER BY CASE WHEN status IN ('done', 'unstable', 'accelerating', "
      "'arrested') THEN 0 ELSE 1 END, id DESC LIMIT 1",
      [&](Statement& s) { s.bind_all(key_hash); });
  if (found.empty()) return std::nullopt;
  return std::move(found.front());
}

std::optional<Execution> Catalog::execution(ExecutionId id) const {
  auto found =
      select_executions(impl_->connection, "id = ?", [&](Statement& s) { s.bind_all(id.value); });
  if (found.empty()) return std::nullopt;
  return std::move(found.front());
}

std::vector<Execution> Catalog::executions(const ExecutionFilter& filter) const {
  nlohmann::json statuses = nlohmann::json::array();
  for (const Status status : filter.statuses) statuses.push_back(to_string(status));
  return select_executions(impl_->connection,
                           "(?1 IS NULL OR stage = ?1) AND (json_array_length(?2) = 0 OR status "
                           "IN (SELECT value FROM json_each(?2))) ORDER BY id",
                           [&](Statement& s) { s.bind_all(filter.stage, statuses.dump()); });
}

ExecutionId Catalog::begin_execution(const ExecutionKey& key, const BeginOptions& options) {
  impl_->require_writable("begin_execution");
  validate_key(key, options);
  const std::string key_hash = key.key_hash();
  const std::string config = canonical_json(key.config);
  const std::string inputs = nlohmann::json(key.input_hashes).dump();
  ExecutionId id;
  auto& connection = impl_->connection;
  connection.write_transaction([&] {
    mark_stale(connection, impl_->self, impl_->options.lease_timeout);
    const auto running = select_executions(connection, "key_hash = ? AND status = 'running'",
                                           [&](Statement& s) { s.bind_all(key_hash); });
    if (!running.empty()) {
      const Execution& other = running.front();
      throw ExecutionInProgressError("stage '" + key.stage + "' with key " + key_hash +
                                     " is already running as execution " +
                                     std::to_string(other.id.value) + " (pid " +
                                     std::to_string(other.pid) + " on " + other.host + ")");
    }
    if (options.scene_hash) {
      Statement scene(connection, "SELECT 1 FROM scene WHERE hash = ?");
      scene.bind_all(*options.scene_hash);
      if (!scene.step()) {
        throw InvalidArgumentError("begin_options.scene_hash = " + *options.scene_hash +
                                   ": no such scene in the catalog (put_scene it first)");
      }
    }
    const double now = unix_now();
    Statement insert(connection,
                     "INSERT INTO execution (stage, key_hash, config_json, input_hashes_json, "
                     "engine_version, scene_hash, status, started_at, heartbeat_at, threads, "
                     "host, pid, pid_start_ticks) "
                     "VALUES (?, ?, ?, ?, ?, ?, 'running', ?, ?, ?, ?, ?, ?)");
    insert
        .bind_all(key.stage, key_hash, config, inputs, key.engine_version, options.scene_hash, now,
                  now, options.threads, impl_->self.host, impl_->self.pid, impl_->self.start_ticks)
        .run();
    id = ExecutionId{sqlite::last_insert_id(connection)};
  });
  return id;
}

void Catalog::heartbeat(ExecutionId id) {
  impl_->require_writable("heartbeat");
  auto& connection = impl_->connection;
  connection.write_transaction([&] {
    require_running(connection, id, "heartbeat");
    Statement update(connection, "UPDATE execution SET heartbeat_at = ? WHERE id = ?");
    update.bind_all(unix_now(), id.value).run();
  });
}

void Catalog::commit_stage(ExecutionId id, const StageOutputs& outputs) {
  impl_->require_writable("commit_stage");
  results::validate(outputs);
  for (const OutputArtifact& output : outputs.artifacts) {
    if (!impl_->store.holds(output.artifact.hash, output.artifact.size)) {
      throw ArtifactNotFoundError(
          "commit_stage: artifact '" + output.role + "' (" + output.artifact.hash + ", " +
          std::to_string(output.artifact.size) + " bytes) is not in the store '" +
          impl_->store.directory().string() + "'; write it with store_artifact first");
    }
  }
  auto& connection = impl_->connection;
  connection.write_transaction([&] {
    require_running(connection, id, "commit_stage");
    results::write(connection, id, outputs);
    const double now = unix_now();
    Statement update(connection,
                     "UPDATE execution SET status = ?, message = ?, ended_at = ?, "
                     "heartbeat_at = ?, wall_time = ?, particle_steps_per_second = ? "
                     "WHERE id = ?");
    update
        .bind_all(to_string(outputs.status), outputs.message, now, now, outputs.wall_time,
                  outputs.particle_steps_per_second, id.value)
        .run();
  });
}

void Catalog::mark_failed(ExecutionId id, Status status, std::string_view message) {
  impl_->require_writable("mark_failed");
  if (status == Status::kRunning || status == Status::kDone) {
    throw InvalidArgumentError("mark_failed status = '" + std::string(to_string(status)) +
                               "': must be failed, cancelled, unstable, accelerating or arrested");
  }
  auto& connection = impl_->connection;
  connection.write_transaction([&] {
    require_running(connection, id, "mark_failed");
    const double now = unix_now();
    Statement update(connection,
                     "UPDATE execution SET status = ?, message = ?, ended_at = ?, "
                     "heartbeat_at = ? WHERE id = ?");
    update.bind_all(to_string(status), message, now, now, id.value).run();
  });
}

std::vector<Execution> Catalog::recover_stale() {
  impl_->require_writable("recover_stale");
  std::vector<Execution> marked;
  impl_->connection.write_transaction(
      [&] { marked = mark_stale(impl_->connection, impl_->self, impl_->options.lease_timeout); });
  return marked;
}

void Catalog::record_checkpoint(ExecutionId id, double time, const ArtifactRef& artifact) {
  impl_->require_writable("record_checkpoint");
  check_hash(artifact.hash);
  if (!impl_->store.holds(artifact.hash, artifact.size)) {
    throw ArtifactNotFoundError("record_checkpoint: artifact " + artifact.hash +
                                " is not in the store; write it with store_artifact first");
  }
  auto& connection = impl_->connection;
  connection.write_transaction([&] {
    require_running(connection, id, "record_checkpoint");
    results::write_artifact_row(connection, artifact);
    Statement insert(connection,
                     "INSERT INTO checkpoint (execution_id, time, hash) VALUES (?, ?, ?) "
                     "ON CONFLICT (execution_id, time) DO UPDATE SET hash = excluded.hash");
    insert.bind_all(id.value, time, artifact.hash).run();
    Statement update(connection, "UPDATE execution SET heartbeat_at = ? WHERE id = ?");
    update.bind_all(unix_now(), id.value).run();
  });
}

std::vector<Checkpoint> Catalog::checkpoints(ExecutionId id) const {
  Statement select(impl_->connection,
                   "SELECT c.time, a.hash, a.kind, a.size FROM checkpoint c "
                   "JOIN artifact a ON a.hash = c.hash WHERE c.execution_id = ? ORDER BY c.time");
  select.bind_all(id.value);
  std::vector<Checkpoint> found;
  while (select.step()) {
    found.push_back(
        {id, select.real(0), ArtifactRef{select.text(1), select.text(2), select.integer(3)}});
  }
  return found;
}

std::vector<Checkpoint> Catalog::resume_points(std::string_view key_hash) const {
  Statement select(impl_->connection,
                   "SELECT c.execution_id, c.time, a.hash, a.kind, a.size FROM checkpoint c "
                   "JOIN artifact a ON a.hash = c.hash JOIN execution e ON e.id = c.execution_id "
                   "WHERE e.key_hash = ? AND e.status = 'failed' "
                   "AND e.message LIKE 'interrupted%' "
                   "ORDER BY e.id DESC, c.time DESC");
  select.bind_all(key_hash);
  std::vector<Checkpoint> found;
  while (select.step()) {
    found.push_back({ExecutionId{select.integer(0)}, select.real(1),
                     ArtifactRef{select.text(2), select.text(3), select.integer(4)}});
  }
  return found;
}

void Catalog::set_aside_checkpoint(const Checkpoint& checkpoint) {
  impl_->require_writable("set_aside_checkpoint");
  auto& connection = impl_->connection;
  connection.write_transaction([&] {
    Statement remove(connection, "DELETE FROM checkpoint WHERE execution_id = ? AND time = ?");
    remove.bind_all(checkpoint.execution.value, checkpoint.time).run();
    Statement orphan(connection,
                     "DELETE FROM artifact WHERE hash = ?1 "
                     "AND NOT EXISTS (SELECT 1 FROM checkpoint WHERE hash = ?1) "
                     "AND NOT EXISTS (SELECT 1 FROM execution_artifact WHERE hash = ?1)");
    orphan.bind_all(checkpoint.artifact.hash).run();
  });
}

}  // namespace chuteflow::db
