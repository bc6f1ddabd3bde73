#include "pipeline/stage_cli.h"

#include "pipeline/catalog_stack.h"
#include "pipeline/errors.h"
#include "pipeline/progress.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stage_runner.h"

#include "db/catalog.h"
#include "db/errors.h"
#include "dem/errors.h"
#include "fit/errors.h"

#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <optional>

namespace chuteflow::pipeline {

namespace {

struct CommonOptions {
  std::string catalog = "chuteflow.db";
  int threads = 1;
  std::string request_file;
  std::string shard;
  std::vector<std::string> read_catalogs;
};

struct StageFlags {
  std::string config_file;
  std::string settled;  // flow: execution id or key hash of the settle
  std::optional<double> theta_deg;
  std::optional<double> duration;
  std::optional<double> checkpoint_interval;
  std::string flow;  // sample: execution id or key hash of the flow
  std::string where;
  std::string model = "mk";
  std::string laws = "patro2024";
  std::optional<double> settled_height;
  bool json = false;
};

nlohmann::json read_json_file(const std::string& file, const std::string& what) {
  std::ifstream stream(file);
  if (!stream) throw InputError(what + " " + file + ": cannot open");
  try {
    return nlohmann::json::parse(stream);
  } catch (const nlohmann::json::parse_error& error) {
    throw InputError(what + " " + file + ": not valid JSON: " + error.what());
  }
}

std::string describe(StageKind stage) {
  switch (stage) {
    case StageKind::settle:
      return "settle: insert a scene's particles above the bumpy base and let them come to rest.\n"
             "Reads: --config scene.json (dem/scene.h). Writes to the catalog: an execution, the\n"
             "settled state (artifact settled_state), scalars layer_height, bulk_solids_fraction.";
    case StageKind::flow:
      return "flow: tilt a settled bed to theta and run it, checkpointing as it goes (a killed\n"
             "run resumes from its last checkpoint). Reads: the settle execution\n"
             "(--settled ID|KEY) and --config flow.json and/or --theta/--duration. Writes: the\n"
             "time series 'flow', the profile frames, the final state, checkpoints. Exits 3\n"
             "(blocked) when the settle ended unstable.";
    case StageKind::sample:
      return "sample: steady state, time-averaged profiles, bulk averages with error bars and\n"
             "spectra of one flow. Reads: the flow execution (--flow ID|KEY), optional --config\n"
             "sample.json. Writes: a bulk row with the verdict (steady, accelerating, arrested,\n"
             "unstable; rheology only when steady), onset_time, t95, and for a steady flow the\n"
             "profiles, the momentum-balance errors, the h_bulk series and the spectra.";
    case StageKind::fit:
      return "fit: joint fit of mu(I), phi(I), N1/P, N2/P over the bulk rows of the sampled runs\n"
             "matching --where (an SQL expression over the catalog's bulk view; steady rows\n"
             "only). Reads only the catalog; runs no simulation. Writes: the fit (laws,\n"
             "parameters, covariance).";
    case StageKind::predict:
      return "predict: the steady bulk flow (I, phi, H, mu) at --theta from the laws of a fit\n"
             "(--laws FIT-EXECUTION-ID) or the paper's (--laws patro2024). Reads only the "
             "catalog.\n"
             "Writes: the prediction; --json also prints it.";
    case StageKind::report:
      break;
  }
  return "";
}

std::optional<FoundExecution> find_by_reference(const CatalogStack& catalogs,
                                                const std::string& reference) {
  const bool numeric =
      !reference.empty() && reference.find_first_not_of("0123456789") == std::string::npos;
  if (numeric) {
    for (const db::Catalog* catalog : catalogs.all()) {
      if (auto execution = catalog->execution(db::ExecutionId{std::stoll(reference)})) {
        return FoundExecution{catalog, std::move(*execution)};
      }
    }
    return std::nullopt;
  }
  return catalogs.find(reference);
}

/// The request that produced a recorded execution: its inputs are followed through the key's
/// input hashes (each input contributes its key hash, then its artifacts' hashes, which never
/// name an execution).
StageRequest request_of(const CatalogStack& catalogs, const FoundExecution& found) {
  StageRequest request;
  request.stage = *parse_stage(found.execution.key.stage);
  request.config = found.execution.key.config;
  request.label = "execution " + std::to_string(found.execution.id.value);
  for (const std::string& hash : found.execution.key.input_hashes) {
    if (std::optional<FoundExecution> input = catalogs.find(hash)) {
      request.upstream().push_back(request_of(catalogs, *input));
    }
  }
  return request;
}

FoundExecution require(const CatalogStack& catalogs, const std::string& reference, StageKind stage,
                       const std::string& option) {
  if (reference.empty()) throw InputError(option + " is required (an execution id or key hash)");
  std::optional<FoundExecution> found = find_by_reference(catalogs, reference);
  if (!found) throw InputError(option + " " + reference + ": no such execution in the catalog");
  if (found->execution.key.stage != stage_name(stage)) {
    throw InputError(option + " " + reference + ": execution is a " + found->execution.key.stage +
                     ", not a " + std::string(stage_name(stage)));
  }
  const db::Status status = found->execution.status;
  // A sample records an unstable flow's angle; anything else needs a done input.
  const bool usable =
      status == db::Status::kDone || (stage == StageKind::flow && status == db::Status::kUnstable);
  if (!usable && has_result(status)) {
    // A recorded outcome upstream (e.g. an unstable settle): blocked, not bad input.
    throw BlockedError(option + " " + reference + ": blocked: input " +
                       std::string(stage_name(stage)) + " (execution " +
                       std::to_string(found->execution.id.value) + ") ended " +
                       std::string(db::to_string(status)) +
                       (found->execution.message.empty() ? "" : ": " + found->execution.message));
  }
  if (!usable) {
    throw InputError(option + " " + reference + ": execution ended " +
                     std::string(db::to_string(status)) + ", not done");
  }
  return *found;
}

StageRequest build_request(StageKind stage, const CommonOptions& common, const StageFlags& flags,
                           const CatalogStack& catalogs) {
  if (!common.request_file.empty()) {
    StageRequest request =
        StageRequest::from_json(read_json_file(common.request_file, "--request"), "request");
    if (request.stage != stage) {
      throw InputError("--request " + common.request_file + ": is a " +
                       std::string(stage_name(request.stage)) + " request");
    }
    return request;
  }
  StageRequest request;
  request.stage = stage;
  if (!flags.config_file.empty()) request.config = read_json_file(flags.config_file, "--config");
  switch (stage) {
    case StageKind::settle:
      if (flags.config_file.empty()) throw InputError("--config scene.json is required");
      break;
    case StageKind::flow: {
      if (flags.theta_deg) request.config["theta_deg"] = *flags.theta_deg;
      if (flags.duration) request.config["duration"] = *flags.duration;
      if (flags.checkpoint_interval)
        request.config["checkpoint_interval"] = *flags.checkpoint_interval;
      request.upstream() = {
          request_of(catalogs, require(catalogs, flags.settled, StageKind::settle, "--settled"))};
      break;
    }
    case StageKind::sample:
      request.upstream() = {
          request_of(catalogs, require(catalogs, flags.flow, StageKind::flow, "--flow"))};
      break;
    case StageKind::fit: {
      request.config["where"] = flags.where;
      request.config["model"] = flags.model;
      if (!request.config.contains("options")) request.config["options"] = nlohmann::json::object();
      db::ExecutionFilter filter;
      filter.stage = "sample";
      filter.statuses = {db::Status::kDone};
      for (const db::Catalog* catalog : catalogs.all()) {
        for (const db::Execution& execution : catalog->executions(filter)) {
          request.upstream().push_back(request_of(catalogs, {catalog, execution}));
        }
      }
      break;
    }
    case StageKind::predict: {
      if (!flags.theta_deg) throw InputError("--theta is required");
      request.config["laws"] = flags.laws;
      request.config["theta_deg"] = *flags.theta_deg;
      request.config["options"] = nlohmann::json::object();
      if (flags.settled_height) request.config["options"]["settled_height"] = *flags.settled_height;
      if (flags.laws != "patro2024") {
        const FoundExecution fitted = require(catalogs, flags.laws, StageKind::fit, "--laws");
        request.upstream() = {request_of(catalogs, fitted)};
        request.config["laws"] = "fit execution " + std::to_string(fitted.execution.id.value);
      }
      break;
    }
    case StageKind::report:
      break;
  }
  return request;
}

int run(StageKind stage, const CommonOptions& common, const StageFlags& flags) {
  if (common.threads < 1)
    throw InputError("--threads = " + std::to_string(common.threads) + ": must be >= 1");
  db::OpenOptions main_options;
  const bool creates = stage == StageKind::settle || stage == StageKind::predict;
  main_options.create_if_missing = creates && common.shard.empty();
  if (!main_options.create_if_missing && !std::filesystem::exists(common.catalog)) {
    if (!(stage == StageKind::settle && !common.shard.empty())) {
      throw InputError("--catalog " + common.catalog + ": no catalog there (run settle first)");
    }
  }
  std::optional<db::Catalog> main_catalog;
  std::optional<db::Catalog> shard;
  std::vector<db::Catalog> readers;
  if (common.shard.empty()) {
    main_catalog.emplace(db::Catalog::open(common.catalog, main_options));
  } else {
    shard.emplace(db::Catalog::open(common.shard));
    db::OpenOptions read_only;
    read_only.read_only = true;
    read_only.create_if_missing = false;
    for (const std::string& path : common.read_catalogs) {
      if (std::filesystem::exists(path)) readers.push_back(db::Catalog::open(path, read_only));
    }
    if (std::filesystem::exists(common.catalog)) {
      readers.push_back(db::Catalog::open(common.catalog, read_only));
    }
  }
  CatalogStack catalogs(shard ? *shard : *main_catalog);
  for (const db::Catalog& reader : readers) catalogs.add_fallback(reader);

  const StageRequest request = build_request(stage, common, flags, catalogs);
  StageContext context{catalogs, common.threads, std::cout, is_terminal(stdout)};
  const StageReport report = run_stage(request, context);
  if (stage == StageKind::predict && flags.json) {
    const std::vector<std::byte> bytes = read_input_artifact(
        {&catalogs.primary(), *catalogs.primary().execution(report.execution)}, "prediction");
    std::cout << std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()) << "\n";
  }
  if (report.status == db::Status::kUnstable) {
    std::cerr << stage_name(stage) << ": unstable (recorded as execution " << report.execution.value
              << "): " << report.message << "\n";
    return kExitUnstable;
  }
  return kExitOk;
}

}  // namespace

