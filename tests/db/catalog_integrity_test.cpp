// Files that are not (or no longer) catalogs, schema versions, migration, damaged artifacts.
// Each refusal must name the file and leave its bytes exactly as they were.
#include "db/catalog.h"
#include "db/query.h"
#include "db/schema.h"
#include "db/sqlite.h"

#include "tests/db/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace chuteflow::db {
namespace {

namespace fs = std::filesystem;
using testing::file_hash;
using testing::sample_bulk;
using testing::sample_key;
using testing::sample_outputs;
using testing::ScratchDirectory;

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

/// Expects open() to throw E whose message names the file (and contains `reason`), and the
/// file's bytes to be unchanged.
template <typename E>
void expect_refused(const fs::path& file, const std::string& reason) {
  const std::string before = file_hash(file);
  try {
    Catalog::open(file);
    FAIL() << "opened " << file;
  } catch (const E& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
  }
  EXPECT_EQ(file_hash(file), before) << "the refused file was modified";
}

/// A catalog with one committed stage, closed (its WAL checkpointed into the file).
ExecutionId make_catalog(const fs::path& file) {
  Catalog catalog = Catalog::open(file);
  const ExecutionId id = catalog.begin_execution(sample_key("sample"));
  StageOutputs outputs = sample_outputs(2000);
  outputs.fit->runs = {id};
  outputs.predictions[0].compared_run = id;
  const std::string state(5000, 'x');
  outputs.artifacts = {{"state", catalog.store_artifact("state", std::as_bytes(std::span(state)))}};
  catalog.commit_stage(id, outputs);
  return id;
}

TEST(CatalogIntegrity, ATextFileIsNotACatalog) {
  ScratchDirectory scratch("text");
  const fs::path file = scratch.path() / "notes.db";
  write_text(file, "theta = 26 degrees\nthis is not a database\n");
  expect_refused<NotACatalogError>(file, "not an SQLite database");
}

TEST(CatalogIntegrity, AnEmptyFileIsRefused) {
  ScratchDirectory scratch("empty");
  const fs::path file = scratch.path() / "empty.db";
  write_text(file, "");
  expect_refused<NotACatalogError>(file, "empty");
}

TEST(CatalogIntegrity, AnotherApplicationsSqliteDatabaseIsNotACatalog) {
  ScratchDirectory scratch("foreign");
  const fs::path file = scratch.path() / "foreign.db";
  {
    sqlite::Connection connection(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, {});
    connection.exec("CREATE TABLE songs (title TEXT); INSERT INTO songs VALUES ('x')");
  }
  expect_refused<NotACatalogError>(file, "another application");
}

TEST(CatalogIntegrity, ATruncatedCatalogIsRefused) {
  ScratchDirectory scratch("truncated");
  const fs::path file = scratch.path() / "chuteflow.db";
  make_catalog(file);
  const auto size = fs::file_size(file);
  ASSERT_GT(size, 8u * 4096u);  // several pages, so that half of it is a real truncation
  fs::resize_file(file, size / 2 / 4096 * 4096);
  expect_refused<NotACatalogError>(file, "truncated");
  fs::resize_file(file, 1000);  // inside the first page
  expect_refused<NotACatalogError>(file, "truncated");
  fs::resize_file(file, 50);  // inside the header
  expect_refused<NotACatalogError>(file, "truncated");
}

TEST(CatalogIntegrity, ANewerSchemaIsRefused) {
  ScratchDirectory scratch("newer");
  const fs::path file = scratch.path() / "chuteflow.db";
  make_catalog(file);
  {
    sqlite::Connection connection(file, SQLITE_OPEN_READWRITE, {});
    connection.exec("PRAGMA user_version = " + std::to_string(schema::kVersion + 1));
  }
  try {
    Catalog::open(file);
    FAIL() << "opened a newer schema";
  } catch (const SchemaTooNewError& error) {
    EXPECT_EQ(error.file_version(), schema::kVersion + 1);
    EXPECT_NE(std::string(error.what()).find(file.string()), std::string::npos);
  }
  expect_refused<SchemaTooNewError>(file, "newer");
}

TEST(CatalogIntegrity, AVersionOneCatalogIsBackedUpAndMigrated) {
  ScratchDirectory scratch("migrate");
  const fs::path file = scratch.path() / "chuteflow.db";
  {
    // A catalog as chuteflow wrote it at schema version 1, with rows the migration must keep.
    sqlite::Connection connection(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, {});
    connection.exec("PRAGMA journal_mode = WAL");
    schema::migrate(connection, 1);
    connection.exec(
        "INSERT INTO scene (hash, canonical_json) VALUES ('" + std::string(64, 'c') +
        "', '{\"n\":1}');"
        "INSERT INTO execution (id, stage, key_hash, config_json, input_hashes_json, "
        "engine_version, scene_hash, status, started_at, ended_at, threads, host, pid) VALUES "
        "(1, 'sample', 'k1', '{}', '[]', '0.0.9', '" +
        std::string(64, 'c') +
        "', 'done', 1000.0, 1010.0, 1, 'old-host', 42),"
        "(2, 'flow', 'k2', '{}', '[]', '0.0.9', NULL, 'running', 2000.0, NULL, 2, 'old-host', 43);"
        "INSERT INTO bulk_result (execution_id, theta_deg, theta_deg_err, layer_height, "
        "layer_height_err, e_n, e_n_err, inertial_number, inertial_number_err, phi, phi_err, mu, "
        "mu_err, n1_over_p, n1_over_p_err, n2_over_p, n2_over_p_err, box_x, box_z, "
        "particle_count) VALUES (1, 26, 0, 21, 0.1, 0.5, 0, 0.4, 0.01, 0.57, 0.003, 0.49, 0.002, "
        "0.02, 0.01, 0.1, 0.01, 20, 20, 8000)");
    EXPECT_EQ(connection.query_int("PRAGMA user_version"), 1);
  }
  OpenOptions read_only;
  read_only.read_only = true;
  EXPECT_THROW(Catalog::open(file, read_only), SchemaMigrationRequiredError);

  OpenOptions options;
  options.host = "new-host";
  Catalog catalog = Catalog::open(file, options);
  EXPECT_EQ(catalog.schema_version(), schema::kVersion);

  const fs::path backup = schema::backup_path(file, 1);
  EXPECT_EQ(backup, fs::path(file.string() + ".v1.bak"));
  ASSERT_TRUE(fs::exists(backup));
  {
    sqlite::Connection old(backup, SQLITE_OPEN_READONLY, {});
    EXPECT_EQ(old.query_int("PRAGMA user_version"), 1);
    EXPECT_EQ(old.query_int("SELECT count(*) FROM execution"), 2);
    EXPECT_EQ(old.query_int("SELECT count(*) FROM pragma_table_info('execution') "
                            "WHERE name = 'heartbeat_at'"),
              0);
  }

  const auto done = catalog.execution(ExecutionId{1});
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->status, Status::kDone);
  EXPECT_EQ(done->heartbeat_at, 1010.0);  // the migration fills the lease from the end time
  EXPECT_EQ(catalog.execution(ExecutionId{2})->heartbeat_at, 2000.0);
  const auto rows = catalog.bulk_rows();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].bulk.particle_count, 8000);
  EXPECT_EQ(rows[0].scene_hash, std::string(64, 'c'));

  // Version 2's additions work on the migrated file: the old running record from another host
  // without a heartbeat for decades is stale, and checkpoints can be recorded.
  const auto stale = catalog.recover_stale();
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0].id, ExecutionId{2});
  const ExecutionId id = catalog.begin_execution(sample_key("flow"));
  const std::string state = "state";
  const ArtifactRef checkpoint =
      catalog.store_artifact("checkpoint", std::as_bytes(std::span(state)));
  catalog.record_checkpoint(id, 1.0, checkpoint);
  EXPECT_EQ(catalog.checkpoints(id).size(), 1u);
}

