// The SLURM executor's planning without a cluster: how stage executions group into sbatch
// submissions (job arrays, afterok / aftercorr), the --dry-run commands, and the merge of a
// job's shard into the main catalog through db's import (real SQLite files).
#include "pipeline/slurm_executor.h"
#include "pipeline/shard_merge.h"

#include "db/errors.h"
#include "tests/db/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

namespace chuteflow::pipeline {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

Invocation stage(const std::string& program, const std::string& name,
                 std::vector<std::string> after = {}, int threads = 1) {
  Invocation invocation;
  invocation.name = name;
  invocation.argv = {"/bin/" + program, "--request", name + ".json"};
  invocation.threads = threads;
  invocation.after = std::move(after);
  invocation.log = "/tmp/logs/" + program + "-" + std::to_string(name.size()) + ".log";
  return invocation;
}

TEST(PlanBatches, ASweepBecomesAnArrayAndItsDependentsFollowTaskByTask) {
  const std::vector<Invocation> ready = {
      stage("settle", "settle A"),
      stage("flow", "flow 22", {"11"}),
      stage("flow", "flow 26", {"11"}),
      stage("sample", "sample 22", {"12_0"}),
      stage("sample", "sample 26", {"12_1"}),
      stage("fit", "fit", {"13_1", "13_0"}),
  };
  const std::vector<Batch> batches = plan_batches(ready, true);
  ASSERT_EQ(batches.size(), 4u);
  EXPECT_THAT(batches[0].members, ElementsAre(0u));
  EXPECT_TRUE(batches[0].tasks.empty());
  EXPECT_EQ(batches[0].dependency, "");
  EXPECT_THAT(batches[1].members, ElementsAre(1u, 2u));
  EXPECT_THAT(batches[1].tasks, ElementsAre(0, 1));
  EXPECT_EQ(batches[1].dependency, "afterok:11");
  EXPECT_THAT(batches[2].tasks, ElementsAre(0, 1));
  EXPECT_EQ(batches[2].dependency, "aftercorr:12");  // sample 26 waits for flow 26 only
  EXPECT_TRUE(batches[3].tasks.empty());
  EXPECT_EQ(batches[3].dependency, "afterok:13_0:13_1");
}

TEST(PlanBatches, TasksKeepTheirUpstreamIdsAndOnlyLikeStagesShareAnArray) {
  const std::vector<Invocation> ready = {
      stage("flow", "flow A", {"11"}),  // own settle: a plain job
      stage("flow", "flow B", {"12"}),  // another settle: another plain job
      stage("sample", "sample 22", {"13_0"}),
      stage("sample", "sample 30", {"13_2"}),   // tasks 0 and 2 of array 13
      stage("sample", "sample 22'", {"13_0"}),  // task 0 is taken: on its own
      stage("sample", "sample 4t", {"13_1"}, 4),
  };
  const std::vector<Batch> batches = plan_batches(ready, true);
  ASSERT_EQ(batches.size(), 5u);
  EXPECT_EQ(batches[0].dependency, "afterok:11");
  EXPECT_EQ(batches[1].dependency, "afterok:12");
  EXPECT_THAT(batches[2].members, ElementsAre(2u, 3u));
  EXPECT_THAT(batches[2].tasks, ElementsAre(0, 2));
  EXPECT_EQ(array_spec(batches[2].tasks), "0,2");
  EXPECT_THAT(batches[3].members, ElementsAre(4u));
  EXPECT_EQ(batches[3].dependency, "afterok:13_0");
  EXPECT_THAT(batches[4].members, ElementsAre(5u));  // 4 threads: not like the others
  EXPECT_EQ(array_spec({3, 4, 5}), "3-5");
}

TEST(PlanBatches, WithoutArraysEveryStageIsItsOwnJob) {
  const std::vector<Invocation> ready = {stage("flow", "flow 22", {"11"}),
                                         stage("flow", "flow 26", {"11"})};
  const std::vector<Batch> batches = plan_batches(ready, false);
  ASSERT_EQ(batches.size(), 2u);
  EXPECT_TRUE(batches[0].tasks.empty());
  EXPECT_EQ(batches[1].dependency, "afterok:11");
}

TEST(SlurmExecutor, DryRunPrintsTheArraySubmissionsAndWritesNothing) {
  db::testing::ScratchDirectory scratch("slurm-dry");
  std::ostringstream out;
  SlurmSpec spec;
  spec.partition = "short";
  SlurmExecutor executor(spec, scratch.path() / "slurm", out);
  executor.describe(stage("settle", "settle A"), {});
  executor.describe(stage("flow", "flow 22"), {"settle A"});
  executor.describe(stage("flow", "flow 26"), {"settle A"});
  executor.describe(stage("sample", "sample 22"), {"flow 22"});
  const std::vector<std::string> lines = executor.describe_submissions();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_THAT(lines[0], HasSubstr("J1: sbatch --parsable '--job-name=cf-settle A'"));
  EXPECT_THAT(lines[0], HasSubstr("--partition=short"));
  EXPECT_THAT(lines[1], HasSubstr("--array=0-1 '--job-name=cf-flow[2]'"));
  EXPECT_THAT(lines[1], HasSubstr("--dependency=afterok:J1 --kill-on-invalid-dep=yes"));
  EXPECT_THAT(lines[1], HasSubstr("# J2_0 flow 22, J2_1 flow 26"));
  EXPECT_THAT(lines[2], HasSubstr("--dependency=afterok:J2_0"));  // one sample: a plain job
  EXPECT_FALSE(std::filesystem::exists(scratch.path() / "slurm"));
  EXPECT_TRUE(out.str().empty());
}

TEST(SlurmStates, EachSlurmStateMapsToTheRunnersState) {
  EXPECT_EQ(job_state_from_slurm("PENDING"), JobState::kPending);
  EXPECT_EQ(job_state_from_slurm("RUNNING"), JobState::kRunning);
  EXPECT_EQ(job_state_from_slurm("COMPLETING"), JobState::kRunning);  // not merged yet
  EXPECT_EQ(job_state_from_slurm("COMPLETED"), JobState::kSucceeded);
  EXPECT_EQ(job_state_from_slurm("CANCELLED by 0"), JobState::kCancelled);
  EXPECT_EQ(job_state_from_slurm("TIMEOUT"), JobState::kTimedOut);
  EXPECT_EQ(job_state_from_slurm("FAILED"), JobState::kFailed);
  EXPECT_EQ(job_state_from_slurm("OUT_OF_MEMORY"), JobState::kFailed);
  EXPECT_EQ(job_state_from_slurm("NODE_FAIL"), JobState::kFailed);
}

class ShardMerge : public ::testing::Test {
 protected:
  void SetUp() override {
    db::Catalog main = db::Catalog::open(main_file_);
    const db::ExecutionId unrelated = main.begin_execution(db::testing::sample_key("settle"));
    main.commit_stage(unrelated, db::StageOutputs{});  // main's ids differ from the shard's
    sample_ = main.begin_execution(db::testing::sample_key("sample"));
    db::StageOutputs sampled;
    sampled.bulk = db::testing::sample_bulk(26.0);
    main.commit_stage(sample_, sampled);

    // The fit job read its runs from the main catalog and wrote its shard.
    db::Catalog shard = db::Catalog::open(shard_file_);
    const db::ExecutionId interrupted = shard.begin_execution(db::testing::sample_key("fit"));
    shard.mark_failed(interrupted, db::Status::kFailed, "interrupted");
    const db::ExecutionId fit = shard.begin_execution(db::testing::sample_key("fit"));
    db::StageOutputs fitted = db::testing::sample_outputs();
    fitted.predictions.clear();
    fitted.fit->runs = {sample_};
    const std::string table(2000, 'f');
    fitted.artifacts = {{"fit", shard.store_artifact("fit", std::as_bytes(std::span(table)))}};
    shard.commit_stage(fit, fitted);
    fit_hash_ = fitted.artifacts[0].artifact.hash;
  }

