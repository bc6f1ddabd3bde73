#include "pipeline/runner.h"

#include "pipeline/cost_model.h"
#include "pipeline/errors.h"
#include "pipeline/stage_registry.h"

#include "db/canonical_json.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

namespace chuteflow::pipeline {

namespace {

std::string file_stem(const StageRequest& request) {
  return std::string(stage_name(request.stage)) + "-" +
         db::content_hash(request.to_json()).substr(0, 16);
}

std::string_view tag(ResolutionState state) {
  switch (state) {
    case ResolutionState::kUpToDate:
      return "[up to date]";
    case ResolutionState::kRecorded:
      return "[recorded]  ";
    case ResolutionState::kToRun:
      return "[run]       ";
    case ResolutionState::kWaiting:
      return "[run after] ";
    case ResolutionState::kBlocked:
      return "[blocked]   ";
  }
  return "[?]";
}

bool must_run(ResolutionState state) {
  return state == ResolutionState::kToRun || state == ResolutionState::kWaiting;
}

/// The error a failed stage printed last in its log ("<stage>: ...", as the stage mains write
/// it), at most 400 characters; empty when the log ends otherwise or cannot be read.
std::string stage_error(const std::filesystem::path& log, std::string_view stage) {
  std::string text = file_tail(log, 4096);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) {
    text.pop_back();
  }
  const std::size_t start = text.find_last_of('\n');
  std::string line = start == std::string::npos ? text : text.substr(start + 1);
  if (!line.starts_with(std::string(stage) + ": ")) return {};
  if (line.size() > 400) line = line.substr(0, 400) + "...";
  return line;
}

}  // namespace

std::filesystem::path request_file(const InvocationSettings& settings,
                                   const StageRequest& request) {
  return settings.work_dir / "requests" / (file_stem(request) + ".json");
}

std::filesystem::path log_file(const InvocationSettings& settings, const StageRequest& request) {
  return settings.work_dir / "logs" / (file_stem(request) + ".log");
}

std::filesystem::path shard_file(const InvocationSettings& settings, const StageRequest& request) {
  return settings.work_dir / "shards" / (file_stem(request) + ".db");
}

void write_request(const InvocationSettings& settings, const StageRequest& request) {
  const std::filesystem::path file = request_file(settings, request);
  std::filesystem::create_directories(file.parent_path());
  std::filesystem::create_directories(log_file(settings, request).parent_path());
  if (settings.shards)
    std::filesystem::create_directories(shard_file(settings, request).parent_path());
  std::ofstream stream(file);
  stream << request.to_json().dump(2) << "\n";
  if (!stream) throw InputError(file.string() + ": cannot write the request file");
}

int threads_per_job(int cores, int jobs, double load) {
  const int share = cores / std::max(1, jobs);
  const double idle = std::max(0.0, static_cast<double>(cores) - std::max(0.0, load));
  // Rounded: a little background load (0.1 on an idle machine) must not cost a thread.
  const int idle_share = static_cast<int>(std::lround(idle / std::max(1, jobs)));
  return std::max(1, std::min(share, idle_share));
}

Invocation make_invocation(const InvocationSettings& settings, const StageRequest& request,
                           const std::vector<const StageRequest*>& upstream) {
  Invocation invocation;
  invocation.name = request.title();
  invocation.threads = settings.threads;
  invocation.log = log_file(settings, request);
  // "settle", or "chuteflow report": the executable, then its subcommand.
  const std::string_view command = declaration_of(request.stage).command;
  const std::size_t space = command.find(' ');
  invocation.argv = {(settings.bin_dir / command.substr(0, space)).string()};
  if (space != std::string_view::npos) invocation.argv.emplace_back(command.substr(space + 1));
  invocation.argv.insert(
      invocation.argv.end(),
      {"--request", request_file(settings, request).string(), "--catalog",
       settings.catalog.string(), "--threads", std::to_string(settings.threads)});
  if (settings.shards) {
    invocation.argv.insert(invocation.argv.end(),
                           {"--shard", shard_file(settings, request).string()});
    for (const StageRequest* input : upstream) {
      invocation.argv.insert(invocation.argv.end(),
                             {"--read-catalog", shard_file(settings, *input).string()});
    }
  }
  return invocation;
}

std::vector<Resolution> resolve_plan(const Plan& plan, Resolver& resolver) {
  std::vector<Resolution> resolutions;
  resolutions.reserve(plan.nodes.size());
  for (const PlanNode& node : plan.nodes) resolutions.push_back(resolver.resolve(node.request));
  return resolutions;
}

