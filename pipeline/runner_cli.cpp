#include "pipeline/runner_cli.h"

#include "pipeline/cost_model.h"
#include "pipeline/errors.h"
#include "pipeline/interrupt.h"
#include "pipeline/local_executor.h"
#include "pipeline/runner.h"
#include "pipeline/runner_summary.h"
#include "pipeline/shard_merge.h"
#include "pipeline/slurm_executor.h"
#include "pipeline/stage_cli.h"
#include "pipeline/stage_registry.h"
#include "pipeline/state_export.h"
#include "pipeline/report/catalog_loader.h"
#include "pipeline/stages/report_stage.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/workflow.h"

#include "core/config_reader.h"
#include "db/catalog.h"
#include "db/query.h"

#include <CLI/CLI.hpp>

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

namespace chuteflow::pipeline {

namespace {

/// The 1-minute load average (/proc/loadavg), 0 where it cannot be read.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = 0.0;
  return in >> load ? load : 0.0;
}

/// The width of the terminal on stdout, 0 where it has none.
int terminal_columns() {
  winsize size{};
  return ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 ? size.ws_col : 0;
}

struct RunFlags {
  std::string workflow;
  std::string catalog = "chuteflow.db";
  int jobs = 0;  // 0: the machine's cores
  bool dry_run = false;
  std::string executor = "local";
  SlurmSpec slurm;  // command-line overrides of the workflow's "slurm" section
  int threads_per_job = 1;
};

std::filesystem::path own_directory(const char* argv0) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) return self.parent_path();
  return std::filesystem::absolute(argv0).parent_path();
}

std::filesystem::path work_directory(const std::filesystem::path& catalog,
                                     const std::string& workflow) {
  return std::filesystem::absolute(catalog).string() + ".runs/" + workflow;
}

/// Validates every node's config with the owning library, naming the workflow node on error.
void validate_plan(const Plan& plan, const std::string& source) {
  for (const PlanNode& node : plan.nodes) {
    try {
      canonical_stage_config(node.request.stage, node.request.config);
    } catch (const std::exception& error) {
      throw InputError(source + ": " + node.request.title() + ": " + error.what());
    }
  }
}

/// Shards of jobs that finished while no runner was watching (the runner was killed): merged
/// first, so that a rerun resubmits only what is missing.
void merge_leftover_shards(db::Catalog& catalog, const InvocationSettings& settings) {
  const std::filesystem::path dir = settings.work_dir / "shards";
  if (!std::filesystem::exists(dir)) return;
  db::OpenOptions read_only;
  read_only.read_only = true;
  read_only.create_if_missing = false;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".db") continue;
    const db::Catalog shard = db::Catalog::open(entry.path(), read_only);
    const MergeReport report = merge_shard(catalog, shard);
    if (report.merged > 0) {
      std::cout << "merged " << report.merged << " finished execution(s) from "
                << entry.path().filename().string() << "\n";
    }
  }
}

/// Names the workflow's simulations (settle, flow) whose recorded result is `unstable` (ended now
/// or in an earlier run: not rerun until their inputs change) with the cause the catalog holds;
/// returns how many. (The sample of an unstable flow is recorded unstable too, with the flow's
/// message: not listed twice.)
int report_unstable(const Plan& plan, Resolver& resolver) {
  int count = 0;
  for (const PlanNode& node : plan.nodes) {
    const Resolution& resolution = resolver.resolve(node.request);
    if (!declaration_of(node.request.stage).runs_simulation || !resolution.existing ||
        resolution.existing->execution.status != db::Status::kUnstable) {
      continue;
    }
    if (count++ == 0)
      std::cout << "unstable results (recorded; rerun only when a config changes):\n";
    std::cout << "  " << node.request.title() << " (execution "
              << resolution.existing->execution.id.value
              << "): " << resolution.existing->execution.message << "\n";
  }
  return count;
}

/// The exit code of a finished `chuteflow run`: 1 when a stage failed, else 4 when the workflow
/// holds an unstable result (docs/workflows.md), else 0.
int run_exit_code(const RunSummary& summary, int unstable) {
  if (!summary.ok()) return kExitFailure;
  return unstable > 0 ? kExitUnstable : kExitOk;
}