int stage_main(StageKind stage, int argc, char** argv) {
  CLI::App app(describe(stage), std::string(stage_name(stage)));
  CommonOptions common;
  StageFlags flags;
  app.add_option("--catalog", common.catalog, "the catalog file (SQLite); default ./chuteflow.db");
  app.add_option("--threads", common.threads,
                 "threads of the engine (results do not depend on it)");
  app.add_option("--request", common.request_file,
                 "a stage request file (JSON, as the workflow runner writes it) instead of flags");
  app.add_option("--shard", common.shard,
                 "write to this per-job catalog shard instead of --catalog (cluster jobs); "
                 "--catalog is then only read");
  app.add_option("--read-catalog", common.read_catalogs,
                 "further catalogs (shards of upstream jobs) to read inputs from");
  switch (stage) {
    case StageKind::settle:
      app.add_option("--config", flags.config_file, "scene JSON (dem/scene.h)");
      break;
    case StageKind::flow:
      app.add_option("--settled", flags.settled, "the settle execution: id or key hash");
      app.add_option("--config", flags.config_file, "flow JSON (dem/scene.h FlowConfig)");
      app.add_option("--theta", flags.theta_deg, "inclination in degrees (overrides the config)");
      app.add_option("--duration", flags.duration, "simulated time in sqrt(d/g)");
      app.add_option("--checkpoint-interval", flags.checkpoint_interval,
                     "simulated time between checkpoints");
      break;
    case StageKind::sample:
      app.add_option("--flow", flags.flow, "the flow execution: id or key hash");
      app.add_option("--config", flags.config_file,
                     "sample JSON (pipeline/sample/sample_config.h)");
      break;
    case StageKind::fit:
      app.add_option("--where", flags.where,
                     "SQL filter over the bulk view, e.g. \"theta_deg <= 38\"");
      app.add_option("--model", flags.model, "friction law: mk or jfp")
          ->check(CLI::IsMember({"mk", "jfp"}));
      app.add_option("--config", flags.config_file, "fit JSON {\"options\": {...}} (fit/fit.h)");
      break;
    case StageKind::predict:
      app.add_option("--laws", flags.laws, "patro2024, or the execution id of a fit");
      app.add_option("--theta", flags.theta_deg, "inclination in degrees");
      app.add_option("--settled-height", flags.settled_height, "settled layer height H_min in d");
      app.add_flag("--json", flags.json, "print the prediction as JSON");
      break;
    case StageKind::report:
      break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  }
  const std::string name(stage_name(stage));
  try {
    return run(stage, common, flags);
  } catch (const BlockedError& error) {
    std::cerr << name << ": " << error.what() << "\n";
    return kExitBlocked;
  } catch (const InputError& error) {
    std::cerr << name << ": " << error.what() << "\n";
  } catch (const dem::ConfigError& error) {
    std::cerr << name << ": " << error.what() << "\n";
  } catch (const fit::FitInputError& error) {
    std::cerr << name << ": " << error.what() << "\n";
  } catch (const db::QueryRefusedError& error) {
    std::cerr << name << ": " << error.what() << "\n";
  } catch (const db::InvalidArgumentError& error) {
    std::cerr << name << ": " << error.what() << "\n";
  } catch (const std::exception& error) {
    std::cerr << name << ": failed: " << error.what() << "\n";
    return kExitFailure;
  }
  return kExitBadInput;
}

}  // namespace chuteflow::pipeline
