// The planner against a real catalog file with fake stages: a fake stage "runs" a node by
// recording a done execution with an artifact derived from its key, exactly as a stage commits.
// Checks: stable keys; a key changes iff config, input or engine version changes; the plan says
// why a node runs; after a one-parameter change only that node and its dependents run.
#include "pipeline/errors.h"
#include "pipeline/plan.h"
#include "pipeline/resolve.h"
#include "pipeline/runner.h"
#include "pipeline/stage_registry.h"
#include "pipeline/workflow.h"

#include "db/catalog.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

namespace chuteflow::pipeline {
namespace {

using ::testing::HasSubstr;

ParsedConfig identity_config(StageKind, const nlohmann::json& config) {
  return {config, config};
}

std::vector<db::ExecutionId> all_runs(const db::Catalog&, const std::string&,
                                      const std::vector<db::ExecutionId>& candidates) {
  return candidates;
}

nlohmann::json workflow_json() {
  return nlohmann::json::parse(R"({
    "name": "fake",
    "scene": {"particle_count": 200, "friction": 0.5},
    "flow": {"theta_deg": 26, "duration": 5},
    "studies": [{"vary": {"flow.theta_deg": [22, 26, 30]}}],
    "fits": [{"name": "all", "models": ["mk"]}],
    "report": {"enabled": false}
  })");
}

class PlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() /
            ("chuteflow-planner-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db");
    std::filesystem::remove(path_);
    catalog_.emplace(db::Catalog::open(path_));
  }
  void TearDown() override {
    catalog_.reset();
    std::filesystem::remove_all(path_.string() + ".store");
    for (const char* suffix : {"", "-wal", "-shm"})
      std::filesystem::remove(path_.string() + suffix);
  }

  std::vector<Resolution> resolve(const Plan& plan, const std::string& engine = "1.0") {
    CatalogStack stack(*catalog_);
    Resolver resolver(stack, identity_config, all_runs, engine);
    return resolve_plan(plan, resolver);
  }

  /// Runs every node that must run, in plan order, as a fake stage; returns their titles.
  std::vector<std::string> run_fake(const Plan& plan, const std::string& engine = "1.0") {
    std::vector<std::string> ran;
    for (const PlanNode& node : plan.nodes) {
      CatalogStack stack(*catalog_);
      Resolver resolver(stack, identity_config, all_runs, engine);
      const Resolution& r = resolver.resolve(node.request);
      if (r.state != ResolutionState::kToRun) continue;
      const db::ExecutionId id = catalog_->begin_execution(r.key);
      db::StageOutputs outputs;
      const std::string bytes = "artifact of " + r.key_hash;
      outputs.artifacts.push_back(
          {"out", catalog_->store_artifact("state",
                                           std::as_bytes(std::span(bytes.data(), bytes.size())))});
      catalog_->commit_stage(id, outputs);
      ran.push_back(node.request.title());
    }
    return ran;
  }

  std::filesystem::path path_;
  std::optional<db::Catalog> catalog_;
};

TEST_F(PlannerTest, KeyIsStableAndChangesOnlyWithItsIdentity) {
  const Plan plan = build_plan(parse_workflow(workflow_json(), "w"));
  const auto first = resolve(plan);
  const auto again = resolve(plan);
  ASSERT_EQ(first[0].state, ResolutionState::kToRun);  // the settle: no input
  EXPECT_EQ(first[0].key_hash, again[0].key_hash);
  EXPECT_EQ(first[0].key_hash.size(), 64u);
  EXPECT_NE(resolve(plan, "2.0")[0].key_hash, first[0].key_hash);  // engine version

  nlohmann::json reordered = workflow_json();  // same content, keys in another order
  reordered["scene"] = nlohmann::json::parse(R"({"friction": 0.5, "particle_count": 200})");
  EXPECT_EQ(resolve(build_plan(parse_workflow(reordered, "w")))[0].key_hash, first[0].key_hash);

  nlohmann::json changed = workflow_json();
  changed["scene"]["friction"] = 0.4;
  EXPECT_NE(resolve(build_plan(parse_workflow(changed, "w")))[0].key_hash, first[0].key_hash);
}

TEST_F(PlannerTest, DownstreamWaitsUntilItsInputExistsThenGetsAKeyFromIt) {
  const Plan plan = build_plan(parse_workflow(workflow_json(), "w"));
  const auto before = resolve(plan);
  EXPECT_EQ(before[1].state, ResolutionState::kWaiting);
  EXPECT_THAT(before[1].reason, HasSubstr("waits on settle"));
  run_fake(plan);
  const auto after = resolve(plan);
  for (const Resolution& r : after) EXPECT_EQ(r.state, ResolutionState::kUpToDate) << r.reason;
  // A flow's key holds its input's key hash and artifact hash.
  EXPECT_EQ(after[1].key.input_hashes.size(), 2u);
  EXPECT_EQ(after[1].key.input_hashes[0], after[0].key_hash);
}