/// The catalog a `run` plans against: the given file (read-only for a dry run), or for a dry run
/// where the file does not exist, an empty scratch catalog in a temporary folder, removed when
/// the run ends, so that a mistyped --catalog creates nothing.
class DryRunCatalog {
 public:
  DryRunCatalog(const std::filesystem::path& catalog, bool dry_run)
      : path_(catalog), dry_run_(dry_run) {
    if (!dry_run || std::filesystem::exists(catalog)) return;
    std::string pattern =
        (std::filesystem::temp_directory_path() / "chuteflow-dry-run-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("cannot create a temporary folder for the dry run");
    }
    scratch_ = pattern;
    path_ = scratch_ / "empty.db";
  }
  ~DryRunCatalog() {
    std::error_code ignored;
    if (!scratch_.empty()) std::filesystem::remove_all(scratch_, ignored);
  }
  DryRunCatalog(const DryRunCatalog&) = delete;
  DryRunCatalog& operator=(const DryRunCatalog&) = delete;

  db::Catalog open() const {
    if (!scratch_.empty()) return db::Catalog::open(path_);
    db::OpenOptions options;
    options.read_only = dry_run_;
    options.create_if_missing = !dry_run_;
    return db::Catalog::open(path_, options);
  }

 private:
  std::filesystem::path path_;
  bool dry_run_;
  std::filesystem::path scratch_;
};

int command_run(RunFlags flags, const char* argv0) {
  const Workflow workflow = load_workflow(flags.workflow);
  const Plan plan = build_plan(workflow);
  validate_plan(plan, flags.workflow);
  if (flags.jobs < 0) throw InputError("--jobs = " + std::to_string(flags.jobs) + ": must be >= 1");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (flags.jobs == 0) flags.jobs = cores;  // the default: the machine's cores
  const DryRunCatalog dry_run_catalog(flags.catalog, flags.dry_run);
  db::Catalog catalog = dry_run_catalog.open();
  if (!flags.dry_run) {
    for (const db::Execution& stale : catalog.recover_stale()) {
      std::cout << "recovered an interrupted " << stale.key.stage << " execution " << stale.id.value
                << " (pid " << stale.pid << "); it resumes from its last "
                << "checkpoint\n";
    }
  }
  CatalogStack catalogs(catalog);
  Resolver resolver = make_resolver(catalogs);
  const std::vector<Resolution> resolutions = resolve_plan(plan, resolver);
  std::cout << "workflow " << workflow.name << " (" << plan.nodes.size() << " stages) on "
            << flags.catalog << (flags.dry_run ? " — dry run" : "") << "\n";
  print_plan(std::cout, plan, resolutions);

  InvocationSettings settings;
  settings.bin_dir = own_directory(argv0);
  settings.catalog = std::filesystem::absolute(flags.catalog);
  settings.work_dir = work_directory(flags.catalog, workflow.name);
  const double load = load_average();
  settings.threads = threads_per_job(cores, flags.jobs, load);
  const bool slurm = flags.executor == "slurm";
  std::unique_ptr<Executor> executor;
  if (slurm) {
    SlurmSpec spec = workflow.slurm;
    if (!flags.slurm.partition.empty()) spec.partition = flags.slurm.partition;
    if (!flags.slurm.account.empty()) spec.account = flags.slurm.account;
    if (!flags.slurm.time_limit.empty()) spec.time_limit = flags.slurm.time_limit;
    spec.extra.insert(spec.extra.end(), flags.slurm.extra.begin(), flags.slurm.extra.end());
    settings.shards = true;
    // On a cluster each job gets what the workflow asks for, not a share of this machine.
    settings.threads = std::max(1, flags.threads_per_job);
    executor = std::make_unique<SlurmExecutor>(spec, settings.work_dir / "slurm", std::cout);
  } else {
    executor = std::make_unique<LocalExecutor>(flags.jobs);
  }
  if (!slurm && settings.threads < threads_per_job(cores, flags.jobs)) {
    std::cout << "load " << load << " on " << cores << " cores: " << settings.threads
              << " thread(s) per job\n";
  }
  if (flags.dry_run) {
    std::cout << "commands ("
              << (slurm ? "sbatch" : std::to_string(flags.jobs) + " job(s) at a time") << ", "
              << settings.threads << " thread(s) each; the request files they name are written "
              << "when the workflow runs):\n";
    run_plan(plan, resolutions, *executor, settings, true, std::cout);
    const std::vector<std::string> submissions = executor->describe_submissions();
    if (!submissions.empty()) std::cout << "submissions (J<n>: the job id sbatch would print):\n";
    for (const std::string& line : submissions) std::cout << "  " << line << "\n";
    // A cluster runs every job side by side (0); here they share this machine's cores.
    print_cost_estimate(std::cout, plan, resolutions, slurm ? 0 : cores);
    return kExitOk;
  }
  if (slurm) merge_leftover_shards(catalog, settings);
  // A cluster job's shard is merged first; then the catalog has the result and its warning.
  const JobFinished on_result = [&](const PlanNode& node, const JobUpdate&) {
    const std::filesystem::path shard_path = shard_file(settings, node.request);
    // (A job that found its result up to date wrote no shard.)
    if (slurm && std::filesystem::exists(shard_path)) {
      db::OpenOptions read_only;
      read_only.read_only = true;
      read_only.create_if_missing = false;
      const db::Catalog shard = db::Catalog::open(shard_path, read_only);
      const MergeReport report = merge_shard(catalog, shard);
      std::cout << "merged    " << node.request.title() << ": " << report.merged
                << " execution(s) into " << flags.catalog << "\n";
    }
    Resolver now = make_resolver(catalogs);
    return stage_warning(now.resolve(node.request));
  };
  const InterruptScope interrupt;
  ProgressBoardOptions display;
  display.workflow = workflow.name;
  display.terminal = is_terminal(stdout);
  display.columns = terminal_columns();
  ProgressBoard board(std::cout, display);
  const RunSummary summary =
      run_plan(plan, resolutions, *executor, settings, false, std::cout, on_result,
               [&interrupt] { return interrupt.received(); }, &board);
  if (summary.interrupted_by != 0) return 128 + summary.interrupted_by;
  // What the catalog says now.
  Resolver after = make_resolver(catalogs);
  if (summary.submitted == 0) {
    print_run_results(std::cout, plan, after, catalog);
    return run_exit_code(summary, report_unstable(plan, after));
  }

  int up_to_date = 0;
  for (const PlanNode& node : plan.nodes) {
    const ResolutionState state = after.resolve(node.request).state;
    if (state == ResolutionState::kUpToDate || state == ResolutionState::kRecorded) ++up_to_date;
  }
  std::cout << summary.succeeded << " stage(s) ran (" << summary.unstable << " of them unstable), "
            << summary.failed << " failed, " << summary.skipped << " skipped; " << up_to_date
            << " of " << plan.nodes.size() << " stages have their result\n";
  if (summary.simulations == 0)
    std::cout << "no simulation ran: fit/predict read the catalog only\n";
  print_run_results(std::cout, plan, after, catalog);
  return run_exit_code(summary, report_unstable(plan, after));
}

