// The catalog: one SQLite file (WAL mode, foreign keys on, versioned schema) plus a
// content-addressed artifact store beside it, `<catalog>.store/ab/cdef…`. Every stage passes its
// artifacts and results through it; see docs/catalog.md for the tables and the user views.
//
// Integrity rules it keeps:
//   * a stage's results are written in ONE transaction (commit_stage), so a process killed at any
//     moment leaves either all of them or none;
//   * an artifact file is written to a temporary name, fsynced, renamed and its directory fsynced
//     before any row refers to it; files without a row are untrusted orphans (gc removes them);
//   * every read of an artifact re-hashes its bytes;
//   * several processes may write at once: writes take the lock up front (BEGIN IMMEDIATE) and
//     retry with backoff while the catalog is busy.
//
// A Catalog object belongs to one thread at a time; open one per process (or per thread).
#pragma once

#include "db/errors.h"
#include "db/records.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::db {

/// The default catalog file, in the working directory.
inline constexpr std::string_view kDefaultCatalogFile = "chuteflow.db";

struct OpenOptions {
  /// Create an empty catalog when the file does not exist.
  bool create_if_missing = true;
  /// Open without any write (no creation, no migration, no recovery); writes throw.
  bool read_only = false;
  /// How long one SQLite call waits on a lock before reporting busy.
  std::chrono::milliseconds busy_timeout{2000};
  /// How long a write keeps retrying (with exponential backoff) before CatalogBusyError.
  std::chrono::milliseconds busy_retry_limit{120000};
  /// A running execution on another host without a heartbeat for this long is stale.
  std::chrono::milliseconds lease_timeout{std::chrono::minutes(30)};
  /// The name this process records as its host; empty: gethostname().
  std::string host;
  /// Run PRAGMA quick_check when opening, before anything is written (reads the whole file:
  /// about 0.1 s for the quickstart's 3.5 MB); a damaged catalog throws DamagedCatalogError.
  bool verify_integrity = true;

  /// Throws InvalidArgumentError naming the field and its bound.
  void validate() const;
};

/// Filters for Catalog::bulk_rows; an unset filter matches everything.
struct BulkFilter {
  std::optional<double> theta_min_deg;
  std::optional<double> theta_max_deg;
  std::optional<std::string> scene_hash;
  /// Statuses of the executions that wrote the rows; empty: kDone only.
  std::vector<Status> statuses;
  /// Restrict to these executions; empty: all.
  std::vector<ExecutionId> executions;
};

/// A bulk result with the execution it belongs to.
struct BulkRow {
  ExecutionId execution;
  std::optional<std::string> scene_hash;
  Status status = Status::kDone;
  BulkResult bulk;
  friend bool operator==(const BulkRow&, const BulkRow&) = default;
};

/// Filters for Catalog::executions.
struct ExecutionFilter {
  std::optional<std::string> stage;
  std::vector<Status> statuses;  // empty: any
};

/// What Catalog::gc found and removed.
struct GcReport {
  std::int64_t orphan_files = 0;  // files in the store with no artifact row
  std::int64_t bytes_removed = 0;
  std::vector<std::filesystem::path> removed;
};

/// What Catalog::check found: everything it recomputed that did not match.
struct CheckReport {
  std::string sqlite_integrity = "ok";  // PRAGMA integrity_check's first line
  std::int64_t artifacts_checked = 0;
  std::vector<std::string> missing_artifacts;  // trusted hashes whose file is gone
  std::vector<std::string> corrupt_artifacts;  // trusted hashes whose bytes hash otherwise
  std::int64_t executions_checked = 0;
  std::vector<ExecutionId> key_mismatches;  // stored key hash != hash of the stored identity
  bool ok() const {
    return sqlite_integrity == "ok" && missing_artifacts.empty() && corrupt_artifacts.empty() &&
           key_mismatches.empty();
  }
};

class Catalog {
 public:
  /// Opens (creating or migrating as needed) the catalog at `path`. Throws NotACatalogError for a
  /// file that is not a catalog or is truncated, SchemaTooNewError for a newer schema; an older
  /// schema is first backed up to `<path>.v<N>.bak` (SQLite online backup), then migrated.
  static Catalog open(const std::filesystem::path& path, const OpenOptions& options = {});

  Catalog(Catalog&&) noexcept;
  Catalog& operator=(Catalog&&) noexcept;
  ~Catalog();

  const std::filesystem::path& path() const;
  /// `<path>.store`, the artifact store directory.
  std::filesystem::path store_directory() const;
  int schema_version() const;

  // --- scenes --------------------------------------------------------------------------------
  /// Stores the canonical form of a scene (idempotent) and returns its hash.
  std::string put_scene(const nlohmann::json& scene);
  std::optional<nlohmann::json> scene(std::string_view scene_hash) const;

  // --- executions ----------------------------------------------------------------------------
  /// The most recent execution with this key hash whose status is final and not kFailed /
  /// kCancelled, else the most recent one of any status; nullopt when none exists.
  std::optional<Execution> find_execution(std::string_view key_hash) const;
  std::optional<Execution> execution(ExecutionId id) const;
  std::vector<Execution> executions(const ExecutionFilter& filter = {}) const;