/// Execution 1 of `stage`, done, as schema versions 2 to 4 store it.
void insert_done_execution(sqlite::Connection& connection, const std::string& stage) {
  connection.exec(
      "INSERT INTO execution (id, stage, key_hash, config_json, input_hashes_json, "
      "engine_version, status, started_at, ended_at, heartbeat_at, threads, host, pid) VALUES "
      "(1, '" +
      stage + "', 'k1', '{}', '[]', '0.1.0', 'done', 1000.0, 1010.0, 1010.0, 1, 'h', 42)");
}

TEST(CatalogIntegrity, AVersionTwoCatalogIsMigratedToBulkRowsWithAVerdict) {
  ScratchDirectory scratch("migrate3");
  const fs::path file = scratch.path() / "chuteflow.db";
  {
    // Version 2: only steady runs had bulk rows, and bulk_result had no verdict.
    sqlite::Connection connection(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, {});
    connection.exec("PRAGMA journal_mode = WAL");
    schema::migrate(connection, 2);
    insert_done_execution(connection, "sample");
    connection.exec(
        "INSERT INTO bulk_result (execution_id, theta_deg, theta_deg_err, layer_height, "
        "layer_height_err, e_n, e_n_err, inertial_number, inertial_number_err, phi, phi_err, mu, "
        "mu_err, n1_over_p, n1_over_p_err, n2_over_p, n2_over_p_err, box_x, box_z, "
        "particle_count) VALUES (1, 24, 0, 20, 0, 0.5, 0, 0.2, 0.01, 0.56, 0.003, 0.47, 0.002, "
        "0.01, 0.01, 0.18, 0.01, 10, 10, 2000)");
  }
  Catalog catalog = Catalog::open(file);
  EXPECT_EQ(catalog.schema_version(), schema::kVersion);
  ASSERT_TRUE(fs::exists(schema::backup_path(file, 2)));
  const auto old_row = catalog.bulk(ExecutionId{1});
  ASSERT_TRUE(old_row.has_value());
  EXPECT_EQ(old_row->verdict, "");  // written before the column existed
  EXPECT_EQ(old_row->mu.value, 0.47);

  // A non-steady run now has a row too: its verdict, its scene columns, NULL rheology.
  const ExecutionId accelerating = catalog.begin_execution(sample_key("sample", 1));
  StageOutputs outputs;
  outputs.status = Status::kAccelerating;
  BulkResult bulk = sample_bulk(38.0);
  bulk.inertial_number = bulk.phi = bulk.mu = bulk.n1_over_p = bulk.n2_over_p =
      Measured{std::nan(""), std::nan("")};
  bulk.verdict = "accelerating";
  outputs.bulk = bulk;
  catalog.commit_stage(accelerating, outputs);
  EXPECT_EQ(catalog.bulk(accelerating)->verdict, "accelerating");

  std::ostringstream rows;
  run_query(file, "bulk", "", QueryFormat::kJson, rows);
  const nlohmann::json table = nlohmann::json::parse(rows.str());
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(table[0].at("status"), "steady");  // derived from the done execution
  EXPECT_EQ(table[0].at("mu"), 0.47);
  EXPECT_EQ(table[1].at("status"), "accelerating");
  EXPECT_EQ(table[1].at("theta_deg"), 38.0);
  EXPECT_TRUE(table[1].at("I").is_null());
  EXPECT_TRUE(table[1].at("mu").is_null());
}

