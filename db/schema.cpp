#include "db/schema.h"

#include "db/errors.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace chuteflow::db::schema {
namespace {

// Version 1: the initial catalog. Tables are singular nouns; the user views (docs/catalog.md)
// are plural, so that no view shadows a table.
constexpr const char* kVersion1 = R"sql(
CREATE TABLE meta (
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
INSERT INTO meta (key, value) VALUES ('created_by', 'chuteflow');

CREATE TABLE scene (
  hash           TEXT PRIMARY KEY,
  canonical_json TEXT NOT NULL
);

CREATE TABLE execution (
  id                        INTEGER PRIMARY KEY,
  stage                     TEXT NOT NULL,
  key_hash                  TEXT NOT NULL,
  config_json               TEXT NOT NULL,
  input_hashes_json         TEXT NOT NULL,
  engine_version            TEXT NOT NULL,
  scene_hash                TEXT REFERENCES scene (hash),
  status                    TEXT NOT NULL CHECK (status IN ('running', 'done', 'failed',
                              'unstable', 'accelerating', 'arrested', 'cancelled')),
  started_at                REAL NOT NULL,
  ended_at                  REAL,
  threads                   INTEGER NOT NULL CHECK (threads >= 1),
  wall_time                 REAL,
  particle_steps_per_second REAL,
  host                      TEXT NOT NULL,
  pid                       INTEGER NOT NULL,
  message                   TEXT NOT NULL DEFAULT ''
);
CREATE INDEX execution_by_key ON execution (key_hash, id);
CREATE INDEX execution_by_status ON execution (status);

CREATE TABLE artifact (
  hash TEXT PRIMARY KEY CHECK (length(hash) = 64),
  kind TEXT NOT NULL,
  size INTEGER NOT NULL CHECK (size >= 0)
);

CREATE TABLE execution_artifact (
  execution_id INTEGER NOT NULL REFERENCES execution (id),
  role         TEXT NOT NULL,
  ordinal      INTEGER NOT NULL,
  hash         TEXT NOT NULL REFERENCES artifact (hash),
  PRIMARY KEY (execution_id, role)
) WITHOUT ROWID;
CREATE INDEX execution_artifact_by_hash ON execution_artifact (hash);

CREATE TABLE scalar_value (
  execution_id INTEGER NOT NULL REFERENCES execution (id),
  name         TEXT NOT NULL,
  ordinal      INTEGER NOT NULL,
  value        REAL,
  err          REAL,
  PRIMARY KEY (execution_id, name)
) WITHOUT ROWID;

CREATE TABLE series (
  id           INTEGER PRIMARY KEY,
  execution_id INTEGER NOT NULL REFERENCES execution (id),
  ordinal      INTEGER NOT NULL,
  name         TEXT NOT NULL,
  UNIQUE (execution_id, name)
);
CREATE TABLE series_column (
  id        INTEGER PRIMARY KEY,
  series_id INTEGER NOT NULL REFERENCES series (id),
  ordinal   INTEGER NOT NULL,
  name      TEXT NOT NULL,
  UNIQUE (series_id, name)
);
CREATE TABLE series_value (
  column_id INTEGER NOT NULL REFERENCES series_column (id),
  i         INTEGER NOT NULL,
  value     REAL,
  PRIMARY KEY (column_id, i)
) WITHOUT ROWID;

CREATE TABLE bulk_result (
  execution_id        INTEGER PRIMARY KEY REFERENCES execution (id),
  theta_deg           REAL, theta_deg_err           REAL,
  layer_height        REAL, layer_height_err        REAL,
  e_n                 REAL, e_n_err                 REAL,
  inertial_number     REAL, inertial_number_err     REAL,
  phi                 REAL, phi_err                 REAL,
  mu                  REAL, mu_err                  REAL,
  n1_over_p           REAL, n1_over_p_err           REAL,
  n2_over_p           REAL, n2_over_p_err           REAL,
  box_x               REAL,
  box_z               REAL,
  particle_count      INTEGER NOT NULL
);

CREATE TABLE spectrum (
  id                 INTEGER PRIMARY KEY,
  execution_id       INTEGER NOT NULL REFERENCES execution (id),
  ordinal            INTEGER NOT NULL,
  signal             TEXT NOT NULL,
  dominant_frequency REAL,
  resolution         REAL,
  verdict            TEXT NOT NULL,
  UNIQUE (execution_id, signal)
);
CREATE TABLE spectrum_point (
  spectrum_id INTEGER NOT NULL REFERENCES spectrum (id),
  i           INTEGER NOT NULL,
  frequency   REAL,
  amplitude   REAL,
  PRIMARY KEY (spectrum_id, i)
) WITHOUT ROWID;

CREATE TABLE fit_result (
  id                 INTEGER PRIMARY KEY,
  execution_id       INTEGER NOT NULL UNIQUE REFERENCES execution (id),
  chi2               REAL,
  points             INTEGER NOT NULL,
  dof                INTEGER NOT NULL,
  chi2_per_dof       REAL,
  aic                REAL,
  bic                REAL,
  options_json       TEXT NOT NULL,
  solver_report      TEXT NOT NULL
);
CREATE TABLE fit_law (
  id           INTEGER PRIMARY KEY,
  fit_id       INTEGER NOT NULL REFERENCES fit_result (id),
  ordinal      INTEGER NOT NULL,
  law          TEXT NOT NULL,
  model        TEXT NOT NULL,
  chi2         REAL,
  points       INTEGER NOT NULL,
  dof          INTEGER NOT NULL,
  chi2_per_dof REAL,
  aic          REAL,
  bic          REAL,
  UNIQUE (fit_id, ordinal)
);
CREATE TABLE fit_parameter (
  law_id       INTEGER NOT NULL REFERENCES fit_law (id),
  ordinal      INTEGER NOT NULL,
  fit_index    INTEGER NOT NULL,
  name         TEXT NOT NULL,
  value        REAL,
  std_err      REAL,
  identifiable INTEGER NOT NULL CHECK (identifiable IN (0, 1)),
  PRIMARY KEY (law_id, ordinal)
) WITHOUT ROWID;
CREATE TABLE fit_covariance (
  fit_id INTEGER NOT NULL REFERENCES fit_result (id),
  i      INTEGER NOT NULL,
  j      INTEGER NOT NULL,
  value  REAL,
  PRIMARY KEY (fit_id, i, j)
) WITHOUT ROWID;
CREATE TABLE fit_run (
  fit_id       INTEGER NOT NULL REFERENCES fit_result (id),
  ordinal      INTEGER NOT NULL,
  execution_id INTEGER NOT NULL REFERENCES execution (id),
  PRIMARY KEY (fit_id, ordinal)
) WITHOUT ROWID;

CREATE TABLE prediction (
  id              INTEGER PRIMARY KEY,
  execution_id    INTEGER NOT NULL REFERENCES execution (id),
  ordinal         INTEGER NOT NULL,
  theta_deg       REAL,
  inputs_json     TEXT NOT NULL,
  outcome         TEXT NOT NULL,
  inertial_number REAL,
  phi             REAL,
  flowing_height  REAL,
  mu              REAL,
  fit_id          INTEGER REFERENCES fit_result (id),
  compared_run    INTEGER REFERENCES execution (id),
  UNIQUE (execution_id, ordinal)
);
CREATE TABLE prediction_error (
  prediction_id INTEGER NOT NULL REFERENCES prediction (id),
  ordinal       INTEGER NOT NULL,
  field         TEXT NOT NULL,
  metric        TEXT NOT NULL,
  value         REAL,
  PRIMARY KEY (prediction_id, ordinal)
) WITHOUT ROWID;

-- A profile belongs to an execution, or to one prediction of that execution.
CREATE TABLE profile (
  id            INTEGER PRIMARY KEY,
  execution_id  INTEGER NOT NULL REFERENCES execution (id),
  prediction_id INTEGER REFERENCES prediction (id),
  ordinal       INTEGER NOT NULL,
  name          TEXT NOT NULL
);
CREATE UNIQUE INDEX profile_of_execution ON profile (execution_id, name)
  WHERE prediction_id IS NULL;
CREATE UNIQUE INDEX profile_of_prediction ON profile (prediction_id, name)
  WHERE prediction_id IS NOT NULL;
CREATE TABLE profile_bin (
  profile_id INTEGER NOT NULL REFERENCES profile (id),
  bin        INTEGER NOT NULL,
  y          REAL,
  PRIMARY KEY (profile_id, bin)
) WITHOUT ROWID;
CREATE TABLE profile_field (
  id         INTEGER PRIMARY KEY,
  profile_id INTEGER NOT NULL REFERENCES profile (id),
  ordinal    INTEGER NOT NULL,
  name       TEXT NOT NULL,
  UNIQUE (profile_id, name)
);
CREATE TABLE profile_value (
  field_id INTEGER NOT NULL REFERENCES profile_field (id),
  bin      INTEGER NOT NULL,
  value    REAL,
  err      REAL,
  PRIMARY KEY (field_id, bin)
) WITHOUT ROWID;

-- User views (docs/catalog.md).
CREATE VIEW runs AS
SELECT e.id AS run_id, e.stage, e.status, e.key_hash, e.scene_hash, e.engine_version,
       strftime('%Y-%m-%dT%H:%M:%fZ', e.started_at, 'unixepoch') AS started_at,
       strftime('%Y-%m-%dT%H:%M:%fZ', e.ended_at, 'unixepoch') AS ended_at,
       e.wall_time, e.threads, e.particle_steps_per_second, e.host, e.pid, e.message,
       e.config_json AS config, e.input_hashes_json AS inputs
FROM execution e;

CREATE VIEW bulk AS
SELECT b.execution_id AS run_id, e.scene_hash, e.status,
       b.theta_deg, b.theta_deg_err, b.layer_height, b.layer_height_err, b.e_n, b.e_n_err,
       b.inertial_number AS I, b.inertial_number_err AS I_err, b.phi, b.phi_err, b.mu, b.mu_err,
       b.n1_over_p, b.n1_over_p_err, b.n2_over_p, b.n2_over_p_err,
       b.box_x, b.box_z, b.particle_count
FROM bulk_result b JOIN execution e ON e.id = b.execution_id;

CREATE VIEW fits AS
SELECT f.id AS fit_id, f.execution_id AS run_id, l.model, l.law, p.name AS parameter,
       p.value, p.std_err, p.identifiable
FROM fit_parameter p JOIN fit_law l ON l.id = p.law_id JOIN fit_result f ON f.id = l.fit_id;

CREATE VIEW fit_stats AS
SELECT f.id AS fit_id, f.execution_id AS run_id, l.law, l.model, l.chi2, l.points, l.dof,
       l.chi2_per_dof, l.aic, l.bic
FROM fit_law l JOIN fit_result f ON f.id = l.fit_id
UNION ALL
SELECT f.id, f.execution_id, 'joint', NULL, f.chi2, f.points, f.dof, f.chi2_per_dof, f.aic, f.bic
FROM fit_result f;

CREATE VIEW covariance AS
SELECT c.fit_id, pi.name AS parameter_i, li.law AS law_i, pj.name AS parameter_j,
       lj.law AS law_j, c.value
FROM fit_covariance c
JOIN fit_law li ON li.fit_id = c.fit_id
JOIN fit_parameter pi ON pi.law_id = li.id AND pi.fit_index = c.i
JOIN fit_law lj ON lj.fit_id = c.fit_id
JOIN fit_parameter pj ON pj.law_id = lj.id AND pj.fit_index = c.j;

CREATE VIEW fit_runs AS
SELECT r.fit_id, r.ordinal, r.execution_id AS run_id FROM fit_run r;

CREATE VIEW time_series AS
SELECT s.execution_id AS run_id, s.name AS series, v.i, tv.value AS t, c.name AS quantity,
       v.value
FROM series s
JOIN series_column c ON c.series_id = s.id
JOIN series_value v ON v.column_id = c.id
LEFT JOIN series_column tc ON tc.series_id = s.id AND tc.name = 't'
LEFT JOIN series_value tv ON tv.column_id = tc.id AND tv.i = v.i;

CREATE VIEW profiles AS
SELECT p.execution_id AS run_id, p.prediction_id, p.name AS profile, f.name AS field, b.bin,
       b.y, v.value, v.err
FROM profile p
JOIN profile_field f ON f.profile_id = p.id
JOIN profile_value v ON v.field_id = f.id
JOIN profile_bin b ON b.profile_id = p.id AND b.bin = v.bin;

CREATE VIEW spectra AS
SELECT s.execution_id AS run_id, s.signal, s.dominant_frequency, s.resolution, s.verdict,
       (SELECT count(*) FROM spectrum_point q WHERE q.spectrum_id = s.id) AS points
FROM spectrum s;

CREATE VIEW spectrum_points AS
SELECT s.execution_id AS run_id, s.signal, q.i, q.frequency, q.amplitude
FROM spectrum s JOIN spectrum_point q ON q.spectrum_id = s.id;

CREATE VIEW predictions AS
SELECT p.id AS prediction_id, p.execution_id AS run_id, p.theta_deg, p.outcome,
       p.inertial_number AS I, p.phi, p.flowing_height AS H, p.mu, p.fit_id, p.compared_run,
       p.inputs_json AS inputs
FROM prediction p;

CREATE VIEW prediction_errors AS
SELECT p.id AS prediction_id, p.execution_id AS run_id, p.theta_deg, e.field, e.metric, e.value
FROM prediction_error e JOIN prediction p ON p.id = e.prediction_id;

CREATE VIEW artifacts AS
SELECT x.execution_id AS run_id, x.role, a.hash, a.kind, a.size,
       substr(a.hash, 1, 2) || '/' || substr(a.hash, 3) AS store_path
FROM execution_artifact x JOIN artifact a ON a.hash = x.hash;

CREATE VIEW scalars AS
SELECT s.execution_id AS run_id, e.stage, s.name, s.value, s.err
FROM scalar_value s JOIN execution e ON e.id = s.execution_id;

CREATE VIEW scenes AS
SELECT hash AS scene_hash, canonical_json AS scene FROM scene;
)sql";

// Version 2: leases (a heartbeat and the process's start time, so that a run on another host is
// stale after its lease and a reused pid is not taken for the original process) and checkpoints
// trusted while a run is in progress, so that an interrupted run can resume.
constexpr const char* kVersion2 = R"sql(
ALTER TABLE execution ADD COLUMN heartbeat_at REAL;
ALTER TABLE execution ADD COLUMN pid_start_ticks INTEGER;
UPDATE execution SET heartbeat_at = coalesce(ended_at, started_at);

CREATE TABLE checkpoint (
  execution_id INTEGER NOT NULL REFERENCES execution (id),
  time         REAL NOT NULL,
  hash         TEXT NOT NULL REFERENCES artifact (hash),
  PRIMARY KEY (execution_id, time)
) WITHOUT ROWID;
CREATE INDEX checkpoint_by_hash ON checkpoint (hash);

DROP VIEW runs;
CREATE VIEW runs AS
SELECT e.id AS run_id, e.stage, e.status, e.key_hash, e.scene_hash, e.engine_version,
       strftime('%Y-%m-%dT%H:%M:%fZ', e.started_at, 'unixepoch') AS started_at,
       strftime('%Y-%m-%dT%H:%M:%fZ', e.ended_at, 'unixepoch') AS ended_at,
       strftime('%Y-%m-%dT%H:%M:%fZ', e.heartbeat_at, 'unixepoch') AS heartbeat_at,
       e.wall_time, e.threads, e.particle_steps_per_second, e.host, e.pid, e.message,
       e.config_json AS config, e.input_hashes_json AS inputs
FROM execution e;

CREATE VIEW checkpoints AS
SELECT c.execution_id AS run_id, c.time, c.hash, a.size,
       substr(c.hash, 1, 2) || '/' || substr(c.hash, 3) AS store_path
FROM checkpoint c JOIN artifact a ON a.hash = c.hash;
)sql";

