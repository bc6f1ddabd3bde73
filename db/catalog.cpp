#include "db/catalog.h"

#include "db/canonical_json.h"
#include "db/catalog_impl.h"
#include "db/results.h"
#include "db/schema.h"
#include "db/sha256.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <set>

namespace chuteflow::db {
namespace {

namespace fs = std::filesystem;
using sqlite::Statement;

sqlite::RetryPolicy retry_policy(const OpenOptions& options) {
  return {options.busy_timeout, options.busy_retry_limit};
}

void set_connection_pragmas(sqlite::Connection& connection, bool read_only) {
  connection.exec("PRAGMA foreign_keys = ON");
  if (read_only) {
    connection.exec("PRAGMA query_only = ON");
  } else {
    // FULL: a committed stage survives a power cut, not only a crash of the process.
    connection.exec("PRAGMA synchronous = FULL");
  }
}

void enable_wal(sqlite::Connection& connection) {
  Statement journal(connection, "PRAGMA journal_mode = WAL");
  if (!journal.step() || journal.text(0) != "wal") {
    throw StorageError("catalog '" + connection.file().string() +
                       "' cannot use write-ahead logging (journal mode '" + journal.text(0) +
                       "'); is it on a file system without shared memory?");
  }
}

fs::path folder_of(const fs::path& file) {
  return file.parent_path().empty() ? fs::path(".") : file.parent_path();
}

/// Throws ReadOnlyCatalogError unless files can be made in the catalog's folder (the catalog's
/// -wal and -shm, its store, a new catalog).
void require_writable_folder(const fs::path& file, const std::string& operation) {
  if (::access(folder_of(file).c_str(), W_OK) != 0) {
    const int error_number = errno;
    throw_system_error(operation + " '" + file.string() + "': its folder '" +
                           folder_of(file).string() +
                           "' cannot be written; `chuteflow query` and `chuteflow status` can "
                           "still read a catalog there",
                       error_number);
  }
}

/// Throws ReadOnlyCatalogError unless an existing catalog can be written.
void require_writable_catalog(const fs::path& file) {
  require_writable_folder(file, "cannot write to catalog");
  if (::access(file.c_str(), W_OK) != 0) {
    const int error_number = errno;
    throw_system_error("cannot write to catalog '" + file.string() +
                           "'; `chuteflow query` and `chuteflow status` can still read it",
                       error_number);
  }
}

/// SQLite's quick_check (every page and b-tree, not index contents); throws DamagedCatalogError.
void verify_integrity(sqlite::Connection& connection) {
  Statement check(connection, "PRAGMA quick_check");
  if (!check.step() || check.text(0) != "ok") {
    throw DamagedCatalogError(connection.file(), check.text(0));
  }
}

/// Builds a new catalog under a temporary name and links it into place, so that no other
/// process ever sees a half-initialised file at `path`.
void create_catalog(const fs::path& path, const OpenOptions& options) {
  require_writable_folder(path, "cannot create catalog");
  const fs::path temporary(path.string() + ".creating." + std::to_string(::getpid()));
  std::error_code ignored;
  fs::remove(temporary, ignored);
  {
    sqlite::Connection connection(temporary, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                                  retry_policy(options));
    set_connection_pragmas(connection, false);
    enable_wal(connection);
    schema::migrate(connection, schema::kVersion);
  }  // closing the only connection checkpoints the WAL into the file and removes it
  const int linked = ::link(temporary.c_str(), path.c_str());
  const int link_errno = errno;
  fs::remove(temporary, ignored);
  if (linked != 0 && link_errno != EEXIST) {
    throw_system_error("cannot create catalog '" + path.string() + "'", link_errno);
  }
  const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

fs::path store_directory_of(const fs::path& file) {
  return fs::path(file.string() + ".store");
}

void Catalog::Impl::require_writable(std::string_view operation) const {
  if (options.read_only) {
    throw StorageError(std::string(operation) + ": catalog '" + path.string() +
                       "' was opened read-only");
  }
}

void OpenOptions::validate() const {
  if (busy_timeout.count() < 0) {
    throw InvalidArgumentError("open_options.busy_timeout = " +
                               std::to_string(busy_timeout.count()) + " ms: must be >= 0");
  }
  if (busy_retry_limit.count() < 0) {
    throw InvalidArgumentError("open_options.busy_retry_limit = " +
                               std::to_string(busy_retry_limit.count()) + " ms: must be >= 0");
  }
  if (lease_timeout.count() < 0) {
    throw InvalidArgumentError("open_options.lease_timeout = " +
                               std::to_string(lease_timeout.count()) + " ms: must be >= 0");
  }
}

Catalog Catalog::open(const fs::path& given_path, const OpenOptions& options) {
  options.validate();
  if (given_path.empty()) throw InvalidArgumentError("catalog path is empty");
  // Absolute, so that the store beside it stays found if the process changes directory.
  const fs::path path = fs::absolute(given_path).lexically_normal();
  std::error_code error;
  if (!fs::exists(path, error)) {
    if (options.read_only || !options.create_if_missing) {
      throw NotACatalogError(path, "the file does not exist");
    }
    create_catalog(path, options);
  }
  if (!fs::is_regular_file(path, error)) {
    throw NotACatalogError(path, "it is not a regular file");
  }
  schema::check_file_header(path);
  if (!options.read_only) require_writable_catalog(path);

  const int flags = options.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  sqlite::Connection connection(path, flags, retry_policy(options));
  const schema::Inspection inspection = schema::inspect(connection);
  if (inspection.empty) throw NotACatalogError(path, "the database is empty");
  // Before anything is written: a write into a damaged file can spread the damage.
  if (options.verify_integrity) verify_integrity(connection);
  set_connection_pragmas(connection, options.read_only);
  if (options.read_only) {
    if (inspection.version < schema::kVersion) {
      throw SchemaMigrationRequiredError("catalog '" + path.string() + "' has schema version " +
                                         std::to_string(inspection.version) + ", older than " +
                                         std::to_string(schema::kVersion) +
                                         ": open it once read-write to migrate it");
    }
  } else {
    enable_wal(connection);
    schema::migrate(connection, schema::kVersion);
  }
  auto impl = std::unique_ptr<Impl>(new Impl{path, options, std::move(connection),
                                             ArtifactStore(store_directory_of(path)),
                                             this_process(options.host), schema::kVersion});
  return Catalog(std::move(impl));
}

Catalog::Catalog(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Catalog::Catalog(Catalog&&) noexcept = default;
Catalog& Catalog::operator=(Catalog&&) noexcept = default;
Catalog::~Catalog() = default;

const fs::path& Catalog::path() const {
  return impl_->path;
}
fs::path Catalog::store_directory() const {
  return impl_->store.directory();
}
int Catalog::schema_version() const {
  return impl_->version;
}

std::string Catalog::put_scene(const nlohmann::json& scene) {
  impl_->require_writable("put_scene");
  const std::string canonical = canonical_json(scene);
  const std::string hash = sha256_hex(canonical);
  impl_->connection.write_transaction([&] {
    Statement insert(impl_->connection,
                     "INSERT INTO scene (hash, canonical_json) VALUES (?, ?) "
                     "ON CONFLICT (hash) DO NOTHING");
    insert.bind_all(hash, canonical).run();
  });
  return hash;
}

std::optional<nlohmann::json> Catalog::scene(std::string_view scene_hash) const {
  Statement select(impl_->connection, "SELECT canonical_json FROM scene WHERE hash = ?");
  select.bind_all(scene_hash);
  if (!select.step()) return std::nullopt;
  return nlohmann::json::parse(select.text(0));
}

ArtifactRef Catalog::store_artifact(std::string_view kind, std::span<const std::byte> bytes) {
  impl_->require_writable("store_artifact");
  return impl_->store.write(kind, bytes);
}

bool Catalog::has_artifact(std::string_view hash) const {
  check_hash(hash);
  Statement select(impl_->connection, "SELECT 1 FROM artifact WHERE hash = ?");
  select.bind_all(hash);
  return select.step();
}

std::vector<std::byte> Catalog::read_artifact(std::string_view hash) const {
  if (!has_artifact(hash)) {
    throw ArtifactNotFoundError("catalog '" + impl_->path.string() +
                                "' holds no trusted artifact " + std::string(hash) +
                                " (a store file without a catalog row is an uncommitted orphan)");
  }
  return impl_->store.read_verified(hash);
}

fs::path Catalog::artifact_path(std::string_view hash) const {
  return impl_->store.file_of(hash);
}

GcReport Catalog::gc(std::chrono::seconds min_age) {
  impl_->require_writable("gc");
  std::set<std::string> trusted;
  Statement select(impl_->connection, "SELECT hash FROM artifact");
  while (select.step()) trusted.insert(select.text(0));
  const auto cutoff = fs::file_time_type::clock::now() - min_age;
  GcReport report;
  for (const auto& file : impl_->store.files()) {
    if (trusted.contains(file.hash) || file.modified > cutoff) continue;
    std::error_code error;
    if (fs::remove(file.path, error)) {
      ++report.orphan_files;
      report.bytes_removed += file.size;
      report.removed.push_back(file.path);
    }
  }
  return report;
}

CheckReport Catalog::check(bool rehash_artifacts) const {
  CheckReport report;
  auto& connection = impl_->connection;
  connection.read_transaction([&] {
    Statement integrity(connection, "PRAGMA integrity_check");
    if (integrity.step()) report.sqlite_integrity = integrity.text(0);
    Statement artifacts(connection, "SELECT hash, size FROM artifact ORDER BY hash");
    while (artifacts.step()) {
      const std::string hash = artifacts.text(0);
      ++report.artifacts_checked;
      if (!impl_->store.holds(hash, artifacts.integer(1))) {
        report.missing_artifacts.push_back(hash);
        continue;
      }
      if (!rehash_artifacts) continue;
      try {
        impl_->store.read_verified(hash);
      } catch (const CorruptArtifactError&) {
        report.corrupt_artifacts.push_back(hash);
      }
    }
    Statement executions(connection,
                         "SELECT id, stage, config_json, input_hashes_json, engine_version, "
                         "key_hash FROM execution ORDER BY id");
    while (executions.step()) {
      ++report.executions_checked;
      const ExecutionKey key{
          executions.text(1), nlohmann::json::parse(executions.text(2)),
          nlohmann::json::parse(executions.text(3)).get<std::vector<std::string>>(),
          executions.text(4)};
      if (key.key_hash() != executions.text(5)) {
        report.key_mismatches.push_back(ExecutionId{executions.integer(0)});
      }
    }
  });
  return report;
}

StageOutputs Catalog::outputs(ExecutionId id) const {
  StageOutputs outputs;
  auto& connection = impl_->connection;
  connection.read_transaction([&] {
    Statement select(connection,
                     "SELECT status, message, wall_time, particle_steps_per_second "
                     "FROM execution WHERE id = ?");
    select.bind_all(id.value);
    if (!select.step()) {
      throw RecordStateError("catalog '" + impl_->path.string() + "' has no execution " +
                             std::to_string(id.value));
    }
    outputs.status = status_from_string(select.text(0));
    outputs.message = select.text(1);
    outputs.wall_time = select.optional_real(2);
    outputs.particle_steps_per_second = select.optional_real(3);
    outputs.artifacts = results::read_artifacts(connection, id);
    outputs.scalars = results::read_scalars(connection, id);
    outputs.time_series = results::read_time_series(connection, id, std::nullopt);
    outputs.profiles = results::read_profiles(connection, id, std::nullopt);
    outputs.bulk = results::read_bulk(connection, id);
    outputs.spectra = results::read_spectra(connection, id);
    if (auto fit = results::read_fit_of(connection, id)) outputs.fit = std::move(fit->result);
    outputs.predictions = results::read_predictions(connection, id);
  });
  return outputs;
}

std::vector<OutputArtifact> Catalog::artifacts(ExecutionId id) const {
  return results::read_artifacts(impl_->connection, id);
}

std::vector<NamedValue> Catalog::scalars(ExecutionId id) const {
  return results::read_scalars(impl_->connection, id);
}

std::vector<TimeSeries> Catalog::time_series(ExecutionId id) const {
  std::vector<TimeSeries> all;
  impl_->connection.read_transaction(
      [&] { all = results::read_time_series(impl_->connection, id, std::nullopt); });
  return all;
}

std::optional<TimeSeries> Catalog::time_series(ExecutionId id, std::string_view name) const {
  std::vector<TimeSeries> found;
  impl_->connection.read_transaction(
      [&] { found = results::read_time_series(impl_->connection, id, name); });
  if (found.empty()) return std::nullopt;
  return std::move(found.front());
}

std::vector<Profile> Catalog::profiles(ExecutionId id) const {
  std::vector<Profile> all;
  impl_->connection.read_transaction(
      [&] { all = results::read_profiles(impl_->connection, id, std::nullopt); });
  return all;
}

std::optional<Profile> Catalog::profile(ExecutionId id, std::string_view name) const {
  std::vector<Profile> found;
  impl_->connection.read_transaction(
      [&] { found = results::read_profiles(impl_->connection, id, name); });
  if (found.empty()) return std::nullopt;
  return std::move(found.front());
}

std::optional<BulkResult> Catalog::bulk(ExecutionId id) const {
  return results::read_bulk(impl_->connection, id);
}

std::vector<BulkRow> Catalog::bulk_rows(const BulkFilter& filter) const {
  nlohmann::json statuses = nlohmann::json::array();
  for (const Status status : filter.statuses) statuses.push_back(to_string(status));
  if (statuses.empty()) statuses.push_back(to_string(Status::kDone));
  nlohmann::json executions = nlohmann::json::array();
  for (const ExecutionId id : filter.executions) executions.push_back(id.value);
  Statement select(impl_->connection,
                   "SELECT b.execution_id, e.scene_hash, e.status FROM bulk_result b "
                   "JOIN execution e ON e.id = b.execution_id "
                   "WHERE (?1 IS NULL OR b.theta_deg >= ?1) AND (?2 IS NULL OR b.theta_deg <= ?2) "
                   "AND (?3 IS NULL OR e.scene_hash = ?3) "
                   "AND e.status IN (SELECT value FROM json_each(?4)) "
                   "AND (json_array_length(?5) = 0 OR b.execution_id IN "
                   "(SELECT value FROM json_each(?5))) ORDER BY b.theta_deg, b.execution_id");
  select.bind_all(filter.theta_min_deg, filter.theta_max_deg, filter.scene_hash, statuses.dump(),
                  executions.dump());
  std::vector<BulkRow> rows;
  impl_->connection.read_transaction([&] {
    while (select.step()) {
      BulkRow row;
      row.execution = ExecutionId{select.integer(0)};
      row.scene_hash = select.optional_text(1);
      row.status = status_from_string(select.text(2));
      rows.push_back(std::move(row));
    }
    for (BulkRow& row : rows) row.bulk = *results::read_bulk(impl_->connection, row.execution);
  });
  return rows;
}

std::vector<Spectrum> Catalog::spectra(ExecutionId id) const {
  return results::read_spectra(impl_->connection, id);
}

std::optional<FitRecord> Catalog::fit(FitId id) const {
  std::optional<FitRecord> found;
  impl_->connection.read_transaction([&] { found = results::read_fit(impl_->connection, id); });
  return found;
}

std::optional<FitRecord> Catalog::fit_of(ExecutionId id) const {
  std::optional<FitRecord> found;
  impl_->connection.read_transaction([&] { found = results::read_fit_of(impl_->connection, id); });
  return found;
}

std::vector<FitRecord> Catalog::fits() const {
  std::vector<FitRecord> all;
  impl_->connection.read_transaction([&] { all = results::read_fits(impl_->connection); });
  return all;
}

std::vector<Prediction> Catalog::predictions(ExecutionId id) const {
  std::vector<Prediction> all;
  impl_->connection.read_transaction(
      [&] { all = results::read_predictions(impl_->connection, id); });
  return all;
}

}  // namespace chuteflow::db