/// "largest overlap 0.0412 d, 0.3 % of contact-steps > 0.05 d, 0 % > 0.1 d, fastest impact 11.5
/// sqrt(g d)": a flow's contact figures (docs/stability.md), for its status line.
std::string contact_text(const report::ContactFigures& c) {
  std::ostringstream out;
  out << std::setprecision(3) << "largest overlap " << c.max_overlap << " d, "
      << 100.0 * c.above_5_percent << " % of contact-steps > 0.05 d, "
      << 100.0 * c.above_10_percent << " % > 0.1 d, fastest impact " << c.max_impact_speed
      << " sqrt(g d)";
  return out.str();
}

int command_status(const RunFlags& flags) {
  const Workflow workflow = load_workflow(flags.workflow);
  const Plan plan = build_plan(workflow);
  validate_plan(plan, flags.workflow);
  db::OpenOptions options;
  options.read_only = true;
  options.create_if_missing = false;
  if (!std::filesystem::exists(flags.catalog)) {
    std::cout << "no catalog at " << flags.catalog << ": nothing has run\n";
  }
  std::optional<db::Catalog> catalog;
  if (std::filesystem::exists(flags.catalog))
    catalog.emplace(db::Catalog::open(flags.catalog, options));
  if (!catalog) return kExitOk;
  CatalogStack catalogs(*catalog);
  Resolver resolver = make_resolver(catalogs);
  // Jobs this workflow submitted to SLURM, by stage title (the latest submission wins).
  std::map<std::string, std::string> jobs;
  std::ifstream journal(job_journal(work_directory(flags.catalog, workflow.name) / "slurm"));
  for (std::string line; std::getline(journal, line);) {
    const std::size_t tab = line.find('\t');
    if (tab != std::string::npos) jobs[line.substr(tab + 1)] = line.substr(0, tab);
  }
  std::cout << std::left << std::setw(10) << "stage" << std::setw(44) << "scene"
            << "state\n";
  for (const PlanNode& node : plan.nodes) {
    const Resolution& resolution = resolver.resolve(node.request);
    std::string state(to_string(resolution.state));
    if (resolution.existing) {
      state += " (" + std::string(db::to_string(resolution.existing->execution.status)) +
               ", execution " + std::to_string(resolution.existing->execution.id.value) + ")";
    }
    if (auto job = jobs.find(node.request.title()); job != jobs.end()) {
      state += "  [slurm job " + job->second + ": " + slurm_state(job->second) + "]";
    }
    std::cout << std::setw(10) << stage_name(node.request.stage) << std::setw(44)
              << node.request.label << state << "\n";
    if (node.request.stage == StageKind::flow && resolution.existing) {
      const auto contacts =
          report::contact_figures(catalog->scalars(resolution.existing->execution.id));
      if (contacts) std::cout << std::setw(10) << "" << contact_text(*contacts) << "\n";
    }
    if (const std::string warning = stage_warning(resolution); !warning.empty()) {
      std::cout << std::setw(10) << "" << "warning: " << warning << "\n";
    }
  }
  return kExitOk;
}

