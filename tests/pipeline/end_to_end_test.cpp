// The real stage executables on a tiny workflow and a real catalog file: the first run computes
// every stage and lists the angle in the `bulk` view with its verdict, the second is all up to
// date, editing the angle reruns only that scene's flow and sample, a sample rerun on a damaged
// flow artifact fails with the reason in the runner's output; a `chuteflow run` killed with
// SIGKILL during a flow, after two checkpoints of which the latest is then damaged, resumes from
// the earlier one on the rerun and ends bit for bit equal to an uninterrupted run; a runner
// stopped with SIGTERM stops its stages before it exits; an unstable flow exits 4, is recorded and
// sampled as unstable and is not rerun; a flow on an unstable settle exits "blocked".
#include "db/catalog.h"
#include "db/query.h"
#include "dem/scene.h"
#include "dem/version.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace chuteflow {
namespace {

using ::testing::HasSubstr;

const char* kTinyWorkflow = R"({
  "name": "tiny",
  "scene": {"box_x": 6, "box_z": 6, "particle_count": 200, "seed": 3,
            "contact": {"young_modulus_pa": 1.0e5, "restitution": 0.5, "friction": 0.5},
            "insertion": {"height": 40}, "settle": {"max_time": 100}},
  "flow": {"theta_deg": 24, "duration": 20, "output_interval": 0.1, "profile_interval": 0.5,
           "checkpoint_interval": 2},
  "studies": [{"vary": {"flow.theta_deg": [24]}}],
  "report": {"enabled": false}
})";

class EndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("chuteflow-e2e-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "tiny.json") << kTinyWorkflow;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// Starts `sh -c "<command> > log 2>&1"` in dir_, in its own process group.
  pid_t start(const std::string& command_line, const std::string& log) {
    const std::string command =
        "cd " + dir_.string() + " && exec " + command_line + " > " + log + " 2>&1";
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attributes, 0);
    const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
    pid_t pid = -1;
    EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, &attributes, const_cast<char**>(argv), environ),
              0);
    posix_spawnattr_destroy(&attributes);
    return pid;
  }

  /// Starts `chuteflow run <workflow> --catalog <catalog>`.
  pid_t start_run(const std::string& catalog, const std::string& log,
                  const std::string& workflow = "tiny.json") {
    return start(CHUTEFLOW_BIN_DIR "/chuteflow run " + workflow + " --catalog " + catalog, log);
  }

  static int wait_for(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  int run(const std::string& catalog, const std::string& log,
          const std::string& workflow = "tiny.json") {
    return wait_for(start_run(catalog, log, workflow));
  }

  /// The logs of every flow stage of the runs on `catalog`, concatenated.
  std::string flow_logs(const std::string& catalog) const {
    std::string all;
    const auto logs = dir_ / (catalog + ".runs") / "tiny" / "logs";
    for (const auto& entry : std::filesystem::directory_iterator(logs)) {
      if (entry.path().filename().string().starts_with("flow-")) {
        std::ifstream in(entry.path());
        all += std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      }
    }
    return all;
  }

  std::string text(const std::string& log) const {
    std::ifstream in(dir_ / log);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return buffer.str();
  }

  std::filesystem::path dir_;
};

db::Execution done_flow(const db::Catalog& catalog, double theta_deg) {
  db::ExecutionFilter filter;
  filter.stage = "flow";
  filter.statuses = {db::Status::kDone};
  std::vector<db::Execution> flows = catalog.executions(filter);
  std::erase_if(flows, [&](const db::Execution& flow) {
    return flow.key.config.value("theta_deg", 0.0) != theta_deg;
  });
  EXPECT_EQ(flows.size(), 1u);
  return flows.at(0);
}

nlohmann::json bulk_view(const std::filesystem::path& catalog) {
  std::ostringstream rows;
  db::run_query(catalog, "bulk", "", db::QueryFormat::kJson, rows);
  return nlohmann::json::parse(rows.str());
}

