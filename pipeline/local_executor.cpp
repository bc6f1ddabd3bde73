#include "pipeline/local_executor.h"

#include "pipeline/errors.h"
#include "pipeline/stage_cli.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

extern char** environ;

namespace chuteflow::pipeline {

namespace {

constexpr auto kPollStep = std::chrono::milliseconds(20);

std::string exit_reason(int status) {
  if (WIFEXITED(status) && WEXITSTATUS(status) == kExitBlocked) {
    return "blocked: an input ended without the result it needs (exit code " +
           std::to_string(kExitBlocked) + ")";
  }
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  }
  return "status " + std::to_string(status);
}

}  // namespace

LocalExecutor::LocalExecutor(int slots) : slots_(slots) {
  if (slots_ < 1) throw InputError("--jobs = " + std::to_string(slots_) + ": must be >= 1");
}

LocalExecutor::~LocalExecutor() {
  // Never leave orphans behind: stop what is still running and reap it.
  for (const auto& [pid, id] : running_) ::kill(pid, SIGTERM);
  for (const auto& [pid, id] : running_) ::waitpid(pid, nullptr, 0);
}

std::string LocalExecutor::submit(const Invocation& invocation) {
  if (invocation.argv.empty()) throw ExecutorError(invocation.name + ": empty command line");
  for (const std::string& dependency : invocation.after) {
    if (!jobs_.contains(dependency)) {
      throw ExecutorError(invocation.name + ": waits on unknown job " + dependency);
    }
  }
  const std::string id = "local-" + std::to_string(next_id_++);
  jobs_.emplace(id, Job{invocation});
  order_.push_back(id);
  return id;
}

void LocalExecutor::start(const std::string& id, Job& job) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!job.invocation.log.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, job.invocation.log.c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  std::vector<std::string> environment;
  for (char** entry = environ; *entry != nullptr; ++entry) {
    if (std::strncmp(*entry, "OMP_NUM_THREADS=", 16) != 0) environment.emplace_back(*entry);
  }
  environment.push_back("OMP_NUM_THREADS=" + std::to_string(job.invocation.threads));
  std::vector<char*> envp;
  for (std::string& entry : environment) envp.push_back(entry.data());
  envp.push_back(nullptr);
  std::vector<std::string> words = job.invocation.argv;
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);

  pid_t pid = -1;
  const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    throw ExecutorError(job.invocation.name + ": cannot start " + job.invocation.argv[0] + ": " +
                        std::strerror(error));
  }
  job.pid = pid;
  job.state = JobState::kRunning;
  running_.emplace(pid, id);
}

void LocalExecutor::finish(const std::string& id, JobState state, std::string reason,
                           std::vector<JobUpdate>& updates) {
  Job& job = jobs_.at(id);
  job.state = state;
  updates.push_back({id, state, std::move(reason)});
}

void LocalExecutor::start_ready(std::vector<JobUpdate>& updates) {
  for (const std::string& id : order_) {
    Job& job = jobs_.at(id);
    if (job.state != JobState::kPending) continue;
    bool ready = true;
    for (const std::string& dependency : job.invocation.after) {
      const Job& before = jobs_.at(dependency);
      if (job.invocation.after_any) {
        ready = ready && is_final(before.state);
        continue;
      }
      if (is_final(before.state) && !has_recorded_result(before.state)) {
        finish(id, JobState::kCancelled,
               "dependency " + before.invocation.name + " " + std::string(to_string(before.state)),
               updates);
        ready = false;
        break;
      }
      ready = ready && has_recorded_result(before.state);
    }
    if (!ready || job.state != JobState::kPending) continue;
    if (static_cast<int>(running_.size()) >= slots_) continue;
    start(id, job);
    updates.push_back({id, JobState::kRunning, ""});
  }
}

bool LocalExecutor::reap(std::vector<JobUpdate>& updates, bool block) {
  bool reaped = false;
  for (auto it = running_.begin(); it != running_.end();) {
    int status = 0;
    const pid_t pid = ::waitpid(it->first, &status, block ? 0 : WNOHANG);
    if (pid != it->first) {
      ++it;
      continue;
    }
    const std::string id = it->second;
    it = running_.erase(it);
    Job& job = jobs_.at(id);
    if (job.cancel_requested) {
      finish(id, JobState::kCancelled, "cancelled (" + exit_reason(status) + ")", updates);
    } else if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      finish(id, JobState::kSucceeded, "", updates);
    } else if (WIFEXITED(status) && WEXITSTATUS(status) == kExitUnstable) {
      finish(id, JobState::kUnstable,
             "unstable: recorded in the catalog (exit code " + std::to_string(kExitUnstable) + ")",
             updates);
    } else {
      finish(id, JobState::kFailed, exit_reason(status), updates);
    }
    reaped = true;
  }
  return reaped;
}

std::vector<JobUpdate> LocalExecutor::poll(double wait_seconds) {
  std::vector<JobUpdate> updates = std::move(queued_);
  queued_.clear();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(wait_seconds));
  while (true) {
    // Finished jobs free slots and may release or cancel their dependents; repeat until stable.
    std::size_t before = updates.size();
    do {
      before = updates.size();
      reap(updates, false);
      start_ready(updates);
    } while (updates.size() != before);
    if (!updates.empty() || !busy() || std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(kPollStep);
  }
  return updates;
}

void LocalExecutor::cancel(const std::string& id) {
  auto it = jobs_.find(id);
  if (it == jobs_.end()) throw ExecutorError("cancel: unknown job " + id);
  Job& job = it->second;
  if (job.state == JobState::kPending) {
    job.state = JobState::kCancelled;
    queued_.push_back({id, JobState::kCancelled, "cancelled before it started"});
  } else if (job.state == JobState::kRunning) {
    job.cancel_requested = true;
    ::kill(job.pid, SIGTERM);
  }
}

bool LocalExecutor::busy() const {
  for (const auto& [id, job] : jobs_) {
    if (!is_final(job.state)) return true;
  }
  return false;
}

std::vector<std::string> LocalExecutor::describe(const Invocation& invocation,
                                                 const std::vector<std::string>& after_names) {
  std::string line = shell_quote(invocation.argv);
  if (!after_names.empty()) {
    line += "    # after";
    for (std::size_t i = 0; i < after_names.size() && i < 3; ++i)
      line += " " + after_names[i] + ";";
    if (after_names.size() > 3) line += " and " + std::to_string(after_names.size() - 3) + " more";
  }
  return {line};
}

}  // namespace chuteflow::pipeline