// Version 3: every sampled run has a bulk row, steady or not, so that the `bulk` view lists each
// angle with its verdict (steady, accelerating, decelerating, arrested, unstable); only steady
// rows carry rheology (NULL otherwise). Rows written before it were all steady.
constexpr const char* kVersion3 = R"sql(
ALTER TABLE bulk_result ADD COLUMN verdict TEXT;

DROP VIEW bulk;
CREATE VIEW bulk AS
SELECT b.execution_id AS run_id, e.scene_hash,
       coalesce(b.verdict, CASE e.status WHEN 'done' THEN 'steady' ELSE e.status END) AS status,
       b.theta_deg, b.theta_deg_err, b.layer_height, b.layer_height_err, b.e_n, b.e_n_err,
       b.inertial_number AS I, b.inertial_number_err AS I_err, b.phi, b.phi_err, b.mu, b.mu_err,
       b.n1_over_p, b.n1_over_p_err, b.n2_over_p, b.n2_over_p_err,
       b.box_x, b.box_z, b.particle_count
FROM bulk_result b JOIN execution e ON e.id = b.execution_id;
)sql";

// Version 4: the ids a user joins on. `lineage` gives every execution its flow and settle (the
// executions whose key hashes are among its inputs), the scene and the inclination as the
// workflow wrote it; `bulk`, `time_series`, `profiles` and `spectra` carry them, so that a bulk
// row leads to its flow's time series without a json_extract join and `theta_deg = 30` matches
// the run at 30 degrees (the sample used to store 29.999999999999996, back from radians).
// `prediction_errors` compares each answered prediction with every steady DEM run at its angle.
constexpr const char* kVersion4 = R"sql(
CREATE VIEW run_inputs AS
SELECT e.id AS run_id, u.stage AS input_stage, min(u.id) AS input_run_id
FROM execution e, json_each(e.input_hashes_json) j
JOIN execution u ON u.key_hash = j.value
WHERE u.status IN ('done', 'unstable', 'accelerating', 'arrested')
GROUP BY e.id, u.stage;

