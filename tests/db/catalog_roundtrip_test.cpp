// Write → read → compare for every record kind, and the rules of an execution's life.
// Doubles are compared exactly: SQLite stores IEEE-754 doubles bit for bit, so any difference
// would be a defect, not rounding.
#include "db/canonical_json.h"
#include "db/catalog.h"

#include "tests/db/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace chuteflow::db {
namespace {

using testing::sample_bulk;
using testing::sample_key;
using testing::sample_outputs;
using testing::ScratchDirectory;
namespace fs = std::filesystem;

std::vector<std::byte> random_bytes(std::size_t size, unsigned seed) {
  std::mt19937 generator(seed);
  std::vector<std::byte> bytes(size);
  for (auto& byte : bytes) byte = static_cast<std::byte>(generator() & 0xff);
  return bytes;
}

class CatalogRoundTrip : public ::testing::Test {
 protected:
  ScratchDirectory scratch_{"roundtrip"};
  std::filesystem::path file_ = scratch_.path() / "chuteflow.db";
  Catalog catalog_ = Catalog::open(file_);
};

TEST_F(CatalogRoundTrip, NewCatalogHasTheCurrentSchemaAndAStoreBesideIt) {
  EXPECT_EQ(catalog_.schema_version(), 5);
  EXPECT_EQ(catalog_.store_directory(), std::filesystem::path(file_.string() + ".store"));
  EXPECT_TRUE(catalog_.executions().empty());
}

TEST_F(CatalogRoundTrip, ScenesAreStoredCanonicallyAndIdempotently) {
  const nlohmann::json scene = {{"particles", 8000}, {"box", {{"x", 20.0}, {"z", 20.0}}}};
  const std::string hash = catalog_.put_scene(scene);
  EXPECT_EQ(hash, content_hash(scene));
  EXPECT_EQ(
      catalog_.put_scene(nlohmann::json::parse(R"({"box":{"z":20,"x":20},"particles":8000})")),
      hash);
  EXPECT_EQ(catalog_.scene(hash), scene);
  EXPECT_FALSE(catalog_.scene(std::string(64, '0')).has_value());
}

TEST_F(CatalogRoundTrip, ExecutionIsRecordedRunningWithItsIdentity) {
  const std::string scene = catalog_.put_scene({{"n", 1}});
  const ExecutionKey key = sample_key("flow");
  const ExecutionId id = catalog_.begin_execution(key, {4, scene});
  const auto execution = catalog_.execution(id);
  ASSERT_TRUE(execution.has_value());
  EXPECT_EQ(execution->key, key);
  EXPECT_EQ(execution->key_hash, key.key_hash());
  EXPECT_EQ(execution->scene_hash, scene);
  EXPECT_EQ(execution->status, Status::kRunning);
  EXPECT_EQ(execution->threads, 4);
  EXPECT_EQ(execution->pid, static_cast<std::int64_t>(::getpid()));
  EXPECT_FALSE(execution->host.empty());
  EXPECT_FALSE(execution->ended_at.has_value());
  EXPECT_EQ(catalog_.find_execution(key.key_hash()), execution);
}

TEST_F(CatalogRoundTrip, EveryRecordKindOfACommittedStageReadsBackEqual) {
  const ExecutionId dem_run = catalog_.begin_execution(sample_key("sample", 1));
  catalog_.commit_stage(dem_run, StageOutputs{});
  const ExecutionId id = catalog_.begin_execution(sample_key("sample", 2), {2, std::nullopt});
  StageOutputs outputs = sample_outputs();
  outputs.fit->runs = {dem_run};
  outputs.predictions[0].compared_run = dem_run;
  const auto state = random_bytes(300'000, 1);
  const auto frame = random_bytes(1000, 2);
  outputs.artifacts = {{"settled_state", catalog_.store_artifact("state", state)},
                       {"profile_frame/0", catalog_.store_artifact("profile_frame", frame)}};
  catalog_.commit_stage(id, outputs);

  EXPECT_EQ(catalog_.outputs(id), outputs);
  EXPECT_EQ(catalog_.time_series(id, "flow"), outputs.time_series[0]);
  EXPECT_FALSE(catalog_.time_series(id, "missing").has_value());
  EXPECT_EQ(catalog_.profile(id, "steady"), outputs.profiles[0]);
  EXPECT_EQ(catalog_.profiles(id), outputs.profiles);  // prediction profiles are not the run's
  EXPECT_EQ(catalog_.bulk(id), outputs.bulk);
  EXPECT_EQ(catalog_.spectra(id), outputs.spectra);
  EXPECT_EQ(catalog_.predictions(id), outputs.predictions);
  EXPECT_EQ(catalog_.scalars(id), outputs.scalars);
  const auto fit = catalog_.fit_of(id);
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->execution, id);
  EXPECT_EQ(fit->result, *outputs.fit);
  EXPECT_EQ(catalog_.fit(fit->id), fit);
  EXPECT_EQ(catalog_.fits(), std::vector<FitRecord>{*fit});
  EXPECT_EQ(catalog_.read_artifact(outputs.artifacts[0].artifact.hash), state);
  EXPECT_EQ(catalog_.read_artifact(outputs.artifacts[1].artifact.hash), frame);

  const auto execution = catalog_.execution(id);
  EXPECT_EQ(execution->status, Status::kDone);
  EXPECT_EQ(execution->wall_time, outputs.wall_time);
  EXPECT_EQ(execution->particle_steps_per_second, outputs.particle_steps_per_second);
  ASSERT_TRUE(execution->ended_at.has_value());
  EXPECT_GE(*execution->ended_at, execution->started_at);
}

TEST_F(CatalogRoundTrip, SurvivesReopeningTheFile) {
  const ExecutionId id = catalog_.begin_execution(sample_key("sample"));
  const StageOutputs outputs = sample_outputs();
  StageOutputs stored = outputs;
  stored.fit->runs = {id};
  stored.predictions[0].compared_run = id;
  catalog_.commit_stage(id, stored);
  catalog_ = Catalog::open(file_);
  EXPECT_EQ(catalog_.outputs(id), stored);
}

TEST_F(CatalogRoundTrip, LongSeriesAndNaNValuesRoundTrip) {
  const ExecutionId id = catalog_.begin_execution(sample_key("flow"));
  StageOutputs outputs;
  outputs.time_series = {testing::sample_series("flow", 100'000)};
  outputs.scalars = {{"undefined", {std::nan(""), 0.0}}};
  catalog_.commit_stage(id, outputs);
  EXPECT_EQ(catalog_.time_series(id, "flow"), outputs.time_series[0]);
  const auto scalars = catalog_.scalars(id);
  ASSERT_EQ(scalars.size(), 1u);
  EXPECT_TRUE(std::isnan(scalars[0].measured.value));  // NaN is stored as NULL, read as NaN
}

TEST_F(CatalogRoundTrip, BulkRowsFilterByAngleStatusAndExecution) {
  std::vector<ExecutionId> ids;
  for (const double theta : {22.0, 26.0, 30.0}) {
    const ExecutionId id = catalog_.begin_execution(sample_key("sample", static_cast<int>(theta)));
    StageOutputs outputs;
    outputs.bulk = sample_bulk(theta);
    outputs.status = theta > 29.0 ? Status::kAccelerating : Status::kDone;
    catalog_.commit_stage(id, outputs);
    ids.push_back(id);
  }
  EXPECT_EQ(catalog_.bulk_rows().size(), 2u);  // default: done only
  BulkFilter range;
  range.theta_min_deg = 24.0;
  range.theta_max_deg = 31.0;
  range.statuses = {Status::kDone, Status::kAccelerating};
  const auto rows = catalog_.bulk_rows(range);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].execution, ids[1]);
  EXPECT_EQ(rows[0].bulk, sample_bulk(26.0));
  EXPECT_EQ(rows[1].status, Status::kAccelerating);
  BulkFilter one;
  one.executions = {ids[0]};
  ASSERT_EQ(catalog_.bulk_rows(one).size(), 1u);
  EXPECT_EQ(catalog_.bulk_rows(one)[0].bulk.theta_deg.value, 22.0);
}

TEST_F(CatalogRoundTrip, StoringTheSameContentTwiceGivesOneFile) {
  const auto bytes = random_bytes(4096, 3);
  const ArtifactRef first = catalog_.store_artifact("checkpoint", bytes);
  const ArtifactRef second = catalog_.store_artifact("checkpoint", bytes);
  EXPECT_EQ(first, second);
  EXPECT_EQ(first.size, 4096);
  EXPECT_TRUE(std::filesystem::exists(catalog_.artifact_path(first.hash)));
  EXPECT_FALSE(catalog_.has_artifact(first.hash));  // not trusted before a commit
  EXPECT_THROW(catalog_.read_artifact(first.hash), ArtifactNotFoundError);
}

TEST_F(CatalogRoundTrip, InvalidOutputsAreRefusedAndNothingIsWritten) {
  const ExecutionId id = catalog_.begin_execution(sample_key("flow"));
  StageOutputs outputs = sample_outputs();
  outputs.fit->runs = {id};
  outputs.predictions[0].compared_run = id;
  outputs.time_series[0].columns[1].values.pop_back();
  try {
    catalog_.commit_stage(id, outputs);
    FAIL() << "unequal columns accepted";
  } catch (const InvalidArgumentError& error) {
    EXPECT_NE(std::string(error.what()).find("outputs.time_series[0].columns[1] ('ke')"),
              std::string::npos)
        << error.what();
  }
  StageOutputs missing_artifact;
  missing_artifact.artifacts = {{"state", {std::string(64, 'f'), "state", 10}}};
  EXPECT_THROW(catalog_.commit_stage(id, missing_artifact), ArtifactNotFoundError);
  EXPECT_EQ(catalog_.execution(id)->status, Status::kRunning);
  StageOutputs nothing;
  nothing.status = Status::kRunning;
  EXPECT_EQ(catalog_.outputs(id), nothing);
}

TEST_F(CatalogRoundTrip, AFinishedExecutionAcceptsNoFurtherOutputs) {
  const ExecutionId id = catalog_.begin_execution(sample_key("flow"));
  catalog_.mark_failed(id, Status::kUnstable, "kinetic energy above 1e6");
  const auto execution = catalog_.execution(id);
  EXPECT_EQ(execution->status, Status::kUnstable);
  EXPECT_EQ(execution->message, "kinetic energy above 1e6");
  EXPECT_THROW(catalog_.commit_stage(id, StageOutputs{}), RecordStateError);
  EXPECT_THROW(catalog_.mark_failed(id, Status::kFailed, "again"), RecordStateError);
  EXPECT_THROW(catalog_.mark_failed(ExecutionId{999}, Status::kFailed, "x"), RecordStateError);
  const ExecutionId other = catalog_.begin_execution(sample_key("flow", 1));
  EXPECT_THROW(catalog_.mark_failed(other, Status::kDone, "x"), InvalidArgumentError);
}

TEST_F(CatalogRoundTrip, FindExecutionPrefersTheLatestSuccessOverALaterFailure) {
  const ExecutionKey key = sample_key("flow");
  const ExecutionId done = catalog_.begin_execution(key);
  catalog_.commit_stage(done, StageOutputs{});
  const ExecutionId failed = catalog_.begin_execution(key);
  catalog_.mark_failed(failed, Status::kFailed, "disk full");
  EXPECT_EQ(catalog_.find_execution(key.key_hash())->id, done);
  EXPECT_FALSE(catalog_.find_execution(std::string(64, '0')).has_value());
  ExecutionFilter failures;
  failures.statuses = {Status::kFailed};
  ASSERT_EQ(catalog_.executions(failures).size(), 1u);
  EXPECT_EQ(catalog_.executions(failures)[0].id, failed);
}

TEST_F(CatalogRoundTrip, ALiveRunningExecutionBlocksASecondWithTheSameKey) {
  const ExecutionKey key = sample_key("flow");
  catalog_.begin_execution(key);  // this process is alive, so it is not stale
  EXPECT_THROW(catalog_.begin_execution(key), ExecutionInProgressError);
  EXPECT_NO_THROW(catalog_.begin_execution(sample_key("flow", 7)));
}

TEST_F(CatalogRoundTrip, ARunOnAnotherHostIsStaleOnlyAfterItsLease) {
  OpenOptions node_a;
  node_a.host = "node-a";
  Catalog writer = Catalog::open(file_, node_a);
  const ExecutionKey key = sample_key("flow");
  const ExecutionId id = writer.begin_execution(key);

  OpenOptions patient;
  patient.host = "node-b";
  patient.lease_timeout = std::chrono::hours(1);
  EXPECT_TRUE(Catalog::open(file_, patient).recover_stale().empty());

  OpenOptions impatient = patient;
  impatient.lease_timeout = std::chrono::milliseconds(0);
  Catalog other = Catalog::open(file_, impatient);
  const auto stale = other.recover_stale();
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0].id, id);
  const auto execution = other.execution(id);
  EXPECT_EQ(execution->status, Status::kFailed);
  EXPECT_EQ(execution->message.rfind("interrupted", 0), 0u) << execution->message;
  EXPECT_THROW(writer.commit_stage(id, StageOutputs{}), RecordStateError);
}

