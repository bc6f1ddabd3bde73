// The catalog's schema: its version, the forward migrations that build it, and the checks that
// tell a catalog from any other file before anything is written to it. Private to db/ and its
// tests.
#pragma once

#include "db/sqlite.h"

#include <cstdint>
#include <filesystem>

namespace chuteflow::db::schema {

/// The schema version this build writes. Version history:
///   1  scenes, executions, artifacts and all result tables, the user views
///   2  leases and resume: executions gain heartbeat_at and pid_start_ticks (stale-run detection
///      across hosts and against pid reuse), the checkpoint table and view
///   3  bulk_result gains verdict: every sampled run has a bulk row (NULL rheology unless
///      steady), and the `bulk` view's status is that verdict
///   4  the `lineage` view (each execution's flow, settle, scene and inclination); `bulk`,
///      `time_series`, `profiles` and `spectra` carry those ids, `bulk.theta_deg` is the
///      workflow's value, `prediction_errors` compares predictions with steady DEM runs
///   5  fit_result gains method ("points" or "profiles"), shown by the `fits` view
inline constexpr int kVersion = 5;

/// PRAGMA application_id of every catalog ("CFLW").
inline constexpr std::int32_t kApplicationId = 0x43464C57;

/// Checks the bytes of an existing file without SQLite: non-empty, the SQLite magic, and as long
/// as its header says. Throws NotACatalogError naming the file and what is wrong.
void check_file_header(const std::filesystem::path& file);

/// What the open connection holds.
struct Inspection {
  bool empty = false;  // a fresh database: no schema objects, no application id
  int version = 0;
};

/// Reads application_id, user_version and whether the database is empty; throws
/// NotACatalogError for another application's database and SchemaTooNewError for a newer schema.
Inspection inspect(sqlite::Connection& connection);

/// Brings the database to `target_version` (<= kVersion) by running the migrations after its
/// current version, in one write transaction. When the database holds an older catalog, a copy
/// is first written with SQLite's online backup to `<file>.v<N>.bak`.
void migrate(sqlite::Connection& connection, int target_version);

/// The backup migrate() writes for a catalog of version `version`.
std::filesystem::path backup_path(const std::filesystem::path& file, int version);

}  // namespace chuteflow::db::schema
