// Runs invocations as child processes of this machine, at most `slots` at a time, each started
// when the jobs it waits for have their result (exit 0, or exit 4: unstable, recorded); a job
// whose dependency failed is cancelled.
#pragma once

#include "pipeline/executor.h"

#include <sys/types.h>

#include <map>

namespace chuteflow::pipeline {

class LocalExecutor final : public Executor {
 public:
  explicit LocalExecutor(int slots);
  ~LocalExecutor() override;
  LocalExecutor(const LocalExecutor&) = delete;
  LocalExecutor& operator=(const LocalExecutor&) = delete;

  std::string submit(const Invocation& invocation) override;
  std::vector<JobUpdate> poll(double wait_seconds) override;
  void cancel(const std::string& id) override;
  bool busy() const override;
  std::vector<std::string> describe(const Invocation& invocation,
                                    const std::vector<std::string>& after_names) override;

 private:
  struct Job {
    Invocation invocation;
    JobState state = JobState::kPending;
    pid_t pid = -1;
    bool cancel_requested = false;
  };

  void start(const std::string& id, Job& job);
  void start_ready(std::vector<JobUpdate>& updates);
  bool reap(std::vector<JobUpdate>& updates, bool block);
  void finish(const std::string& id, JobState state, std::string reason,
              std::vector<JobUpdate>& updates);

  int slots_;
  int next_id_ = 1;
  std::map<std::string, Job> jobs_;
  std::vector<std::string> order_;  // submission order, so jobs start first come first served
  std::map<pid_t, std::string> running_;
  std::vector<JobUpdate> queued_;  // cancellations of jobs that never started, not yet reported
};

}  // namespace chuteflow::pipeline