  db::testing::ScratchDirectory scratch_{"shard-merge"};
  std::filesystem::path main_file_ = scratch_.path() / "main.db";
  std::filesystem::path shard_file_ = scratch_.path() / "fit-shard.db";
  db::ExecutionId sample_;
  std::string fit_hash_;
};

TEST_F(ShardMerge, ImportsTheFinishedRunWithIdsOfTheMainCatalogOnce) {
  db::Catalog main = db::Catalog::open(main_file_);
  const db::Catalog shard = db::Catalog::open(shard_file_);
  const MergeReport report = merge_shard(main, shard);
  EXPECT_EQ(report.merged, 1);
  EXPECT_EQ(report.skipped, 1);  // the interrupted attempt stays out of the main catalog
  const auto fit = main.find_execution(shard.executions().back().key_hash);
  ASSERT_TRUE(fit);
  EXPECT_EQ(fit->status, db::Status::kDone);
  EXPECT_EQ(main.fit_of(fit->id)->result.runs, std::vector<db::ExecutionId>{sample_});
  EXPECT_EQ(main.read_artifact(fit_hash_).size(), 2000u);
  EXPECT_EQ(main.executions().size(), 3u);

  const MergeReport again = merge_shard(main, shard);
  EXPECT_EQ(again.merged, 0);
  EXPECT_EQ(main.executions().size(), 3u);
  EXPECT_TRUE(main.check().ok());
}

TEST_F(ShardMerge, ACorruptArtifactIsRefusedAndTheMainCatalogStaysAsItWas) {
  const std::string before = db::testing::file_hash(main_file_);
  {
    const db::Catalog shard = db::Catalog::open(shard_file_);
    std::ofstream(shard.artifact_path(fit_hash_), std::ios::binary | std::ios::trunc) << "bad";
  }
  db::Catalog main = db::Catalog::open(main_file_);
  const db::Catalog shard = db::Catalog::open(shard_file_);
  EXPECT_THROW(merge_shard(main, shard), db::CorruptArtifactError);
  EXPECT_EQ(main.executions().size(), 2u);
  EXPECT_FALSE(main.has_artifact(fit_hash_));
  EXPECT_EQ(db::testing::file_hash(main_file_), before);
}

}  // namespace
}  // namespace chuteflow::pipeline