CREATE VIEW lineage AS
SELECT e.id AS run_id, e.stage, f.id AS flow_run_id, s.id AS settle_run_id,
       coalesce(e.scene_hash, f.scene_hash, s.scene_hash) AS scene_hash,
       json_extract(f.config_json, '$.theta_deg') AS theta_deg
FROM execution e
LEFT JOIN execution f ON f.id = CASE e.stage WHEN 'flow' THEN e.id
  ELSE (SELECT input_run_id FROM run_inputs i WHERE i.run_id = e.id AND i.input_stage = 'flow')
  END
LEFT JOIN execution s ON s.id = CASE e.stage WHEN 'settle' THEN e.id
  ELSE (SELECT input_run_id FROM run_inputs i
        WHERE i.run_id = coalesce(f.id, e.id) AND i.input_stage = 'settle') END;

DROP VIEW bulk;
CREATE VIEW bulk AS
SELECT b.execution_id AS run_id, l.flow_run_id, l.settle_run_id, l.scene_hash,
       coalesce(b.verdict, CASE e.status WHEN 'done' THEN 'steady' ELSE e.status END) AS status,
       coalesce(l.theta_deg, b.theta_deg) AS theta_deg, b.theta_deg_err,
       b.layer_height, b.layer_height_err, b.e_n, b.e_n_err,
       b.inertial_number AS I, b.inertial_number_err AS I_err, b.phi, b.phi_err, b.mu, b.mu_err,
       b.n1_over_p, b.n1_over_p_err, b.n2_over_p, b.n2_over_p_err,
       b.box_x, b.box_z, b.particle_count
