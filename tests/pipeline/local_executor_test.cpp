// LocalExecutor with small shell jobs: dependencies are respected, independent jobs run at the
// same time (shown by a rendezvous, not by timing), a failure cancels its dependents, an unstable
// stage (exit 4) releases them.
#include "pipeline/local_executor.h"
#include "tests/db/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

namespace chuteflow::pipeline {
namespace {

class LocalExecutorTest : public ::testing::Test {
 protected:
  db::testing::ScratchDirectory scratch_{"executor"};
  const std::filesystem::path& dir_ = scratch_.path();

  Invocation shell(const std::string& name, const std::string& script,
                   std::vector<std::string> after = {}) {
    Invocation invocation;
    invocation.name = name;
    invocation.argv = {"/bin/sh", "-c", "cd " + dir_.string() + " && " + script};
    invocation.after = std::move(after);
    invocation.log = dir_ / (name + ".log");
    return invocation;
  }

  std::map<std::string, JobUpdate> run_all(LocalExecutor& executor) {
    std::map<std::string, JobUpdate> final_states;
    while (executor.busy()) {
      for (const JobUpdate& update : executor.poll(1.0)) {
        if (is_final(update.state)) {
          EXPECT_FALSE(final_states.contains(update.id)) << "reported final twice: " << update.id;
          final_states[update.id] = update;
        }
      }
    }
    return final_states;
  }
};

TEST_F(LocalExecutorTest, DependentStartsOnlyAfterItsInputSucceeded) {
  LocalExecutor executor(4);
  const std::string a = executor.submit(shell("a", "sleep 0.2; touch a.done"));
  const std::string b = executor.submit(shell("b", "test -f a.done && touch b.done", {a}));
  const auto states = run_all(executor);
  EXPECT_EQ(states.at(a).state, JobState::kSucceeded);
  EXPECT_EQ(states.at(b).state, JobState::kSucceeded) << states.at(b).reason;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "b.done"));
}

TEST_F(LocalExecutorTest, IndependentJobsRunTogether) {
  // Each job announces itself and waits (up to 10 s) for the other: with two slots both finish,
  // run one after the other they would both time out and fail.
  const std::string wait_for =
      "for i in $(seq 100); do test -f %s && exit 0; sleep 0.1; done; exit 1";
  auto script = [&](const std::string& me, const std::string& other) {
    char text[256];
    std::snprintf(text, sizeof text, wait_for.c_str(), other.c_str());
    return "touch " + me + "; " + text;
  };
  LocalExecutor executor(2);
  const std::string a = executor.submit(shell("a", script("a.up", "b.up")));
  const std::string b = executor.submit(shell("b", script("b.up", "a.up")));
  const auto states = run_all(executor);
  EXPECT_EQ(states.at(a).state, JobState::kSucceeded);
  EXPECT_EQ(states.at(b).state, JobState::kSucceeded);
}

TEST_F(LocalExecutorTest, OneSlotRunsOneJobAtATime) {
  // The job fails if it ever sees another job's marker while it runs.
  const std::string body =
      "if ls running.* >/dev/null 2>&1; then exit 3; fi; touch running.$$; sleep 0.1; "
      "rm running.$$";
  LocalExecutor executor(1);
  std::vector<std::string> ids;
  for (const char* name : {"j0", "j1", "j2"}) ids.push_back(executor.submit(shell(name, body)));
  const auto states = run_all(executor);
  for (const std::string& id : ids) EXPECT_EQ(states.at(id).state, JobState::kSucceeded);
}

TEST_F(LocalExecutorTest, FailureCancelsDependentsAndNamesTheExitCode) {
  LocalExecutor executor(2);
  const std::string a = executor.submit(shell("a", "exit 7"));
  const std::string b = executor.submit(shell("b", "touch b.ran", {a}));
  const std::string c = executor.submit(shell("c", "touch c.ran", {b}));
  const std::string d = executor.submit(shell("d", "touch d.ran"));
  const auto states = run_all(executor);
  EXPECT_EQ(states.at(a).state, JobState::kFailed);
  EXPECT_EQ(states.at(a).reason, "exit code 7");
  EXPECT_EQ(states.at(b).state, JobState::kCancelled);
  EXPECT_EQ(states.at(c).state, JobState::kCancelled);
  EXPECT_EQ(states.at(d).state, JobState::kSucceeded);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "b.ran"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "c.ran"));
}

TEST_F(LocalExecutorTest, AnUnstableStageIsFinishedAndReleasesItsDependents) {
  // Exit 4 (kExitUnstable): the stage recorded its result as unstable. Its dependents run (the
  // sample of an unstable flow records the angle); exit 3 (blocked) is a failure and cancels them.
  LocalExecutor executor(2);
  const std::string flow = executor.submit(shell("flow", "exit 4"));
  const std::string sample = executor.submit(shell("sample", "touch sample.ran", {flow}));
  const std::string blocked = executor.submit(shell("blocked", "exit 3"));
  const std::string after_blocked = executor.submit(shell("after", "touch after.ran", {blocked}));
  const auto states = run_all(executor);
  EXPECT_EQ(states.at(flow).state, JobState::kUnstable);
  EXPECT_THAT(states.at(flow).reason, ::testing::HasSubstr("exit code 4"));
  EXPECT_EQ(states.at(sample).state, JobState::kSucceeded) << states.at(sample).reason;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "sample.ran"));
  EXPECT_EQ(states.at(blocked).state, JobState::kFailed);
  EXPECT_THAT(states.at(blocked).reason, ::testing::HasSubstr("blocked"));
  EXPECT_EQ(states.at(after_blocked).state, JobState::kCancelled);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "after.ran"));
}

TEST_F(LocalExecutorTest, ThreadsReachTheJobAsOmpNumThreads) {
  LocalExecutor executor(1);
  Invocation invocation = shell("t", "echo $OMP_NUM_THREADS > threads.txt");
  invocation.threads = 3;
  executor.submit(invocation);
  run_all(executor);
  std::ifstream in(dir_ / "threads.txt");
  int threads = 0;
  in >> threads;
  EXPECT_EQ(threads, 3);
}

TEST_F(LocalExecutorTest, CancelStopsARunningJob) {
  LocalExecutor executor(1);
  const std::string a = executor.submit(shell("a", "sleep 30"));
  const std::string b = executor.submit(shell("b", "true", {a}));
  executor.poll(0.0);  // starts a
  executor.cancel(a);
  const auto states = run_all(executor);
  EXPECT_EQ(states.at(a).state, JobState::kCancelled);
  EXPECT_EQ(states.at(b).state, JobState::kCancelled);
}

}  // namespace
}  // namespace chuteflow::pipeline