TEST(CatalogIntegrity, AVersionFourCatalogsFitsAreMigratedAsPointsFits) {
  ScratchDirectory scratch("migrate5");
  const fs::path file = scratch.path() / "chuteflow.db";
  {
    // Version 4: fit_result had no method; every fit then was a fit of the bulk points.
    sqlite::Connection connection(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, {});
    connection.exec("PRAGMA journal_mode = WAL");
    schema::migrate(connection, 4);
    insert_done_execution(connection, "fit");
    connection.exec(
        "INSERT INTO fit_result (id, execution_id, chi2, points, dof, chi2_per_dof, aic, bic, "
        "options_json, solver_report) VALUES (7, 1, 2.0, 4, 2, 1.0, 0, 0, '{}', '');"
        "INSERT INTO fit_law (id, fit_id, ordinal, law, model, chi2, points, dof) VALUES "
        "(3, 7, 0, 'friction', 'mk', 2.0, 4, 2);"
        "INSERT INTO fit_parameter (law_id, ordinal, fit_index, name, value, std_err, "
        "identifiable) VALUES (3, 0, 0, 'mu_s', 0.37, 0.01, 1)");
  }
  Catalog catalog = Catalog::open(file);
  EXPECT_EQ(catalog.schema_version(), schema::kVersion);
  ASSERT_TRUE(fs::exists(schema::backup_path(file, 4)));
  std::ostringstream rows;
  run_query(file, "fits", "", QueryFormat::kJson, rows);
  const nlohmann::json table = nlohmann::json::parse(rows.str());
  ASSERT_EQ(table.size(), 1u);
  EXPECT_EQ(table[0].at("method"), "points");
  EXPECT_EQ(table[0].at("value"), 0.37);
}