TEST_F(CatalogRoundTrip, CheckpointsOfAnInterruptedRunAreTheResumePoint) {
  OpenOptions node_a;
  node_a.host = "node-a";
  Catalog writer = Catalog::open(file_, node_a);
  const ExecutionKey key = sample_key("flow");
  const ExecutionId id = writer.begin_execution(key);
  const ArtifactRef early = writer.store_artifact("checkpoint", random_bytes(100, 4));
  const ArtifactRef late = writer.store_artifact("checkpoint", random_bytes(100, 5));
  writer.record_checkpoint(id, 10.0, early);
  writer.record_checkpoint(id, 20.0, late);
  EXPECT_EQ(writer.checkpoints(id).size(), 2u);
  EXPECT_TRUE(writer.has_artifact(late.hash));                         // trusted at once
  EXPECT_TRUE(writer.resume_points(key.key_hash()).empty());  // still running

  OpenOptions node_b;
  node_b.host = "node-b";
  node_b.lease_timeout = std::chrono::milliseconds(0);
  Catalog resumer = Catalog::open(file_, node_b);
  const ExecutionId next = resumer.begin_execution(key);  // marks the stale run failed first
  EXPECT_NE(next, id);
  const std::vector<Checkpoint> resume = resumer.resume_points(key.key_hash());
  ASSERT_EQ(resume.size(), 2u);
  EXPECT_EQ(resume[0], (Checkpoint{id, 20.0, late}));
  EXPECT_EQ(resume[1], (Checkpoint{id, 10.0, early}));

  // A damaged checkpoint set aside is never offered again; the earlier one is next.
  resumer.set_aside_checkpoint(resume[0]);
  const std::vector<Checkpoint> left = resumer.resume_points(key.key_hash());
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0], resume[1]);
  EXPECT_FALSE(resumer.has_artifact(late.hash));
  EXPECT_TRUE(resumer.has_artifact(early.hash));
  EXPECT_TRUE(resumer.check().ok());
}