  /// Records a new execution in state kRunning with this process's pid and host. First marks
  /// stale running executions failed (see recover_stale); throws ExecutionInProgressError when a
  /// live execution with the same key is running.
  ExecutionId begin_execution(const ExecutionKey& key, const BeginOptions& options = {});
  /// Refreshes the execution's lease (call every few minutes during long stages).
  void heartbeat(ExecutionId id);
  /// Stores all outputs and sets the final status in one transaction. The execution must be
  /// kRunning; every artifact must have been written by store_artifact.
  void commit_stage(ExecutionId id, const StageOutputs& outputs);
  /// Ends a running execution without outputs: status kFailed, kCancelled, kUnstable,
  /// kAccelerating or kArrested, with the reason.
  void mark_failed(ExecutionId id, Status status, std::string_view message);
  /// Marks failed (message "interrupted") every running execution whose process is gone: on this
  /// host a pid that is not alive (or reused), elsewhere a heartbeat older than the lease.
  /// Returns the executions it marked, as they were before.
  std::vector<Execution> recover_stale();
  /// The checkpoints of the interrupted (failed) executions with this key that a rerun may resume
  /// from, the best first: the most recent execution's latest checkpoint, then its earlier ones,
  /// then those of older executions.
  std::vector<Checkpoint> resume_points(std::string_view key_hash) const;
  /// Withdraws a checkpoint found damaged, so that no later rerun picks it again: its row, and
  /// its artifact's row when nothing else refers to it (the file is then an orphan for gc).
  void set_aside_checkpoint(const Checkpoint& checkpoint);

  /// Copies a finished execution of another catalog (a cluster job's shard) into this one: its
  /// record as it was (times, host, pid, status, message), its scene, its artifacts (re-hashed
  /// when read, stored here) and all its outputs, in one transaction. Ids inside the outputs (a
  /// fit's runs, a prediction's fit and compared run) are mapped to the executions of this
  /// catalog with the same key hash, which must be here already (import in id order), else
  /// RecordStateError and nothing is written. When this catalog already has a finished execution
  /// with the same key, returns its id and copies nothing. A running execution is refused.
  /// `references` is the catalog whose execution and fit ids the outputs carry, when not
  /// `source` (a cluster job's fit reads its runs from the main catalog, not from its shard).
  ExecutionId import_execution(const Catalog& source, ExecutionId id,
                               const Catalog* references = nullptr);

  // --- artifacts -----------------------------------------------------------------------------
  /// Writes the bytes to the store (atomically; a no-op when already present and intact) and
  /// returns its reference. The artifact becomes trusted only when committed with a stage.
  ArtifactRef store_artifact(std::string_view kind, std::span<const std::byte> bytes);
  /// Trusts a checkpoint of a running execution at once (its own small transaction).
  void record_checkpoint(ExecutionId id, double time, const ArtifactRef& artifact);
  /// The bytes of a trusted artifact, verified against its hash. Throws ArtifactNotFoundError or
  /// CorruptArtifactError (naming the file).
  std::vector<std::byte> read_artifact(std::string_view hash) const;
  /// True when the catalog has a row for this hash (the artifact is trusted).
  bool has_artifact(std::string_view hash) const;
  std::filesystem::path artifact_path(std::string_view hash) const;
  /// Removes store files without an artifact row, older than min_age (a running stage's
  /// not yet committed files are younger).
  GcReport gc(std::chrono::seconds min_age = std::chrono::hours(24));

  /// Recomputes what can be recomputed: SQLite's integrity check, every trusted artifact's hash
  /// (when rehash_artifacts; else only that its file exists with its size) and every
  /// execution's key hash from its stored stage, config, inputs and engine version.
  /// Changes nothing.
  CheckReport check(bool rehash_artifacts = true) const;

  // --- results -------------------------------------------------------------------------------
  /// Everything commit_stage stored for this execution (checkpoints excluded).
  StageOutputs outputs(ExecutionId id) const;
  std::vector<OutputArtifact> artifacts(ExecutionId id) const;
  std::vector<Checkpoint> checkpoints(ExecutionId id) const;
  std::vector<NamedValue> scalars(ExecutionId id) const;
  std::vector<TimeSeries> time_series(ExecutionId id) const;
  std::optional<TimeSeries> time_series(ExecutionId id, std::string_view name) const;
  std::vector<Profile> profiles(ExecutionId id) const;
  std::optional<Profile> profile(ExecutionId id, std::string_view name) const;
  std::optional<BulkResult> bulk(ExecutionId id) const;
  std::vector<BulkRow> bulk_rows(const BulkFilter& filter = {}) const;
  std::vector<Spectrum> spectra(ExecutionId id) const;
  std::optional<FitRecord> fit(FitId id) const;
  std::optional<FitRecord> fit_of(ExecutionId id) const;
  std::vector<FitRecord> fits() const;
  std::vector<Prediction> predictions(ExecutionId id) const;

 private:
  struct Impl;
  explicit Catalog(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace chuteflow::db