TEST(CatalogIntegrity, ADamagedArtifactIsDetectedByItsHashAndTheCatalogIsUnchanged) {
  ScratchDirectory scratch("damaged");
  const fs::path file = scratch.path() / "chuteflow.db";
  const ExecutionId id = make_catalog(file);
  std::string hash;
  fs::path artifact;
  {
    Catalog catalog = Catalog::open(file);
    hash = catalog.artifacts(id).at(0).artifact.hash;
    artifact = catalog.artifact_path(hash);
  }
  {
    std::fstream damage(artifact, std::ios::in | std::ios::out | std::ios::binary);
    damage.seekp(1234);
    damage.put('y');
  }
  const std::string before = file_hash(file);
  {
    Catalog catalog = Catalog::open(file);
    try {
      catalog.read_artifact(hash);
      FAIL() << "damaged artifact read";
    } catch (const CorruptArtifactError& error) {
      EXPECT_EQ(error.file(), artifact);
      EXPECT_NE(std::string(error.what()).find(artifact.string()), std::string::npos);
      EXPECT_NE(std::string(error.what()).find(hash), std::string::npos);
    }
    EXPECT_TRUE(catalog.has_artifact(hash));
    EXPECT_EQ(catalog.execution(id)->status, Status::kDone);
    fs::remove(artifact);
    EXPECT_THROW(catalog.read_artifact(hash), ArtifactNotFoundError);
  }
  EXPECT_EQ(file_hash(file), before);
}

TEST(CatalogIntegrity, CheckReportsDamagedAndMissingArtifactsAndAlteredIdentities) {
  ScratchDirectory scratch("check");
  const fs::path file = scratch.path() / "chuteflow.db";
  const ExecutionId id = make_catalog(file);
  {
    Catalog catalog = Catalog::open(file);
    const CheckReport healthy = catalog.check();
    EXPECT_TRUE(healthy.ok());
    EXPECT_EQ(healthy.artifacts_checked, 1);
    EXPECT_EQ(healthy.executions_checked, 1);
    const fs::path artifact = catalog.artifact_path(catalog.artifacts(id).at(0).artifact.hash);
    std::fstream damage(artifact, std::ios::in | std::ios::out | std::ios::binary);
    damage.put('z');
  }
  {
    sqlite::Connection raw(file, SQLITE_OPEN_READWRITE, {});
    raw.exec("UPDATE execution SET config_json = '{\"theta_deg\":27}'");
  }
  Catalog catalog = Catalog::open(file);
  const CheckReport damaged = catalog.check();
  EXPECT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.corrupt_artifacts.size(), 1u);
  EXPECT_EQ(damaged.key_mismatches, std::vector<ExecutionId>{id});
  EXPECT_TRUE(catalog.check(false).corrupt_artifacts.empty());  // size-only check cannot see it
  fs::remove(catalog.artifact_path(damaged.corrupt_artifacts[0]));
  EXPECT_EQ(catalog.check(false).missing_artifacts.size(), 1u);
}

TEST(CatalogIntegrity, MalformedHashesAreRefusedBeforeTouchingTheStore) {
  ScratchDirectory scratch("hash");
  Catalog catalog = Catalog::open(scratch.path() / "c.db");
  EXPECT_THROW(catalog.read_artifact("../../etc/passwd"), InvalidArgumentError);
  EXPECT_THROW(catalog.artifact_path(std::string(64, 'G')), InvalidArgumentError);
}

TEST(CatalogIntegrity, QuickCheckPassesOnAHealthyCatalog) {
  ScratchDirectory scratch("quick");
  const fs::path file = scratch.path() / "chuteflow.db";
  make_catalog(file);
  OpenOptions verify;
  verify.verify_integrity = true;
  EXPECT_NO_THROW(Catalog::open(file, verify));
}

}  // namespace
}  // namespace chuteflow::db
