// The executor seam: how stage invocations become running processes. The runner hands each
// stage execution to an Executor with the jobs it must wait for; the executor starts it when
// those succeeded (LocalExecutor: a child process; SlurmExecutor: an sbatch job or job array
// task with --dependency=afterok/aftercorr), reports state changes on poll(), and cancels on
// request.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace chuteflow::pipeline {

/// One stage execution to run: a command line and what it needs.
struct Invocation {
  std::string name;               // unique within a run, e.g. "flow[theta_deg=26]"
  std::vector<std::string> argv;  // argv[0] is the executable's path
  int threads = 1;
  std::vector<std::string> after;  // job ids (from submit) that must succeed first
  bool after_any = false;          // start once they ended, however they ended (the report)
  std::filesystem::path log;       // stdout and stderr go here
};

/// kUnstable: the stage exited kExitUnstable (4): it finished and its result, status `unstable`,
/// is in the catalog (or the job's shard). Like kSucceeded it releases its dependents, which take
/// what the catalog allows of it (a sample records the angle as unstable).
enum class JobState { kPending, kRunning, kSucceeded, kUnstable, kFailed, kCancelled, kTimedOut };

std::string_view to_string(JobState state);
bool is_final(JobState state);
/// Whether a job in this state has its result recorded: kSucceeded or kUnstable.
bool has_recorded_result(JobState state);

struct JobUpdate {
  std::string id;
  JobState state = JobState::kPending;
  std::string reason;  // for a final state other than kSucceeded: why (exit code, signal, SLURM)
};

class Executor {
 public:
  virtual ~Executor() = default;

  /// Queues an invocation; returns its job id. Throws ExecutorError if it cannot be queued.
  virtual std::string submit(const Invocation& invocation) = 0;
  /// Advances the jobs and returns the state changes since the last call (each job reaches
  /// exactly one final state). Waits up to about `wait_seconds` for a change.
  virtual std::vector<JobUpdate> poll(double wait_seconds) = 0;
  /// Stops a job (queued or running); its final state becomes kCancelled.
  virtual void cancel(const std::string& id) = 0;
  /// True while some submitted job has not yet been reported final.
  virtual bool busy() const = 0;
  /// For --dry-run, in submission order: a line for this invocation (shell quoted), which it may
  /// also keep to describe with the others (SLURM job arrays); nothing is submitted.
  virtual std::vector<std::string> describe(const Invocation& invocation,
                                            const std::vector<std::string>& after_names) = 0;
  /// For --dry-run, after every describe(): the commands that would submit them all.
  virtual std::vector<std::string> describe_submissions() { return {}; }
};

/// A command line quoted for a POSIX shell.
std::string shell_quote(const std::vector<std::string>& argv);
std::string shell_quote(const std::string& word);

}  // namespace chuteflow::pipeline