TEST_F(CatalogRoundTrip, GcRemovesOnlyUntrustedFiles) {
  const ExecutionId id = catalog_.begin_execution(sample_key("flow"));
  const ArtifactRef kept = catalog_.store_artifact("state", random_bytes(64, 6));
  const ArtifactRef orphan = catalog_.store_artifact("state", random_bytes(64, 7));
  StageOutputs outputs;
  outputs.artifacts = {{"state", kept}};
  catalog_.commit_stage(id, outputs);
  EXPECT_EQ(catalog_.gc(std::chrono::hours(1)).orphan_files, 0);  // too young to remove
  const GcReport report = catalog_.gc(std::chrono::seconds(0));
  EXPECT_EQ(report.orphan_files, 1);
  EXPECT_EQ(report.bytes_removed, 64);
  EXPECT_FALSE(std::filesystem::exists(catalog_.artifact_path(orphan.hash)));
  EXPECT_EQ(catalog_.read_artifact(kept.hash).size(), 64u);
}

TEST(CatalogOpen, ReadOnlyCatalogRefusesWritesAndMissingFiles) {
  ScratchDirectory scratch("readonly");
  const auto file = scratch.path() / "c.db";
  OpenOptions read_only;
  read_only.read_only = true;
  EXPECT_THROW(Catalog::open(file, read_only), NotACatalogError);
  OpenOptions no_create;
  no_create.create_if_missing = false;
  EXPECT_THROW(Catalog::open(file, no_create), NotACatalogError);
  Catalog::open(file).put_scene({{"a", 1}});
  Catalog reader = Catalog::open(file, read_only);
  EXPECT_TRUE(reader.scene(content_hash({{"a", 1}})).has_value());
  EXPECT_THROW(reader.put_scene({{"b", 2}}), StorageError);
  EXPECT_THROW(reader.begin_execution(sample_key("flow")), StorageError);
}