/// `chuteflow report`: from the runner's request file, or the report node of a workflow.
int command_report(const RunFlags& flags, const std::string& request_file,
                   const std::string& out_dir, int threads, const std::string& shard_path) {
  StageRequest request;
  if (!request_file.empty()) {
    if (!out_dir.empty()) {
      throw InputError("--out " + out_dir +
                       ": give it with a WORKFLOW; a --request names its folder");
    }
    request = StageRequest::from_json(core::read_document(request_file, "--request"), "request");
  } else {
    if (flags.workflow.empty()) throw InputError("give a WORKFLOW or --request FILE");
    Workflow workflow = load_workflow(flags.workflow);
    workflow.report.enabled = true;
    if (!out_dir.empty()) workflow.report.output = out_dir;
    const Plan plan = build_plan(workflow);
    request = plan.nodes.back().request;
  }
  if (!std::filesystem::exists(flags.catalog)) {
    throw InputError("--catalog " + flags.catalog + ": no catalog there");
  }
  if (shard_path.empty()) {
    db::Catalog catalog = db::Catalog::open(flags.catalog);
    CatalogStack catalogs(catalog);
    StageContext context{catalogs, threads, std::cout, false};
    run_report(request, context, catalog);
    return kExitOk;
  }
  db::OpenOptions read_only;
  read_only.read_only = true;
  read_only.create_if_missing = false;
  const db::Catalog main_catalog = db::Catalog::open(flags.catalog, read_only);
  db::Catalog shard = db::Catalog::open(shard_path);
  CatalogStack catalogs(shard);
  catalogs.add_fallback(main_catalog);
  StageContext context{catalogs, threads, std::cout, false};
  run_report(request, context, main_catalog);
  return kExitOk;
}

}  // namespace

