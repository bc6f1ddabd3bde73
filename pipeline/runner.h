// The make-style workflow runner: resolves every node of a plan against the catalog, prints
// what is up to date and what runs and why, and hands what must run to an Executor with its
// dependencies; an up-to-date node is skipped, so changing one parameter reruns only that node
// and its dependents.
#pragma once

#include "pipeline/executor.h"
#include "pipeline/plan.h"
#include "pipeline/progress_board.h"
#include "pipeline/resolve.h"

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace chuteflow::pipeline {

/// How a plan node becomes a command line.
struct InvocationSettings {
  std::filesystem::path bin_dir;   // where settle, flow, sample, fit, predict, chuteflow are
  std::filesystem::path catalog;   // the main catalog
  std::filesystem::path work_dir;  // request files, logs (and shards on a cluster)
  int threads = 1;
  /// On a cluster each job writes its own shard `work_dir/shards/<key>.db`, reading the shards
  /// of the jobs it depends on; the runner merges the shards into the catalog.
  bool shards = false;
};

/// The request file of a node (written by write_request) and its log.
std::filesystem::path request_file(const InvocationSettings& settings, const StageRequest& request);
std::filesystem::path log_file(const InvocationSettings& settings, const StageRequest& request);
std::filesystem::path shard_file(const InvocationSettings& settings, const StageRequest& request);
void write_request(const InvocationSettings& settings, const StageRequest& request);

/// `<bin>/flow --request <file> --catalog <db> --threads N [--shard S --read-catalog R ...]`;
/// the report runs as `<bin>/chuteflow report --request ...`. `upstream` are the requests of
/// the node's dependencies that run in the same submission (their shards are read).
Invocation make_invocation(const InvocationSettings& settings, const StageRequest& request,
                           const std::vector<const StageRequest*>& upstream);

/// Threads per job: cores / jobs, but no more than the idle cores (cores - load, `load` the
/// 1-minute load average) allow, rounded, and at least 1. OpenMP threads waiting at a barrier for a
/// descheduled partner spin their time slice away: on this 2-core host at a load of 19, a
/// 2-thread settle ran at 4e4 particle-steps/s and a 1-thread one at 1.1e6 (docs/workflows.md).
/// Results do not depend on the thread count.
int threads_per_job(int cores, int jobs, double load = 0.0);

struct NodeOutcome {
  std::size_t node = 0;
  Resolution before;  // at planning time
  bool submitted = false;
  JobState job_state = JobState::kPending;
  std::string job_reason;
};

struct RunSummary {
  std::vector<NodeOutcome> nodes;
  int up_to_date = 0;
  int recorded = 0;
  int blocked = 0;
  int submitted = 0;
  int succeeded = 0;  // ended with their result recorded: done or unstable
  int unstable = 0;   // of those, ended unstable (stage exit code 4)
  int failed = 0;     // failed, timed out or cancelled
  int skipped = 0;  // not run: an input ended unstable and the stage cannot take it (or is skipped)
  int simulations = 0;     // submitted settle / flow nodes
  int interrupted_by = 0;  // the signal that stopped the run early, or 0
  bool ok() const { return failed == 0 && interrupted_by == 0; }
};

/// Resolves every node (in plan order, so inputs before dependents).
std::vector<Resolution> resolve_plan(const Plan& plan, Resolver& resolver);

/// One line per node: "[up to date] flow theta_deg=26: key 1a2b… done (execution 4)".
void print_plan(std::ostream& out, const Plan& plan, const std::vector<Resolution>& resolutions);

/// Called after each job that recorded its result (kSucceeded or kUnstable), before its dependents
/// are reported (the SLURM path merges the job's shard here); returns the result's warning, printed
/// under its `finished` line (empty: none).
using JobFinished = std::function<std::string(const PlanNode&, const JobUpdate&)>;

/// The signal that asks the run to stop, or 0 (polled about once a second).
using Interruption = std::function<int()>;

/// Submits every node that is not up to date, recorded or blocked, waits for all of them, and
/// prints each state change. A job that ends unstable (stage exit 4) has its result; its
/// dependents run where they can take an unstable input (input_usable: a sample records the
/// angle) and are skipped with the reason where they cannot (the flows of an unstable settle). With
/// dry_run, prints the commands instead of submitting. When `interruption` reports a signal it
/// returns at once with interrupted_by set; stopping the jobs still running is the executor's (its
/// destructor's) business. A `board` shows the running stages' progress and the workflow's
/// (progress_board.h) between the state changes.
RunSummary run_plan(const Plan& plan, const std::vector<Resolution>& resolutions,
                    Executor& executor, const InvocationSettings& settings, bool dry_run,
                    std::ostream& out, const JobFinished& on_success = {},
                    const Interruption& interruption = {}, ProgressBoard* board = nullptr);

}  // namespace chuteflow::pipeline