TEST(CatalogOpen, ARelativePathIsResolvedWhenOpened) {
  ScratchDirectory scratch("relative");
  const fs::path original = fs::current_path();
  fs::current_path(scratch.path());
  Catalog catalog = Catalog::open("chuteflow.db");
  fs::current_path(original);  // the store must still be found after a change of directory
  EXPECT_EQ(catalog.path(), scratch.path() / "chuteflow.db");
  const ExecutionId id = catalog.begin_execution(sample_key("flow"));
  const auto bytes = random_bytes(10, 8);
  StageOutputs outputs;
  outputs.artifacts = {{"state", catalog.store_artifact("state", bytes)}};
  catalog.commit_stage(id, outputs);
  EXPECT_EQ(catalog.read_artifact(outputs.artifacts[0].artifact.hash), bytes);
  EXPECT_TRUE(fs::exists(scratch.path() / "chuteflow.db.store"));
}

TEST(CatalogOpen, OptionsAreValidated) {
  OpenOptions options;
  options.lease_timeout = std::chrono::milliseconds(-1);
  try {
    options.validate();
    FAIL() << "negative lease accepted";
  } catch (const InvalidArgumentError& error) {
    EXPECT_NE(std::string(error.what()).find("lease_timeout"), std::string::npos);
  }
}

}  // namespace
}  // namespace chuteflow::db