FROM bulk_result b JOIN execution e ON e.id = b.execution_id
LEFT JOIN lineage l ON l.run_id = b.execution_id
ORDER BY b.execution_id;

DROP VIEW time_series;
CREATE VIEW time_series AS
SELECT s.execution_id AS run_id, l.stage, l.flow_run_id, l.theta_deg, s.name AS series, v.i,
       tv.value AS t, c.name AS quantity, v.value
FROM series s
JOIN series_column c ON c.series_id = s.id
JOIN series_value v ON v.column_id = c.id
LEFT JOIN series_column tc ON tc.series_id = s.id AND tc.name = 't'
LEFT JOIN series_value tv ON tv.column_id = tc.id AND tv.i = v.i
LEFT JOIN lineage l ON l.run_id = s.execution_id
ORDER BY s.id, c.id, v.i;

DROP VIEW profiles;
CREATE VIEW profiles AS
SELECT p.execution_id AS run_id, p.prediction_id, l.flow_run_id,
       coalesce(l.theta_deg, q.theta_deg) AS theta_deg, p.name AS profile, f.name AS field, b.bin,
       b.y, v.value, v.err
FROM profile p
JOIN profile_field f ON f.profile_id = p.id
JOIN profile_value v ON v.field_id = f.id
JOIN profile_bin b ON b.profile_id = p.id AND b.bin = v.bin
LEFT JOIN lineage l ON l.run_id = p.execution_id
LEFT JOIN prediction q ON q.id = p.prediction_id
ORDER BY p.id, f.id, b.bin;