TEST_F(EndToEnd, SecondRunIsUpToDateAndAKilledFlowResumesBitForBit) {
  ASSERT_EQ(run("a.db", "a1.log"), 0) << text("a1.log");
  EXPECT_THAT(text("a1.log"), HasSubstr("finished  sample theta_deg=24"));
  // The angle is in the bulk view whatever its verdict (20 t0 is short: often not yet steady);
  // only a steady row carries rheology.
  const nlohmann::json rows = bulk_view(dir_ / "a.db");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("theta_deg"), 24.0);
  // (A 5d layer is often too thin for a bulk slab: "no bulk region".)
  EXPECT_THAT((std::vector<std::string>{"steady", "accelerating", "decelerating", "arrested",
                                        "no bulk region"}),
              ::testing::Contains(rows[0].at("status").get<std::string>()));
  EXPECT_EQ(rows[0].at("status") == "steady", !rows[0].at("I").is_null()) << rows.dump();
  // The end of the run: the results table, the warnings, where the catalog is.
  EXPECT_THAT(text("a1.log"), ::testing::ContainsRegex(
                                  "results \\(every column: chuteflow query bulk\\):\n"
                                  "  theta +verdict +I +phi +mu +scene\n"
                                  "  24 +" + rows[0].at("status").get<std::string>()));
  EXPECT_THAT(text("a1.log"), HasSubstr("catalog: " + (dir_ / "a.db").string() + "\n"));
  // A sample's message (a 20 t0 flow of 200 grains often comes to rest or has no bulk region) is
  // a warning under its line, in the list at the end and in status.
  std::string sample_message;
  {
    db::ExecutionFilter filter;
    filter.stage = "sample";
    const db::Catalog catalog = db::Catalog::open(dir_ / "a.db");
    sample_message = catalog.executions(filter).at(0).message;
  }
  if (!sample_message.empty()) {
    EXPECT_THAT(text("a1.log"), HasSubstr("finished  sample theta_deg=24\n  warning: " +
                                          sample_message + "\n"));
    EXPECT_THAT(text("a1.log"),
                HasSubstr("warnings:\n  sample theta_deg=24: " + sample_message + "\n"));
  }
  // status shows the flow's overlaps beside its state, and the stages' warnings.
  ASSERT_EQ(wait_for(start(CHUTEFLOW_BIN_DIR "/chuteflow status tiny.json --catalog a.db",
                           "status.log")),
            0);
  EXPECT_THAT(text("status.log"), ::testing::ContainsRegex(
                                      "flow +theta_deg=24 +up to date \\(done, execution [0-9]+\\)\n"
                                      " +largest overlap [0-9.e-]+ d, [0-9.e-]+ % of contact-steps "
                                      "> 0.05 d, [0-9.e-]+ % > 0.1 d, fastest impact [0-9.e-]+ "
                                      "sqrt\\(g d\\)\n"))
      << text("status.log");
  if (!sample_message.empty()) {
    EXPECT_THAT(text("status.log"), HasSubstr("  warning: " + sample_message + "\n"));
  }
  ASSERT_EQ(run("a.db", "a2.log"), 0) << text("a2.log");
  EXPECT_THAT(text("a2.log"), HasSubstr("everything is up to date"));
  EXPECT_THAT(text("a2.log"), ::testing::Not(HasSubstr("started")));

  // Editing the angle reruns that scene's flow and sample only: the settled bed is shared.
  std::string edited = kTinyWorkflow;
  edited.replace(edited.find("[24]"), 4, "[25]");
  // With VTK snapshots: the end of the run says where they are.
  edited.replace(edited.find("\"checkpoint_interval\": 2"), 24,
                 "\"checkpoint_interval\": 2, \"vtk\": {\"interval\": 10}");
  std::ofstream(dir_ / "tiny25.json") << edited;
  ASSERT_EQ(run("a.db", "a3.log", "tiny25.json"), 0) << text("a3.log");
  EXPECT_THAT(text("a3.log"), ::testing::ContainsRegex("\nVTK:     flow theta_deg=25: " +
                                                       dir_.string() +
                                                       "/vtk/[0-9a-f]+/flow\\.vtk\\.series\n"))
      << text("a3.log");
  EXPECT_THAT(text("a3.log"), HasSubstr("[up to date] settle"));
  EXPECT_THAT(text("a3.log"), HasSubstr("started   flow theta_deg=25"));
  EXPECT_THAT(text("a3.log"), HasSubstr("started   sample theta_deg=25"));
  EXPECT_THAT(text("a3.log"), ::testing::Not(HasSubstr("started   settle")));
  EXPECT_THAT(text("a3.log"), ::testing::Not(HasSubstr("theta_deg=24")));
  EXPECT_EQ(bulk_view(dir_ / "a.db").size(), 2u);

  // A damaged input artifact met by a rerun sample: the runner's own output says why it failed.
  {
    const db::Catalog catalog = db::Catalog::open(dir_ / "a.db");
    const db::Execution flow = done_flow(catalog, 25.0);
    for (const db::OutputArtifact& output : catalog.artifacts(flow.id)) {
      if (output.role != "profile_frames") continue;
      std::fstream file(catalog.artifact_path(output.artifact.hash),
                        std::ios::in | std::ios::out | std::ios::binary);
      file.seekp(20);
      file.write("damaged", 7);
    }
  }
  std::string resampled = edited;
  resampled.replace(resampled.find("\"report\""), 8,
                    "\"sample\": {\"shear_rate_half_window\": 3}, \"report\"");
  std::ofstream(dir_ / "tiny25s.json") << resampled;
  EXPECT_EQ(run("a.db", "a4.log", "tiny25s.json"), 1) << text("a4.log");
  EXPECT_THAT(text("a4.log"), HasSubstr("is damaged: its bytes hash to")) << text("a4.log");

  // The same workflow on a second catalog, killed once the flow has written two checkpoints.
  const pid_t pid = start_run("b.db", "b1.log");
  bool checkpointed = false;
  for (int i = 0; i < 1200 && !checkpointed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!std::filesystem::exists(dir_ / "b.db")) continue;
    try {
      db::OpenOptions options;
      options.read_only = true;
      options.create_if_missing = false;
      const db::Catalog catalog = db::Catalog::open(dir_ / "b.db", options);
      db::ExecutionFilter filter;
      filter.stage = "flow";
      for (const db::Execution& flow : catalog.executions(filter)) {
        checkpointed = checkpointed || catalog.checkpoints(flow.id).size() >= 2;
      }
    } catch (const db::CatalogError&) {
      // Caught mid-creation: look again.
    }
  }
  ASSERT_TRUE(checkpointed) << text("b1.log");
  ::kill(-pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  // The latest checkpoint is damaged on disk: the rerun sets it aside and resumes from the one
  // before, and still ends bit for bit equal.
  double damaged_time = 0.0;
  {
    const db::Catalog catalog = db::Catalog::open(dir_ / "b.db");
    db::ExecutionFilter filter;
    filter.stage = "flow";
    const db::Execution flow = catalog.executions(filter).at(0);
    const db::Checkpoint latest = catalog.checkpoints(flow.id).back();
    damaged_time = latest.time;
    std::fstream file(catalog.artifact_path(latest.artifact.hash),
                      std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(100);
    file.write("damaged", 7);
  }

  ASSERT_EQ(run("b.db", "b2.log"), 0) << text("b2.log");
  EXPECT_THAT(text("b2.log"), HasSubstr("resumes from its last checkpoint"));
  std::ostringstream damage;
  damage << "the checkpoint at t = " << damaged_time;
  EXPECT_THAT(flow_logs("b.db"), HasSubstr(damage.str()));
  EXPECT_THAT(flow_logs("b.db"), HasSubstr("is damaged, set aside"));
  EXPECT_THAT(flow_logs("b.db"), HasSubstr("trying the previous checkpoint"));
  EXPECT_THAT(flow_logs("b.db"), HasSubstr("resuming from the checkpoint at t = "));

  const db::Catalog a = db::Catalog::open(dir_ / "a.db");
  const db::Catalog b = db::Catalog::open(dir_ / "b.db");
  const db::Execution flow_a = done_flow(a, 24.0);
  const db::Execution flow_b = done_flow(b, 24.0);
  EXPECT_EQ(flow_a.key_hash, flow_b.key_hash);
  // Bitwise: the artifacts have the same content hashes and the series are equal double by
  // double (operator== compares exactly).
  EXPECT_EQ(a.artifacts(flow_a.id), b.artifacts(flow_b.id));
  EXPECT_EQ(a.time_series(flow_a.id), b.time_series(flow_b.id));
  ASSERT_EQ(run("b.db", "b3.log"), 0);
  EXPECT_THAT(text("b3.log"), HasSubstr("everything is up to date"));
}

/// The stage processes whose command line names `catalog` (the runner's children).
std::vector<pid_t> processes_naming(const std::filesystem::path& catalog) {
  std::vector<pid_t> found;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "cmdline");
    std::string command_line((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
    std::replace(command_line.begin(), command_line.end(), '\0', ' ');
    if (command_line.find("/flow ") != std::string::npos &&
        command_line.find(catalog.string()) != std::string::npos) {
      found.push_back(std::stoi(name));
    }
  }
  return found;
}

TEST_F(EndToEnd, ATerminatedRunnerStopsItsStagesAndTheRerunCompletes) {
  const pid_t pid = start_run("c.db", "c1.log");
  bool flowing = false;
  for (int i = 0; i < 1200 && !flowing; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    flowing = !processes_naming(dir_ / "c.db").empty();
  }
  ASSERT_TRUE(flowing) << text("c1.log");
  ::kill(pid, SIGTERM);  // the runner alone, as a scheduler or `kill` would
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << text("c1.log");
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << text("c1.log");
  EXPECT_THAT(text("c1.log"), HasSubstr("interrupted by signal"));
  // Reaped before the runner exited: no flow keeps running unsupervised.
  EXPECT_THAT(processes_naming(dir_ / "c.db"), ::testing::IsEmpty());

  ASSERT_EQ(run("c.db", "c2.log"), 0) << text("c2.log");
  EXPECT_THAT(text("c2.log"), HasSubstr("finished  sample theta_deg=24"));
}

TEST_F(EndToEnd, AnUnstableFlowExitsFourIsRecordedAndIsNotRerun) {
  // The tiny scene's grains (1e5 Pa) overlap by ~0.02 d at rest; an overlap limit of 0.01 d makes
  // its flow unstable at once, as a too large dt would (docs/stability.md).
  std::string workflow = kTinyWorkflow;
  workflow.replace(workflow.find("\"checkpoint_interval\": 2"), 24,
                   "\"checkpoint_interval\": 2, \"instability\": {\"max_overlap_fraction\": 0.01, "
                   "\"warn_overlap_fraction\": 0.005}");
  std::ofstream(dir_ / "unstable.json") << workflow;
  const int first = run("u.db", "u1.log", "unstable.json");
  EXPECT_EQ(first, 4) << text("u1.log");  // kExitUnstable: neither done (0) nor failed (1)
  // The flow executable exited 4 (the executor says so); its sample still ran, to list the angle.
  EXPECT_THAT(text("u1.log"), HasSubstr("unstable  flow theta_deg=24: unstable: recorded"));
  EXPECT_THAT(text("u1.log"), HasSubstr("0 failed, 0 skipped"));
  EXPECT_THAT(text("u1.log"), HasSubstr("unstable results (recorded"));
  EXPECT_THAT(text("u1.log"), HasSubstr("flow theta_deg=24 (execution 2): unstable integration"));
  EXPECT_THAT(flow_logs("u.db"), HasSubstr("flow: unstable (recorded as execution 2)"));
  const nlohmann::json rows = bulk_view(dir_ / "u.db");
  ASSERT_EQ(rows.size(), 1u) << rows.dump();
  EXPECT_EQ(rows[0].at("status"), "unstable");
  EXPECT_TRUE(rows[0].at("I").is_null()) << rows.dump();
  // Nothing half-written: the unstable flow has no artifacts and no time series.
  {
    const db::Catalog catalog = db::Catalog::open(dir_ / "u.db");
    db::ExecutionFilter filter;
    filter.stage = "flow";
    const std::vector<db::Execution> flows = catalog.executions(filter);
    ASSERT_EQ(flows.size(), 1u);
    EXPECT_EQ(flows[0].status, db::Status::kUnstable);
    EXPECT_TRUE(catalog.artifacts(flows[0].id).empty());
    EXPECT_TRUE(catalog.time_series(flows[0].id).empty());
  }
  // The second run reruns nothing, and says again what is unstable, with the same exit code.
  EXPECT_EQ(run("u.db", "u2.log", "unstable.json"), 4) << text("u2.log");
  EXPECT_THAT(text("u2.log"), HasSubstr("everything is up to date"));
  EXPECT_THAT(text("u2.log"), ::testing::Not(HasSubstr("started")));
  EXPECT_THAT(text("u2.log"), HasSubstr("flow theta_deg=24 (execution 2): unstable integration"));
}

TEST_F(EndToEnd, AnUnstableSettleSkipsItsFlowsAndSamplesWithTheReason) {
  // dt = t_c is 3-5 x the largest stable dt (docs/stability.md): the settle blows up on the
  // first impacts. Its flows cannot use an unstable bed; they are skipped, not failed.
  std::string workflow = kTinyWorkflow;
  workflow.replace(workflow.find("\"seed\": 3,"), 10,
                   "\"seed\": 3, \"time_step\": {\"dt_fraction\": 1.0},");
  workflow.replace(workflow.find("[24]"), 4, "[24, 26]");
  std::ofstream(dir_ / "soft.json") << workflow;
  EXPECT_EQ(run("s.db", "s1.log", "soft.json"), 4) << text("s1.log");
  EXPECT_THAT(text("s1.log"), HasSubstr("unstable  settle"));
  EXPECT_THAT(text("s1.log"), HasSubstr("skipped   flow theta_deg=24: input settle"));
  EXPECT_THAT(text("s1.log"), HasSubstr("skipped   flow theta_deg=26: input settle"));
  EXPECT_THAT(text("s1.log"), HasSubstr("skipped   sample theta_deg=26: input flow theta_deg=26 "
                                        "is skipped"));
  EXPECT_THAT(text("s1.log"), HasSubstr("0 failed, 4 skipped"));
  // Only the settle is in the catalog; the plan now says why the rest does not run.
  EXPECT_EQ(db::Catalog::open(dir_ / "s.db").executions().size(), 1u);
  EXPECT_EQ(run("s.db", "s2.log", "soft.json"), 4) << text("s2.log");
  EXPECT_THAT(text("s2.log"), HasSubstr("[blocked]    flow theta_deg=24"));
  EXPECT_THAT(text("s2.log"), ::testing::Not(HasSubstr("started")));
}

TEST_F(EndToEnd, AFlowOnAnUnstableSettleExitsBlockedAndWritesNothing) {
  // A settle recorded unstable under the key the flow executable resolves its input to.
  db::ExecutionKey key;
  key.stage = "settle";
  key.config = dem::SceneConfig{}.to_json();
  key.engine_version = std::string(dem::engine_version());
  {
    db::Catalog catalog = db::Catalog::open(dir_ / "u.db");
    const db::ExecutionId id = catalog.begin_execution(key);
    catalog.mark_failed(id, db::Status::kUnstable, "an overlap of 0.1006 d");
  }
  const int code =
      wait_for(start(CHUTEFLOW_BIN_DIR "/flow --catalog u.db --settled 1 --theta 24", "u.log"));
  EXPECT_EQ(code, 3) << text("u.log");  // kExitBlocked: neither bad input (2) nor a failure (1)
  EXPECT_THAT(text("u.log"), HasSubstr("blocked: input settle"));
  EXPECT_THAT(text("u.log"), HasSubstr("ended unstable: an overlap of 0.1006 d"));
  const db::Catalog catalog = db::Catalog::open(dir_ / "u.db");
  EXPECT_EQ(catalog.executions().size(), 1u);
}

}  // namespace
}  // namespace chuteflow