void print_plan(std::ostream& out, const Plan& plan, const std::vector<Resolution>& resolutions) {
  int to_run = 0;
  int simulations = 0;
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    const StageRequest& request = plan.nodes[i].request;
    out << tag(resolutions[i].state) << " " << request.title() << ": " << resolutions[i].reason
        << "\n";
    if (must_run(resolutions[i].state)) {
      ++to_run;
      if (declaration_of(request.stage).runs_simulation) ++simulations;
    }
  }
  if (to_run == 0) {
    out << "everything is up to date (" << plan.nodes.size() << " stages); nothing to do\n";
  } else if (simulations == 0) {
    out << to_run
        << " stage(s) to run; no simulation runs: fit, predict and report read the "
           "catalog only\n";
  } else {
    out << to_run << " stage(s) to run, " << simulations << " of them simulations\n";
  }
}

namespace {

// On a cluster, a stage that reads its inputs from the main catalog is submitted only once its
// inputs' shards have been merged.
bool waits_for_merge(const InvocationSettings& settings, StageKind stage) {
  return settings.shards && declaration_of(stage).merge_policy == MergePolicy::kAfterMerge;
}

bool runs_after_failed_inputs(StageKind stage) {
  return declaration_of(stage).runs_after_failed_inputs;
}

}  // namespace