DROP VIEW spectra;
CREATE VIEW spectra AS
SELECT s.execution_id AS run_id, l.flow_run_id, l.theta_deg, s.signal, s.dominant_frequency,
       s.resolution, s.verdict,
       (SELECT count(*) FROM spectrum_point q WHERE q.spectrum_id = s.id) AS points
FROM spectrum s LEFT JOIN lineage l ON l.run_id = s.execution_id
ORDER BY s.id;

DROP VIEW prediction_errors;
CREATE VIEW prediction_errors AS
SELECT p.id AS prediction_id, p.execution_id AS run_id, p.theta_deg, p.compared_run, e.field,
       e.metric, e.value, NULL AS predicted, NULL AS measured
FROM prediction_error e JOIN prediction p ON p.id = e.prediction_id
UNION ALL
SELECT prediction_id, run_id, theta_deg, compared_run, field, 'relative_bulk',
       (predicted - measured) / measured, predicted, measured
FROM (SELECT p.id AS prediction_id, p.execution_id AS run_id, p.theta_deg,
             b.run_id AS compared_run, k.field,
             CASE k.field WHEN 'I' THEN p.inertial_number WHEN 'phi' THEN p.phi ELSE p.mu END
               AS predicted,
             CASE k.field WHEN 'I' THEN b.I WHEN 'phi' THEN b.phi ELSE b.mu END AS measured
      FROM prediction p
      JOIN bulk b ON b.status = 'steady' AND abs(b.theta_deg - p.theta_deg) < 1e-9
      CROSS JOIN (SELECT 'I' AS field UNION ALL SELECT 'phi' UNION ALL SELECT 'mu') k)