TEST_F(PlannerTest, SecondRunOfAnUnchangedWorkflowDoesNothing) {
  const Plan plan = build_plan(parse_workflow(workflow_json(), "w"));
  EXPECT_EQ(run_fake(plan).size(), plan.nodes.size());
  EXPECT_TRUE(run_fake(plan).empty());
  std::ostringstream out;
  print_plan(out, plan, resolve(plan));
  EXPECT_THAT(out.str(), HasSubstr("everything is up to date"));
}

TEST_F(PlannerTest, OneParameterChangeRerunsOnlyItsDependentsAndSaysWhy) {
  run_fake(build_plan(parse_workflow(workflow_json(), "w")));
  nlohmann::json changed = workflow_json();
  changed["studies"][0]["vary"]["flow.theta_deg"] = {22, 26, 31};
  const Plan plan = build_plan(parse_workflow(changed, "w"));
  const auto resolutions = resolve(plan);
  std::ostringstream out;
  print_plan(out, plan, resolutions);
  EXPECT_THAT(out.str(), HasSubstr("flow theta_deg=31: key "));
  // The closest earlier flow differs in theta only (which of the three is named is arbitrary).
  EXPECT_THAT(out.str(), HasSubstr("not in catalog (config changed: theta_deg "));
  EXPECT_THAT(out.str(), HasSubstr(" -> 31)"));
  const std::vector<std::string> ran = run_fake(plan);
  // The new flow, its sample, and the fit over the runs (one of its inputs changed).
  EXPECT_EQ(ran,
            (std::vector<std::string>{"flow theta_deg=31", "sample theta_deg=31", "fit all/mk"}));
}

TEST_F(PlannerTest, RefitWithAnotherModelRunsNoSimulationAndSaysSo) {
  run_fake(build_plan(parse_workflow(workflow_json(), "w")));
  nlohmann::json refit = workflow_json();
  refit["fits"][0]["models"] = {"mk", "jfp"};
  const Plan plan = build_plan(parse_workflow(refit, "w"));
  std::ostringstream out;
  print_plan(out, plan, resolve(plan));
  EXPECT_THAT(out.str(), HasSubstr("[run]        fit all/jfp: key "));
  EXPECT_THAT(out.str(), HasSubstr("[up to date] fit all/mk"));
  EXPECT_THAT(out.str(),
              HasSubstr("no simulation runs: fit, predict and report read the catalog only"));
  EXPECT_EQ(run_fake(plan), std::vector<std::string>{"fit all/jfp"});
}

// Another method or where-clause changes the fit section only: the fit and the predictions from
// its laws rerun, no simulation, no sample, and the predictions from the paper's laws stay.
TEST_F(PlannerTest, RefitWithAnotherMethodOrWhereRerunsOnlyFitAndPredict) {
  nlohmann::json document = workflow_json();
  document["predictions"] = {{{"laws", "all/mk"}, {"theta_deg", {24, 28}}},
                             {{"laws", "patro2024"}, {"theta_deg", {24}}}};
  run_fake(build_plan(parse_workflow(document, "w")));
  const std::vector<std::string> fit_and_predict{"fit all/mk", "predict all/mk theta_deg=24.0",
                                                 "predict all/mk theta_deg=28.0"};
  document["fits"][0]["method"] = "points";
  EXPECT_EQ(run_fake(build_plan(parse_workflow(document, "w"))), fit_and_predict);
  document["fits"][0]["where"] = "theta_deg <= 28";
  const Plan plan = build_plan(parse_workflow(document, "w"));
  std::ostringstream out;
  print_plan(out, plan, resolve(plan));
  EXPECT_THAT(out.str(),
              HasSubstr("no simulation runs: fit, predict and report read the catalog only"));
  EXPECT_EQ(run_fake(plan), fit_and_predict);
  document["fits"][0]["method"] = "bins";
  EXPECT_THROW(parse_workflow(document, "w"), InputError);
}

TEST_F(PlannerTest, EngineVersionChangeIsNamedAsTheReason) {
  const Plan plan = build_plan(parse_workflow(workflow_json(), "w"));
  run_fake(plan, "1.0");
  const auto resolutions = resolve(plan, "1.1");
  EXPECT_EQ(resolutions[0].state, ResolutionState::kToRun);
  EXPECT_THAT(resolutions[0].reason, HasSubstr("engine version changed"));
}