RunSummary run_plan(const Plan& plan, const std::vector<Resolution>& resolutions,
                    Executor& executor, const InvocationSettings& settings, bool dry_run,
                    std::ostream& out, const JobFinished& on_success,
                    const Interruption& interruption, ProgressBoard* board) {
  RunSummary summary;
  std::map<std::size_t, std::string> job_of_node;
  std::map<std::string, std::size_t> node_of_job;
  std::vector<std::size_t> held;  // to run, submitted once their inputs are merged

  // Submits node i if its inputs allow; returns false to hold it back.
  auto try_submit = [&](std::size_t i) {
    const PlanNode& node = plan.nodes[i];
    const bool after_merge = waits_for_merge(settings, node.request.stage);
    std::vector<std::string> after;
    std::vector<std::string> after_names;
    std::vector<const StageRequest*> upstream;
    for (std::size_t dep : node.deps) {
      if (!must_run(resolutions[dep].state)) continue;
      auto it = job_of_node.find(dep);
      if (it == job_of_node.end()) return false;
      if (after_merge && !dry_run) {
        const JobState state = summary.nodes[dep].job_state;
        const bool tolerant = runs_after_failed_inputs(node.request.stage);
        if (tolerant ? !is_final(state) : !has_recorded_result(state)) return false;
        continue;  // merged already: read from the main catalog
      }
      after.push_back(it->second);
      after_names.push_back(plan.nodes[dep].request.title());
      upstream.push_back(&plan.nodes[dep].request);
    }
    Invocation invocation = make_invocation(settings, node.request, upstream);
    invocation.after = after;
    // The report shows whatever finished; a failed input does not cancel it.
    invocation.after_any = runs_after_failed_inputs(node.request.stage);
    if (dry_run) {
      for (const std::string& line : executor.describe(invocation, after_names)) {
        out << "  " << line << (after_merge ? "    # submitted once its inputs are merged" : "")
            << "\n";
      }
      job_of_node[i] = "dry-run-" + std::to_string(i);
      return true;
    }
    write_request(settings, node.request);
    const std::string id = executor.submit(invocation);
    job_of_node[i] = id;
    node_of_job[id] = i;
    summary.nodes[i].submitted = true;
    return true;
  };

  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    summary.nodes.push_back({i, resolutions[i], false, JobState::kPending, ""});
    switch (resolutions[i].state) {
      case ResolutionState::kUpToDate:
        ++summary.up_to_date;
        break;
      case ResolutionState::kRecorded:
        ++summary.recorded;
        break;
      case ResolutionState::kBlocked:
        ++summary.blocked;
        break;
      default:
        break;
    }
  }
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    if (!must_run(resolutions[i].state)) continue;
    ++summary.submitted;
    if (declaration_of(plan.nodes[i].request.stage).runs_simulation) ++summary.simulations;
    if (!try_submit(i)) held.push_back(i);
  }
  if (dry_run) return summary;
  if (board) {
    const ThroughputModel model = ThroughputModel::measured();
    for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
      if (!must_run(resolutions[i].state)) continue;
      const StageRequest& request = plan.nodes[i].request;
      const std::optional<StageCost> cost = stage_cost(request, model);
      board->add(i, request.title(), log_file(settings, request),
                 cost ? cost->cpu_seconds : kQuickStageSeconds);
    }
  }

  // Nodes that do not run because an input ended unstable and their stage cannot take that (a
  // flow on an unstable settle: the plan would say [blocked]), and everything downstream of them
  // but the report, each with its reason. Their jobs are cancelled; whatever final state they
  // reach is reported as skipped, not as a failure.
  std::map<std::size_t, std::string> skipped;
  auto skip_downstream_of_unstable = [&](std::size_t unstable) {
    for (std::size_t j = unstable + 1; j < plan.nodes.size(); ++j) {
      const PlanNode& node = plan.nodes[j];
      if (runs_after_failed_inputs(node.request.stage) || skipped.contains(j)) continue;
      std::string why;
      bool direct = false;
      for (std::size_t dep : node.deps) {
        if (dep == unstable && !input_usable(node.request.stage, db::Status::kUnstable)) {
          why = "input " + plan.nodes[dep].request.title() + " ended unstable";
          direct = true;
        } else if (skipped.contains(dep) && why.empty()) {
          why = "input " + plan.nodes[dep].request.title() + " is skipped";
        }
      }
      if (why.empty()) continue;
      skipped[j] = why;
      // The executor cancels what waits on a cancelled job itself.
      const auto job = job_of_node.find(j);
      if (direct && job != job_of_node.end() && !is_final(summary.nodes[j].job_state)) {
        try {
          executor.cancel(job->second);
        } catch (const ExecutorError& error) {
          out << "could not cancel " << node.request.title() << ": " << error.what() << "\n";
        }
      }
    }
  };
  auto report_skipped = [&](std::size_t i) {
    if (board) board->finished(i);
    ++summary.skipped;
    out << "skipped   " << plan.nodes[i].request.title() << ": " << skipped.at(i) << "\n"
        << std::flush;
  };

  // A held node whose input failed never runs.
  auto drop_failed_holds = [&]() {
    for (auto it = held.begin(); it != held.end();) {
      if (skipped.contains(*it)) {
        summary.nodes[*it].job_state = JobState::kCancelled;
        summary.nodes[*it].submitted = true;
        report_skipped(*it);
        it = held.erase(it);
        continue;
      }
      bool dead = false;
      for (std::size_t dep : plan.nodes[*it].deps) {
        const JobState state = summary.nodes[dep].job_state;
        const bool never = !runs_after_failed_inputs(plan.nodes[*it].request.stage) &&
                           summary.nodes[dep].submitted && is_final(state) &&
                           !has_recorded_result(state);
        dead = dead || never;
      }
      if (!dead) {
        ++it;
        continue;
      }
      summary.nodes[*it].job_state = JobState::kCancelled;
      summary.nodes[*it].submitted = true;
      if (board) board->finished(*it);
      ++summary.failed;
      out << "cancelled " << plan.nodes[*it].request.title() << ": an input failed\n";
      it = held.erase(it);
    }
  };

  while (executor.busy() || !held.empty()) {
    if (const int signal = interruption ? interruption() : 0) {
      if (board) board->hide();
      summary.interrupted_by = signal;
      out << "interrupted by signal " << signal << ": stopping the running stage(s); run the "
          << "workflow again to resume (flows from their last checkpoint)\n"
          << std::flush;
      break;
    }
    if (!executor.busy()) {
      drop_failed_holds();
      if (held.empty()) break;
    }
    std::vector<JobUpdate> updates = executor.poll(1.0);
    if (board) board->hide();
    // Results first: a job that ended unstable decides which of the others are skipped.
    std::stable_partition(updates.begin(), updates.end(),
                          [](const JobUpdate& u) { return has_recorded_result(u.state); });
    for (const JobUpdate& update : updates) {
      const std::size_t i = node_of_job.at(update.id);
      const PlanNode& node = plan.nodes[i];
      NodeOutcome& outcome = summary.nodes[i];
      outcome.job_state = update.state;
      outcome.job_reason = update.reason;
      if (update.state == JobState::kRunning) {
        if (board) board->started(i);
        out << "started   " << node.request.title() << " (" << update.id << ")\n" << std::flush;
        continue;
      }
      if (!is_final(update.state)) continue;
      if (board) board->finished(i);
      if (has_recorded_result(update.state)) {
        const std::string warning = on_success ? on_success(node, update) : std::string();
        ++summary.succeeded;
        skipped.erase(i);
        if (update.state == JobState::kUnstable) {
          ++summary.unstable;
          out << "unstable  " << node.request.title() << ": " << update.reason
              << " (log: " << log_file(settings, node.request).string() << ")\n"
              << std::flush;
          skip_downstream_of_unstable(i);
        } else {
          out << "finished  " << node.request.title() << "\n";
          if (!warning.empty()) out << "  warning: " << warning << "\n";
          out << std::flush;
        }
      } else if (skipped.contains(i)) {
        report_skipped(i);
      } else {
        ++summary.failed;
        // The stage's own reason, so that the runner's output says why, not only how it ended.
        const std::string said =
            stage_error(log_file(settings, node.request), stage_name(node.request.stage));
        out << to_string(update.state) << "    " << node.request.title() << ": " << update.reason
            << (said.empty() ? "" : ": " + said)
            << " (log: " << log_file(settings, node.request).string() << ")\n"
            << std::flush;
      }
    }
    drop_failed_holds();
    for (auto it = held.begin(); it != held.end();) {
      if (try_submit(*it)) {
        it = held.erase(it);
      } else {
        ++it;
      }
    }
    if (board) board->show();
  }
  if (board) board->hide();
  return summary;
}

}  // namespace chuteflow::pipeline