WHERE predicted IS NOT NULL AND measured IS NOT NULL AND measured != 0;
)sql";

// Version 5: a fit's method, "points" (the bulk averages) or "profiles" (the global fit of the
// profiles through the momentum balance); every fit before it was a points fit.
constexpr const char* kVersion5 = R"sql(
ALTER TABLE fit_result ADD COLUMN method TEXT NOT NULL DEFAULT 'points';

DROP VIEW fits;
CREATE VIEW fits AS
SELECT f.id AS fit_id, f.execution_id AS run_id, f.method, l.model, l.law, p.name AS parameter,
       p.value, p.std_err, p.identifiable
FROM fit_parameter p JOIN fit_law l ON l.id = p.law_id JOIN fit_result f ON f.id = l.fit_id;
)sql";

constexpr std::array<const char*, kVersion> kMigrations = {kVersion1, kVersion2, kVersion3,
                                                           kVersion4, kVersion5};

constexpr char kSqliteMagic[] = "SQLite format 3";  // followed by a NUL byte: 16 bytes

std::uint32_t big_endian(const unsigned char* p, int bytes) {
  std::uint32_t value = 0;
  for (int i = 0; i < bytes; ++i) value = (value << 8) | p[i];
  return value;
}

void write_backup(sqlite::Connection& connection, int version) {
  const std::filesystem::path target = backup_path(connection.file(), version);
  std::filesystem::remove(target);
  sqlite3* destination = nullptr;
  if (sqlite3_open_v2(target.c_str(), &destination, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                      nullptr) != SQLITE_OK) {
    sqlite3_close_v2(destination);
    throw StorageError("cannot create the migration backup '" + target.string() + "'");
  }
  sqlite3_backup* backup = sqlite3_backup_init(destination, "main", connection.handle(), "main");
  int rc = backup ? sqlite3_backup_step(backup, -1) : sqlite3_errcode(destination);
  if (backup) {
    const int finish = sqlite3_backup_finish(backup);
    if (rc == SQLITE_DONE) rc = finish;
  }
  const std::string message = sqlite3_errmsg(destination);
  sqlite3_close_v2(destination);
  if (rc != SQLITE_OK && rc != SQLITE_DONE) {
    throw StorageError("migration backup of '" + connection.file().string() + "' to '" +
                       target.string() + "' failed: " + message);
  }
}

}  // namespace

