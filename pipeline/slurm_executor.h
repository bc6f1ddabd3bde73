// Runs invocations as SLURM batch jobs: stage executions become `sbatch` jobs, sweeps of the
// same stage one job array (sbatch --array, a per-task manifest of command lines), dependencies
// --dependency=afterok:<ids> or, task by task between arrays, aftercorr:<array> (with
// --kill-on-invalid-dep=yes, so that SLURM cancels a job whose input failed; a stage that exits
// kExitUnstable ends its job with exit 0 and a marker, reported as kUnstable), threads
// --cpus-per-task, partition/account/time limit and extra options from the workflow's "slurm"
// section or the command line. Job states come from `squeue --states=all --array` and, for jobs
// squeue no longer lists, from `sacct`; a job that did not complete is reported with SLURM's
// State and Reason.
#pragma once

#include "pipeline/executor.h"
#include "pipeline/workflow.h"

#include <filesystem>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace chuteflow::pipeline {

/// One sbatch submission planned by plan_batches: a plain job or a job array.
struct Batch {
  std::vector<std::size_t> members;  // indices into the invocations given to plan_batches
  std::vector<int> tasks;            // the array task id of each member; empty: a plain job
  std::string dependency;            // "afterok:12:13_0", "aftercorr:12", "afterany:..." or ""
};

/// Groups invocations whose `after` hold SLURM ids ("12", or "12_3" for a task of array 12)
/// into submissions. With `arrays`, invocations of the same program and thread count that wait
/// the same way become one job array: when each waits for one task of the same upstream array,
/// it takes that task's id and the array waits task by task (aftercorr); otherwise those that
/// wait for the same jobs form an array waiting for them all (afterok). A group of one is a
/// plain job. Batches come in the order of their first member.
std::vector<Batch> plan_batches(const std::vector<Invocation>& invocations, bool arrays);

/// "0-3" for consecutive task ids, else "0,2,5".
std::string array_spec(const std::vector<int>& tasks);

class SlurmExecutor final : public Executor {
 public:
  /// Job scripts, array manifests and array logs go to `script_dir`; each submission is
  /// printed to `out` with its SLURM job ids.
  SlurmExecutor(SlurmSpec spec, std::filesystem::path script_dir, std::ostream& out);

  /// Queues the invocation and returns a handle of this run ("#3"); the queued invocations are
  /// submitted together, as arrays where they fit, at the next poll().
  std::string submit(const Invocation& invocation) override;
  std::vector<JobUpdate> poll(double wait_seconds) override;
  void cancel(const std::string& id) override;
  bool busy() const override;
  /// Keeps the invocation for describe_submissions(); returns the command it runs.
  std::vector<std::string> describe(const Invocation& invocation,
                                    const std::vector<std::string>& after_names) override;
  /// "J2: sbatch --parsable --array=0-1 ... --dependency=afterok:J1 ...    # 0: flow ..., 1: ..."
  std::vector<std::string> describe_submissions() override;

  /// The sbatch command line of a batch of `invocations` whose job script is `script`.
  std::vector<std::string> sbatch_command(const Batch& batch,
                                          const std::vector<Invocation>& invocations,
                                          const std::filesystem::path& script) const;

 private:
  struct Queued {
    std::string handle;
    Invocation invocation;  // `after` holds handles of this run or SLURM ids
  };
  struct Tracked {
    std::string handle;
    std::string name;
    JobState state = JobState::kPending;
    int unseen = 0;                 // polls in a row that neither squeue nor sacct knew the job
    bool cancel_requested = false;  // scancel'd by cancel(): gone from squeue means cancelled
  };
  /// Submits a batch, returns its SLURM job id (of the array for an array).
  using SubmitBatch = std::function<std::string(const Batch&, const std::vector<Invocation>&)>;

  /// Submits everything queued, in dependency order, as batches; `ids` maps handles to ids.
  void flush(std::vector<Queued>& queue, std::map<std::string, std::string>& ids,
             const SubmitBatch& submit_batch) const;
  std::string submit_batch(const Batch& batch, const std::vector<Invocation>& invocations);
  std::filesystem::path script_path(const Batch& batch,
                                    const std::vector<Invocation>& invocations) const;
  /// Where job scripts leave "<SLURM id>.unstable" for a stage that exited kExitUnstable (the
  /// job itself exits 0 so that its dependents run).
  std::filesystem::path outcome_dir() const;
  void write_files(const Batch& batch, const std::vector<Invocation>& invocations,
                   const std::filesystem::path& script) const;

  SlurmSpec spec_;
  std::filesystem::path script_dir_;
  std::ostream& out_;
  int next_handle_ = 1;
  std::vector<Queued> queued_;
  std::map<std::string, std::string> slurm_ids_;  // handle -> SLURM id ("12" or "12_3")
  std::map<std::string, Tracked> jobs_;           // SLURM id -> job
  std::vector<JobUpdate> cancelled_;              // cancelled before submission, to report
  std::vector<Queued> described_;                 // --dry-run: handles are stage names
};

/// SLURM's state name (squeue %T / sacct State, e.g. "CANCELLED by 0") as a JobState.
JobState job_state_from_slurm(const std::string& state);

/// The file where submissions append "<SLURM id>\t<name>" lines, read by `chuteflow status`.
std::filesystem::path job_journal(const std::filesystem::path& script_dir);
/// "RUNNING None", "PENDING Dependency", "CANCELLED by 0 None", ... for one job or array task.
std::string slurm_state(const std::string& id);

/// Runs a command (no shell), returns its exit status and fills `output` with its stdout.
int run_command(const std::vector<std::string>& argv, std::string& output);

}  // namespace chuteflow::pipeline