TEST_F(PlannerTest, AFailedExecutionIsRerun) {
  const Plan plan = build_plan(parse_workflow(workflow_json(), "w"));
  const auto resolutions = resolve(plan);
  const db::ExecutionId id = catalog_->begin_execution(resolutions[0].key);
  catalog_->mark_failed(id, db::Status::kFailed, "boom");
  const auto again = resolve(plan);
  EXPECT_EQ(again[0].state, ResolutionState::kToRun);
  EXPECT_THAT(again[0].reason, HasSubstr("ended failed (boom)"));
}

TEST_F(PlannerTest, UnstableFlowIsRecordedAndItsSampleStillRunsToListTheAngle) {
  const Plan plan = build_plan(parse_workflow(workflow_json(), "w"));
  run_fake(Plan{{plan.nodes[0]}});  // the settle
  const auto resolutions = resolve(plan);
  const db::ExecutionId id = catalog_->begin_execution(resolutions[1].key);  // flow 22
  catalog_->mark_failed(id, db::Status::kUnstable, "overlap above 0.1 d");
  const auto after = resolve(plan);
  EXPECT_EQ(after[1].state, ResolutionState::kRecorded);
  EXPECT_THAT(after[1].reason, HasSubstr("unstable: overlap above 0.1 d"));
  // Its sample runs on the unstable flow, to record the angle as `unstable` in the bulk view.
  EXPECT_EQ(after[2].state, ResolutionState::kToRun);
  ASSERT_EQ(after[2].inputs.size(), 1u);
  EXPECT_EQ(after[2].inputs[0].found.execution.id, id);
  // The fit waits on the other two samples.
  EXPECT_EQ(after.back().state, ResolutionState::kWaiting);
}

TEST_F(PlannerTest, UnstableSettleBlocksItsFlowsAndTheirSamples) {
  const Plan plan = build_plan(parse_workflow(workflow_json(), "w"));
  const auto resolutions = resolve(plan);
  const db::ExecutionId id = catalog_->begin_execution(resolutions[0].key);
  catalog_->mark_failed(id, db::Status::kUnstable, "overlap above 0.1 d");
  const auto after = resolve(plan);
  EXPECT_EQ(after[0].state, ResolutionState::kRecorded);
  EXPECT_EQ(after[1].state, ResolutionState::kBlocked);  // a flow needs a done settle
  EXPECT_THAT(after[1].reason, HasSubstr("ended unstable: overlap above 0.1 d"));
  EXPECT_EQ(after[2].state, ResolutionState::kBlocked);  // its sample: the input is blocked
  EXPECT_THAT(after[2].reason, HasSubstr("is blocked"));
}

TEST(ThreadSplit, JobsShareTheCoresAndNeverGetMoreThreadsThanIdleCores) {
  EXPECT_EQ(threads_per_job(16, 2), 8);
  EXPECT_EQ(threads_per_job(2, 1), 2);
  EXPECT_EQ(threads_per_job(2, 4), 1);        // at least one thread each
  EXPECT_EQ(threads_per_job(16, 2, 4.0), 6);  // 12 idle cores for 2 jobs
  EXPECT_EQ(threads_per_job(2, 1, 19.0), 1);  // an overloaded host: one thread, no spinning
  EXPECT_EQ(threads_per_job(2, 1, 0.3), 2);   // 1.7 idle cores round to 2: an idle host
  EXPECT_EQ(threads_per_job(2, 1, 0.6), 1);   // 1.4 round to 1
}

// The real flow identity: the thread count and the checkpoint interval do not change a result
// (the engine is bitwise identical for any thread count; a resumed run equals an uninterrupted
// one), so neither may make a flow stale.
TEST(StageIdentity, FlowThreadsAndCheckpointIntervalDoNotEnterTheKey) {
  const nlohmann::json one = {
      {"theta_deg", 26}, {"duration", 5}, {"threads", 1}, {"checkpoint_interval", 1}};
  nlohmann::json other = one;
  other["threads"] = 8;
  other["checkpoint_interval"] = 2.5;
  const nlohmann::json canonical = canonical_stage_config(StageKind::flow, one);
  EXPECT_EQ(canonical, canonical_stage_config(StageKind::flow, other));
  EXPECT_FALSE(canonical.contains("threads"));
  EXPECT_FALSE(canonical.contains("checkpoint_interval"));
  nlohmann::json steeper = one;
  steeper["theta_deg"] = 27;
  EXPECT_NE(canonical, canonical_stage_config(StageKind::flow, steeper));
}

}  // namespace
}  // namespace chuteflow::pipeline