std::filesystem::path backup_path(const std::filesystem::path& file, int version) {
  return std::filesystem::path(file.string() + ".v" + std::to_string(version) + ".bak");
}

namespace {

/// The first header.size() bytes of `file` (fewer where it is shorter: `size`), read through
/// SQLite's VFS. POSIX locks belong to the process: closing any descriptor of the file drops all
/// of them, so a std::ifstream here, in a process that holds the catalog open, would let another
/// process's closing connection take itself for the last one and delete the -wal and -shm under
/// this one ("database disk image is malformed"). SQLite's unix VFS defers such a close.
void read_header(const std::filesystem::path& file, std::uintmax_t size,
                 std::array<unsigned char, 100>& header) {
  sqlite3_vfs* vfs = sqlite3_vfs_find(nullptr);
  const std::string name = file.string();  // xOpen keeps the pointer until xClose
  std::vector<std::max_align_t> storage(
      (static_cast<std::size_t>(vfs->szOsFile) + sizeof(std::max_align_t) - 1) /
      sizeof(std::max_align_t));
  auto* handle = reinterpret_cast<sqlite3_file*>(storage.data());
  int opened_as = 0;
  const int rc =
      vfs->xOpen(vfs, name.c_str(), handle, SQLITE_OPEN_MAIN_DB | SQLITE_OPEN_READONLY, &opened_as);
  if (rc != SQLITE_OK) {
    if (handle->pMethods) handle->pMethods->xClose(handle);
    throw NotACatalogError(file,
                           "cannot open it to read its header: " + std::string(sqlite3_errstr(rc)));
  }
  const int amount = static_cast<int>(std::min<std::uintmax_t>(size, header.size()));
  const int read = handle->pMethods->xRead(handle, header.data(), amount, 0);
  handle->pMethods->xClose(handle);
  if (read != SQLITE_OK) {
    throw NotACatalogError(file, "cannot read its header: " + std::string(sqlite3_errstr(read)));
  }
}

}  // namespace

