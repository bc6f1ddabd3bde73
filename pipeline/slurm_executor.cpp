#include "pipeline/slurm_executor.h"

#include "pipeline/errors.h"
#include "pipeline/stage_cli.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

extern char** environ;

namespace chuteflow::pipeline {

int run_command(const std::vector<std::string>& argv, std::string& output) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw ExecutorError("pipe: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<std::string> words = argv;
  std::vector<char*> args;
  for (std::string& word : words) args.push_back(word.data());
  args.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  if (error != 0) {
    ::close(pipe_fds[0]);
    throw ExecutorError("cannot run " + argv[0] + ": " + std::strerror(error));
  }
  output.clear();
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) output.append(buffer, n);
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

JobState job_state_from_slurm(const std::string& state) {
  auto starts = [&](const char* prefix) { return state.rfind(prefix, 0) == 0; };
  if (starts("PENDING") || starts("CONFIGURING") || starts("REQUEUED") || starts("SUSPENDED"))
    return JobState::kPending;
  if (starts("RUNNING") || starts("COMPLETING") || starts("STAGE_OUT")) return JobState::kRunning;
  if (starts("COMPLETED")) return JobState::kSucceeded;
  if (starts("CANCELLED")) return JobState::kCancelled;
  if (starts("TIMEOUT") || starts("DEADLINE")) return JobState::kTimedOut;
  return JobState::kFailed;  // FAILED, NODE_FAIL, OUT_OF_MEMORY, BOOT_FAIL, PREEMPTED
}

std::filesystem::path job_journal(const std::filesystem::path& script_dir) {
  return script_dir / "jobs.tsv";
}

std::string slurm_state(const std::string& id) {
  std::string output;
  if (run_command({"squeue", "--states=all", "-h", "-j", id, "-o", "%T %r"}, output) == 0 &&
      !output.empty()) {
    return output.substr(0, output.find('\n'));
  }
  if (run_command({"sacct", "-n", "-P", "-X", "-j", id, "-o", "State,Reason"}, output) == 0 &&
      !output.empty()) {
    return output.substr(0, output.find('\n'));
  }
  return "unknown to squeue and sacct";
}

namespace {

constexpr int kPollsBeforeLost = 300;  // about 5 minutes of polls

// The end of a job script: `code` holds the stage's exit status. SLURM's afterok/aftercorr count
// only exit 0 as success, but an unstable stage (exit 4) has its result recorded and its
// dependents must run (a sample records the angle): the job exits 0 and leaves a marker that
// poll() reads to report kUnstable. `id` is the shell expression of the job's SLURM id.
std::string exit_with_outcome(const std::filesystem::path& outcome_dir, const std::string& id,
                              const std::string& indent) {
  const std::string marker = shell_quote(outcome_dir.string()) + "/\"" + id + "\".unstable";
  return indent + "if [ \"$code\" -eq " + std::to_string(kExitUnstable) + " ]; then mkdir -p " +
         shell_quote(outcome_dir.string()) + " && : > " + marker + "; exit 0; fi\n" + indent +
         "exit \"$code\"\n";
}

// "12_3" -> task 3 of array 12.
std::optional<std::pair<std::string, int>> array_task(const std::string& id) {
  const std::size_t underscore = id.rfind('_');
  if (underscore == std::string::npos || underscore + 1 == id.size()) return std::nullopt;
  const std::string task = id.substr(underscore + 1);
  if (task.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return std::make_pair(id.substr(0, underscore), std::stoi(task));
}

std::string join(const std::vector<std::string>& words, char separator) {
  std::string joined;
  for (const std::string& word : words)
    joined += (joined.empty() ? "" : std::string(1, separator)) + word;
  return joined;
}

// afterok:<all inputs> (afterany for the report), or "" without inputs.
std::string plain_dependency(const Invocation& invocation) {
  std::vector<std::string> after = invocation.after;
  std::sort(after.begin(), after.end());
  after.erase(std::unique(after.begin(), after.end()), after.end());
  if (after.empty()) return "";
  return std::string(invocation.after_any ? "afterany:" : "afterok:") + join(after, ':');
}

std::string program_name(const Invocation& invocation) {
  return std::filesystem::path(invocation.argv.at(0)).filename().string();
}

// The SLURM id of each member of a submitted batch.
std::string member_id(const std::string& batch_id, const Batch& batch, std::size_t m) {
  return batch.tasks.empty() ? batch_id : batch_id + "_" + std::to_string(batch.tasks[m]);
}

}  // namespace

std::vector<Batch> plan_batches(const std::vector<Invocation>& invocations, bool arrays) {
  std::vector<Batch> batches;
  std::map<std::string, std::size_t> batch_of_key;
  for (std::size_t i = 0; i < invocations.size(); ++i) {
    const Invocation& invocation = invocations[i];
    std::string dependency = plain_dependency(invocation);
    std::optional<int> task;
    if (invocation.after.size() == 1 && !invocation.after_any) {
      if (auto upstream = array_task(invocation.after[0])) {
        dependency = "aftercorr:" + upstream->first;
        task = upstream->second;
      }
    }
    std::string key =
        invocation.argv.at(0) + '\n' + std::to_string(invocation.threads) + '\n' + dependency;
    auto found = batch_of_key.find(key);
    // Two tasks cannot share an id: the second waits for its upstream task on its own.
    const bool taken = found != batch_of_key.end() && task &&
                       std::count(batches[found->second].tasks.begin(),
                                  batches[found->second].tasks.end(), *task) > 0;
    if (!arrays || taken || found == batch_of_key.end()) {
      if (arrays && !taken) batch_of_key[key] = batches.size();
      batches.push_back({{}, {}, dependency});
      found = batch_of_key.end();
    }
    Batch& batch = found == batch_of_key.end() ? batches.back() : batches[found->second];
    batch.members.push_back(i);
    batch.tasks.push_back(task ? *task : static_cast<int>(batch.members.size()) - 1);
  }
  for (Batch& batch : batches) {
    if (batch.members.size() > 1) continue;
    batch.tasks.clear();
    batch.dependency = plain_dependency(invocations[batch.members[0]]);
  }
  return batches;
}

std::string array_spec(const std::vector<int>& tasks) {
  bool consecutive = true;
  for (std::size_t m = 1; m < tasks.size(); ++m)
    consecutive = consecutive && tasks[m] == tasks[m - 1] + 1;
  if (consecutive && tasks.size() > 1) {
    return std::to_string(tasks.front()) + "-" + std::to_string(tasks.back());
  }
  std::vector<std::string> words;
  for (int task : tasks) words.push_back(std::to_string(task));
  return join(words, ',');
}

SlurmExecutor::SlurmExecutor(SlurmSpec spec, std::filesystem::path script_dir, std::ostream& out)
    : spec_(std::move(spec)), script_dir_(std::move(script_dir)), out_(out) {}

std::filesystem::path SlurmExecutor::outcome_dir() const {
  return script_dir_ / "outcomes";
}

std::filesystem::path SlurmExecutor::script_path(const Batch& batch,
                                                 const std::vector<Invocation>& invocations) const {
  const std::string stem = invocations[batch.members[0]].log.stem().string();
  if (batch.tasks.empty()) return script_dir_ / (stem + ".sbatch");
  return script_dir_ / ("array-" + stem + "-x" + std::to_string(batch.members.size()) + ".sbatch");
}

std::vector<std::string> SlurmExecutor::sbatch_command(const Batch& batch,
                                                       const std::vector<Invocation>& invocations,
                                                       const std::filesystem::path& script) const {
  const Invocation& first = invocations[batch.members.at(0)];
  const bool array = !batch.tasks.empty();
  std::vector<std::string> command = {"sbatch", "--parsable"};
  if (array) {
    command.push_back("--array=" + array_spec(batch.tasks));
    command.push_back("--job-name=cf-" + program_name(first) + "[" +
                      std::to_string(batch.members.size()) + "]");
    std::filesystem::path log = script;
    command.push_back("--output=" + log.replace_extension().string() + "_%a.log");
  } else {
    command.push_back("--job-name=cf-" + first.name);
    command.push_back("--output=" + first.log.string());
  }
  command.push_back("--cpus-per-task=" + std::to_string(first.threads));
  if (!spec_.partition.empty()) command.push_back("--partition=" + spec_.partition);
  if (!spec_.account.empty()) command.push_back("--account=" + spec_.account);
  if (!spec_.time_limit.empty()) command.push_back("--time=" + spec_.time_limit);
  if (!batch.dependency.empty()) {
    command.push_back("--dependency=" + batch.dependency);
    command.push_back("--kill-on-invalid-dep=yes");
  }
  command.insert(command.end(), spec_.extra.begin(), spec_.extra.end());
  command.push_back(script.string());
  return command;
}

void SlurmExecutor::write_files(const Batch& batch, const std::vector<Invocation>& invocations,
                                const std::filesystem::path& script) const {
  std::filesystem::create_directories(script.parent_path());
  const Invocation& first = invocations[batch.members[0]];
  std::ofstream out(script);
  out << "#!/bin/bash\n";
  if (batch.tasks.empty()) {
    std::filesystem::create_directories(first.log.parent_path());
    std::filesystem::remove(first.log);  // it may link to an earlier array's log
    out << "# chuteflow stage job: " << first.name << "\n"
        << "export OMP_NUM_THREADS=" << first.threads << "\n"
        << shell_quote(first.argv) << " < /dev/null\n"
        << "code=$?\n"
        << exit_with_outcome(outcome_dir(), "$SLURM_JOB_ID", "");
  } else {
    // The manifest: one line per task, "<task id> <command line>"; each stage's log in the
    // runner's logs/ folder links to its task's SLURM output.
    std::filesystem::path manifest = script;
    manifest.replace_extension(".tasks");
    std::ofstream tasks(manifest);
    std::filesystem::path output = script;
    output.replace_extension();
    for (std::size_t m = 0; m < batch.members.size(); ++m) {
      const Invocation& invocation = invocations[batch.members[m]];
      tasks << batch.tasks[m] << " " << shell_quote(invocation.argv) << "\n";
      std::filesystem::create_directories(invocation.log.parent_path());
      std::filesystem::remove(invocation.log);
      std::filesystem::create_symlink(
          std::filesystem::absolute(output.string() + "_" + std::to_string(batch.tasks[m]) +
                                    ".log"),
          invocation.log);
    }
    if (!tasks) throw ExecutorError(manifest.string() + ": cannot write the task manifest");
    out << "# chuteflow job array: " << batch.members.size() << " tasks of " << program_name(first)
        << "; the manifest holds each task's command line\n"
        << "export OMP_NUM_THREADS=" << first.threads << "\n"
        << "while read -r task command; do\n"
        << "  if [ \"$task\" = \"$SLURM_ARRAY_TASK_ID\" ]; then\n"
        << "    eval \"$command\" < /dev/null\n"
        << "    code=$?\n"
        << exit_with_outcome(outcome_dir(), "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}", "    ")
        << "  fi\n"
        << "done < " << shell_quote(manifest.string()) << "\n"
        << "echo \"chuteflow: task $SLURM_ARRAY_TASK_ID is not in the manifest\" >&2\n"
        << "exit 2\n";
  }
  if (!out) throw ExecutorError(script.string() + ": cannot write the job script");
}

std::string SlurmExecutor::submit_batch(const Batch& batch,
                                        const std::vector<Invocation>& invocations) {
  const std::filesystem::path script = script_path(batch, invocations);
  write_files(batch, invocations, script);
  std::string output;
  const int status = run_command(sbatch_command(batch, invocations, script), output);
  const std::string id = output.substr(0, output.find_first_of(";\n"));
  const std::string& name = invocations[batch.members[0]].name;
  if (status != 0 || id.empty()) {
    throw ExecutorError(name + ": sbatch refused the job (exit " + std::to_string(status) +
                        "): " + output);
  }
  std::ofstream journal(job_journal(script_dir_), std::ios::app);
  out_ << (batch.tasks.empty() ? "submitted SLURM job " : "submitted SLURM job array ") << id
       << (batch.dependency.empty() ? "" : " (" + batch.dependency + ")") << ":";
  for (std::size_t m = 0; m < batch.members.size(); ++m) {
    const std::string& member = invocations[batch.members[m]].name;
    journal << member_id(id, batch, m) << "\t" << member << "\n";
    out_ << (m == 0 ? " " : ", ") << (batch.tasks.empty() ? "" : member_id(id, batch, m) + " ")
         << member;
  }
  out_ << "\n" << std::flush;
  return id;
}

void SlurmExecutor::flush(std::vector<Queued>& queue, std::map<std::string, std::string>& ids,
                          const SubmitBatch& submit) const {
  while (!queue.empty()) {
    std::vector<std::string> waiting;  // handles still queued
    for (const Queued& queued : queue) waiting.push_back(queued.handle);
    std::vector<Invocation> ready;
    std::vector<std::string> handles;
    std::vector<Queued> later;
    for (Queued& queued : queue) {
      bool inputs_submitted = true;
      for (std::string& input : queued.invocation.after) {
        if (std::count(waiting.begin(), waiting.end(), input) > 0) inputs_submitted = false;
        if (auto id = ids.find(input); id != ids.end()) input = id->second;
      }
      if (inputs_submitted) {
        ready.push_back(queued.invocation);
        handles.push_back(queued.handle);
      } else {
        later.push_back(std::move(queued));
      }
    }
    if (ready.empty()) throw ExecutorError("the queued jobs wait for each other");
    for (const Batch& batch : plan_batches(ready, spec_.arrays)) {
      const std::string id = submit(batch, ready);
      for (std::size_t m = 0; m < batch.members.size(); ++m) {
        ids[handles[batch.members[m]]] = member_id(id, batch, m);
      }
    }
    queue = std::move(later);
  }
}

std::string SlurmExecutor::submit(const Invocation& invocation) {
  std::string handle = "#";  // appended: GCC 12 -O3 warns (-Wrestrict) on "#" + string
  handle += std::to_string(next_handle_++);
  queued_.push_back({handle, invocation});
  return handle;
}

std::vector<JobUpdate> SlurmExecutor::poll(double wait_seconds) {
  if (!queued_.empty()) {
    std::map<std::string, std::string> names;  // handle -> stage name
    for (const Queued& queued : queued_) names[queued.handle] = queued.invocation.name;
    std::vector<Queued> submitting = std::move(queued_);
    queued_.clear();
    flush(submitting, slurm_ids_, [&](const Batch& batch, const std::vector<Invocation>& ready) {
      return submit_batch(batch, ready);
    });
    for (const auto& [handle, name] : names) {
      jobs_.try_emplace(slurm_ids_.at(handle), Tracked{handle, name});
    }
  }
  std::vector<JobUpdate> updates = std::move(cancelled_);
  cancelled_.clear();
  std::this_thread::sleep_for(std::chrono::duration<double>(wait_seconds));
  std::vector<std::string> arrays;  // job ids as squeue takes them: arrays whole
  for (const auto& [id, job] : jobs_) {
    if (is_final(job.state)) continue;
    const auto task = array_task(id);
    const std::string base = task ? task->first : id;
    if (std::count(arrays.begin(), arrays.end(), base) == 0) arrays.push_back(base);
  }
  if (arrays.empty()) return updates;
  std::map<std::string, std::pair<std::string, std::string>> seen;  // id -> (state, reason)
  std::string output;
  if (run_command(
          {"squeue", "--states=all", "--array", "-h", "-j", join(arrays, ','), "-o", "%i|%T|%r"},
          output) == 0) {
    std::istringstream lines(output);
    for (std::string line; std::getline(lines, line);) {
      const std::size_t a = line.find('|');
      const std::size_t b = line.find('|', a + 1);
      if (a == std::string::npos || b == std::string::npos) continue;
      seen[line.substr(0, a)] = {line.substr(a + 1, b - a - 1), line.substr(b + 1)};
    }
  }
  for (auto& [id, job] : jobs_) {
    if (is_final(job.state)) continue;
    auto it = seen.find(id);
    if (it == seen.end()) {
      // Gone from squeue: ask the accounting database.
      if (run_command({"sacct", "-n", "-P", "-X", "-j", id, "-o", "State,Reason"}, output) != 0 ||
          output.empty()) {
        if (job.cancel_requested) {
          // A pending array task cancelled by scancel can vanish from squeue at once; without
          // accounting nothing else will ever report it, and we know what happened to it.
          job.state = JobState::kCancelled;
          std::string reason = "cancelled by the runner (scancel ";
          reason += id;
          reason += "); SLURM no longer lists it";
          updates.push_back({job.handle, job.state, reason});
          continue;
        }
        // Purged from the controller without accounting: its result is unknown, do not wait
        // forever (a rerun merges its shard if it did complete).
        if (++job.unseen < kPollsBeforeLost) continue;
        job.state = JobState::kFailed;
        updates.push_back(
            {job.handle, job.state, "SLURM job " + id + " is known to neither squeue nor sacct"});
        continue;
      }
      const std::string line = output.substr(0, output.find('\n'));
      const std::size_t a = line.find('|');
      it = seen.emplace(id, std::make_pair(line.substr(0, a), line.substr(a + 1))).first;
    }
    job.unseen = 0;
    JobState state = job_state_from_slurm(it->second.first);
    if (state == job.state) continue;
    std::string reason;
    if (state == JobState::kSucceeded &&
        std::filesystem::exists(outcome_dir() / (id + ".unstable"))) {
      state = JobState::kUnstable;
      reason = "unstable: recorded in the catalog (stage exit code " +
               std::to_string(kExitUnstable) + "; SLURM job " + id + " COMPLETED)";
    }
    job.state = state;
    if (is_final(state) && !has_recorded_result(state)) {
      reason = "SLURM job " + id + " State=" + it->second.first + " Reason=" + it->second.second;
    }
    updates.push_back({job.handle, state, reason});
  }
  return updates;
}

void SlurmExecutor::cancel(const std::string& id) {
  if (auto submitted = slurm_ids_.find(id); submitted != slurm_ids_.end()) {
    std::string output;
    if (run_command({"scancel", submitted->second}, output) != 0) {
      throw ExecutorError("scancel " + submitted->second + " failed");
    }
    if (auto job = jobs_.find(submitted->second); job != jobs_.end())
      job->second.cancel_requested = true;
    return;
  }
  // Not submitted yet: drop it and what waits for it (the queue is in dependency order).
  std::vector<std::string> dropped = {id};
  std::vector<Queued> kept;
  for (Queued& queued : queued_) {
    bool drop = queued.handle == id;
    for (const std::string& input : queued.invocation.after) {
      drop = drop || std::count(dropped.begin(), dropped.end(), input) > 0;
    }
    if (drop) {
      dropped.push_back(queued.handle);
      cancelled_.push_back({queued.handle, JobState::kCancelled, "cancelled before submission"});
    } else {
      kept.push_back(std::move(queued));
    }
  }
  queued_ = std::move(kept);
}

bool SlurmExecutor::busy() const {
  if (!queued_.empty() || !cancelled_.empty()) return true;
  for (const auto& [id, job] : jobs_) {
    if (!is_final(job.state)) return true;
  }
  return false;
}

std::vector<std::string> SlurmExecutor::describe(const Invocation& invocation,
                                                 const std::vector<std::string>& after_names) {
  Invocation kept = invocation;
  kept.after = after_names;  // the runner's dry-run ids are not ours; stage names are unique
  described_.push_back({invocation.name, kept});
  return {invocation.name + ": " + shell_quote(invocation.argv)};
}

std::vector<std::string> SlurmExecutor::describe_submissions() {
  std::vector<std::string> lines;
  std::map<std::string, std::string> ids;
  flush(described_, ids, [&](const Batch& batch, const std::vector<Invocation>& ready) {
    std::string id = "J";  // appended: GCC 12 -O3 warns (-Wrestrict) on "J" + string
    id += std::to_string(lines.size() + 1);
    std::string line =
        id + ": " + shell_quote(sbatch_command(batch, ready, script_path(batch, ready)));
    for (std::size_t m = 0; m < batch.members.size(); ++m) {
      line +=
          (m == 0 ? "    # " : ", ") + member_id(id, batch, m) + " " + ready[batch.members[m]].name;
    }
    lines.push_back(line);
    return id;
  });
  return lines;
}

}  // namespace chuteflow::pipeline