int chuteflow_main(int argc, char** argv) {
  CLI::App app("chuteflow: the make-style workflow runner over the catalog", "chuteflow");
  app.set_version_flag("--version", version_text());
  app.footer("Example: chuteflow run workflows/quickstart.json   (then: chuteflow status, "
             "chuteflow query bulk, chuteflow report)");
  app.require_subcommand(1);
  RunFlags flags;
  CLI::App* run = app.add_subcommand("run", "run a workflow: only what is not up to date runs");
  run->add_option("workflow", flags.workflow, "workflow JSON (workflows/*.json)")->required();
  run->footer("Example: chuteflow run workflows/quickstart.json --dry-run");
  run->add_option("--catalog", flags.catalog, "the catalog file")->capture_default_str();
  run->add_option("--jobs", flags.jobs,
                  "stages run in parallel, each with cores / jobs threads; default: one per core");
  run->add_flag("--dry-run", flags.dry_run,
                "print the plan and the commands; run nothing, write nothing");
  run->add_option("--executor", flags.executor, "local or slurm")
      ->check(CLI::IsMember({"local", "slurm"}));
  run->add_option("--partition", flags.slurm.partition, "slurm: sbatch --partition");
  run->add_option("--account", flags.slurm.account, "slurm: sbatch --account");
  run->add_option("--time-limit", flags.slurm.time_limit, "slurm: sbatch --time");
  run->add_option("--sbatch-option", flags.slurm.extra, "slurm: a further sbatch option");
  run->add_option("--threads-per-job", flags.threads_per_job, "slurm: --cpus-per-task of each job");

  CLI::App* status = app.add_subcommand("status", "each stage's state in the catalog");
  status->add_option("workflow", flags.workflow, "workflow JSON")->required();
  status->add_option("--catalog", flags.catalog, "the catalog file; default ./chuteflow.db");

  std::string view;
  std::string where;
  std::string format = "table";
  CLI::App* query = app.add_subcommand("query", "rows of a catalog view (read-only)");
  query->add_option("view", view, "bulk, runs, fits, fit_stats, predictions, ...")->required();
  query->add_option("--where", where, "SQL expression over the view's columns");
  query->add_option("--format", format, "csv, json or table");
  query->add_option("--catalog", flags.catalog, "the catalog file; default ./chuteflow.db");
  double time_limit_s = 60.0;
  query->add_option("--time-limit", time_limit_s, "seconds before the query is stopped; default 60")
      ->check(CLI::Range(1e-3, 1e6));

  std::string request_file;
  CLI::App* report = app.add_subcommand("report", "the HTML report of a workflow");
  report->add_option("workflow", flags.workflow, "workflow JSON");
  report->add_option("--request", request_file, "a report request (as the runner writes it)");
  std::string out_dir;
  report->add_option("--out", out_dir,
                     "folder of the HTML report (default: the workflow's report.output, else "
                     "report/<workflow name>)");
  report->add_option("--catalog", flags.catalog, "the catalog file; default ./chuteflow.db");
  int threads = 1;
  report->add_option("--threads", threads, "unused; accepted like every stage");
  std::string shard_path;
  report->add_option("--shard", shard_path, "cluster jobs: record the execution in this shard");

  StateExportRequest export_request;
  CLI::App* exporter = app.add_subcommand(
      "export", "a stored state as a LIGGGHTS/LAMMPS data file, a dump custom frame and VTK");
  exporter->add_option("run_id", export_request.run_id, "the run (chuteflow query runs)")
      ->required();
  exporter->add_option("--role", export_request.role,
                       "settled_state or final_state; default: the run's one state");
  exporter->add_option("--out", export_request.out_prefix,
                       "writes OUT.data, OUT.dump and OUT.vtk")
      ->required();
  exporter->add_option("--headroom", export_request.options.headroom,
                       "data file: box top above the highest centre, in d")
      ->capture_default_str();
  exporter->add_option("--catalog", flags.catalog, "the catalog file; default ./chuteflow.db");

  // CLI11 reports a mistyped command as "A subcommand is required": name it and the commands.
  const std::vector<CLI::App*> commands_known = app.get_subcommands({});
  const auto is_command = [&](const CLI::App* command) { return command->get_name() == argv[1]; };
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(commands_known.begin(), commands_known.end(), is_command)) {
    std::string commands;
    for (const CLI::App* command : commands_known) {
      if (!commands.empty()) commands += ", ";
      commands += command->get_name();
    }
    std::cerr << "chuteflow: unknown command '" << argv[1] << "' (commands: " << commands
              << ")\nRun with --help for more information.\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return exit_code_of_parse(app.exit(error));
  }
  try {
    if (*run) return command_run(flags, argv[0]);
    if (*status) return command_status(flags);
    if (*query) {
      const db::QueryLimits limits{std::chrono::milliseconds(
          static_cast<std::int64_t>(std::ceil(time_limit_s * 1000.0)))};
      db::run_query(flags.catalog, view, where, db::query_format_from_string(format), std::cout,
                    limits);
      return kExitOk;
    }
    if (*report) return command_report(flags, request_file, out_dir, threads, shard_path);
    if (*exporter) {
      export_request.catalog = flags.catalog;
      for (const auto& path : export_state(export_request)) {
        std::cout << "wrote " << path.string() << "\n";
      }
      return kExitOk;
    }
  } catch (...) {
    return exit_code_of_current_exception("chuteflow", std::cerr);
  }
  return kExitOk;
}

}  // namespace chuteflow::pipeline