void check_file_header(const std::filesystem::path& file) {
  std::error_code error;
  const auto size = std::filesystem::file_size(file, error);
  if (error) throw NotACatalogError(file, "cannot read its size: " + error.message());
  if (size == 0) {
    throw NotACatalogError(file,
                           "the file is empty (truncated?); remove it to start a new "
                           "catalog");
  }
  std::array<unsigned char, 100> header{};
  read_header(file, size, header);
  const auto read = static_cast<std::streamsize>(std::min<std::uintmax_t>(size, header.size()));
  if (read < static_cast<std::streamsize>(sizeof(kSqliteMagic)) ||
      std::string_view(reinterpret_cast<const char*>(header.data()), sizeof(kSqliteMagic)) !=
          std::string_view(kSqliteMagic, sizeof(kSqliteMagic))) {
    throw NotACatalogError(file, "it is not an SQLite database (no SQLite header)");
  }
  if (read < static_cast<std::streamsize>(header.size())) {
    throw NotACatalogError(file, "the file is truncated (" + std::to_string(size) +
                                     " bytes, shorter than the 100-byte SQLite header)");
  }
  std::uint32_t page_size = big_endian(header.data() + 16, 2);
  if (page_size == 1) page_size = 65536;
  const std::uint32_t page_count = big_endian(header.data() + 28, 4);
  const bool count_valid = big_endian(header.data() + 24, 4) == big_endian(header.data() + 92, 4);
  const std::uintmax_t expected = std::uintmax_t{page_size} * page_count;
  if (page_size < 512 || (page_size & (page_size - 1)) != 0) {
    throw NotACatalogError(
        file, "its SQLite header is damaged (page size " + std::to_string(page_size) + ")");
  }
  // Without a valid in-header page count (files of very old SQLite writers) the size must at
  // least be whole pages. A file may be longer than its header says while a checkpoint grows it,
  // and shorter while a -wal file holds the rest: a checkpoint that ran out of disk space after
  // writing page 1 leaves the file so, and SQLite reads the missing pages from the -wal.
  const auto wal_size = std::filesystem::file_size(file.string() + "-wal", error);
  const bool wal_holds_pages = !error && wal_size > 0;
  const bool truncated = count_valid ? size < expected && !wal_holds_pages : size % page_size != 0;
  if (truncated) {
    throw NotACatalogError(file, "the file is truncated: " + std::to_string(size) +
                                     " bytes, its header describes " + std::to_string(page_count) +
                                     " pages of " + std::to_string(page_size) + " bytes");
  }
}

Inspection inspect(sqlite::Connection& connection) {
  Inspection result;
  const auto application_id = connection.query_int("PRAGMA application_id");
  const auto objects = connection.query_int("SELECT count(*) FROM sqlite_schema");
  result.version = static_cast<int>(connection.query_int("PRAGMA user_version"));
  result.empty = application_id == 0 && objects == 0 && result.version == 0;
  if (!result.empty && application_id != kApplicationId) {
    throw NotACatalogError(connection.file(),
                           "it is an SQLite database of another application (application_id " +
                               std::to_string(application_id) + ", " + std::to_string(objects) +
                               " schema objects)");
  }
  if (result.version > kVersion) {
    throw SchemaTooNewError(connection.file(), result.version, kVersion);
  }
  if (!result.empty && result.version < 1) {
    throw NotACatalogError(connection.file(), "its schema version is 0");
  }
  return result;
}

void migrate(sqlite::Connection& connection, int target_version) {
  if (target_version < 1 || target_version > kVersion) {
    throw InvalidArgumentError("schema target version = " + std::to_string(target_version) +
                               ": must satisfy 1 <= version <= " + std::to_string(kVersion));
  }
  const Inspection before = inspect(connection);
  if (before.version >= target_version) return;
  if (!before.empty) write_backup(connection, before.version);
  connection.write_transaction([&] {
    // Another process may have migrated between the check above and taking the lock.
    const Inspection locked = inspect(connection);
    if (locked.empty) {
      connection.exec("PRAGMA application_id = " + std::to_string(kApplicationId));
    }
    for (int version = locked.version + 1; version <= target_version; ++version) {
      connection.exec(kMigrations[static_cast<std::size_t>(version - 1)]);
      connection.exec("PRAGMA user_version = " + std::to_string(version));
    }
  });
}

}  // namespace chuteflow::db::schema
