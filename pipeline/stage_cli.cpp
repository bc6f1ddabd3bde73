#include "pipeline/stage_cli.h"

#include "pipeline/catalog_stack.h"
#include "pipeline/errors.h"
#include "pipeline/progress.h"
#include "pipeline/stage_flags.h"
#include "pipeline/stage_registry.h"
#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stage_runner.h"

#include "core/config_reader.h"
#include "db/catalog.h"
#include "dem/scene.h"
#include "dem/version.h"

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

std::optional<FoundExecution> find_by_reference(const CatalogStack& catalogs,
                                                const std::string& reference) {
  // An execution id is at most 18 digits (below 2^63); a longer number is no id of this catalog.
  const bool numeric = !reference.empty() && reference.size() <= 18 &&
                       reference.find_first_not_of("0123456789") == std::string::npos;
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

/// Removes a catalog file with its -wal, -shm and (unless it was there before) its store.
void remove_catalog_files(const std::string& catalog, bool keep_store) {
  std::error_code ignored;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(catalog + suffix, ignored);
  }
  if (!keep_store) std::filesystem::remove_all(catalog + ".store", ignored);
}

}  // namespace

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

FoundExecution require_input(const StageDeclaration& consumer, const CatalogStack& catalogs,
                             const std::string& reference, const std::string& option) {
  const std::string stage(stage_name(*consumer.upstream));
  if (reference.empty()) throw InputError(option + " is required (an execution id or key hash)");
  std::optional<FoundExecution> found = find_by_reference(catalogs, reference);
  if (!found) throw InputError(option + " " + reference + ": no such execution in the catalog");
  if (found->execution.key.stage != stage) {
    throw InputError(option + " " + reference + ": execution is a " + found->execution.key.stage +
                     ", not a " + stage);
  }
  const db::Status status = found->execution.status;
  const bool usable = input_usable(consumer.kind, status);
  if (!usable && has_result(status)) {
    // A recorded outcome upstream (e.g. an unstable settle): blocked, not bad input.
    throw BlockedError(option + " " + reference + ": blocked: input " + stage + " (execution " +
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

namespace {

/// Rethrows the bad input in flight with `source` (the file it came from) in front of its
/// message, unless the message names it already; anything else is rethrown as it is.
[[noreturn]] void rethrow_naming_source(const std::string& source) {
  try {
    throw;
  } catch (const core::InputError& error) {
    const std::string message = error.what();
    if (message.starts_with(source)) throw;
    throw core::InputError(source + ": " + message);
  }
}

StageRequest build_request(const StageDeclaration& stage, const CommonOptions& common,
                           const StageFlags& flags, const CatalogStack& catalogs) {
  if (!common.request_file.empty()) {
    StageRequest request =
        StageRequest::from_json(core::read_document(common.request_file, "--request"), "request");
    if (request.stage != stage.kind) {
      throw InputError("--request " + common.request_file + ": is a " +
                       std::string(stage_name(request.stage)) + " request");
    }
    return request;
  }
  StageRequest request;
  request.stage = stage.kind;
  if (!flags.config_file.empty()) request.config = core::read_document(flags.config_file, "--config");
  stage.complete_request(stage, flags, catalogs, request);
  return request;
}

int run(const StageDeclaration& stage, const CommonOptions& common, const StageFlags& flags) {
  if (common.threads < 1)
    throw InputError("--threads = " + std::to_string(common.threads) + ": must be >= 1");
  db::OpenOptions main_options;
  main_options.create_if_missing = stage.creates_catalog && common.shard.empty();
  if (!main_options.create_if_missing && !std::filesystem::exists(common.catalog)) {
    // A cluster job of a stage that starts from nothing writes only its shard.
    if (!(stage.creates_catalog && !stage.upstream && !common.shard.empty())) {
      throw InputError("--catalog " + common.catalog + ": no catalog there (run settle first)");
    }
  }
  std::optional<db::Catalog> main_catalog;
  std::optional<db::Catalog> shard;
  std::vector<db::Catalog> readers;
  const bool creates = main_options.create_if_missing && !std::filesystem::exists(common.catalog);
  const bool store_existed = std::filesystem::exists(common.catalog + ".store");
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

  // With --json stdout holds the JSON alone: the status lines go to stderr.
  std::ostream& log = flags.json ? std::cerr : std::cout;
  StageReport report;
  try {
    const StageRequest request = build_request(stage, common, flags, catalogs);
    StageContext context{catalogs, common.threads, log, is_terminal(flags.json ? stderr : stdout)};
    report = run_stage(request, context);
  } catch (...) {
    // A refused command creates nothing: the catalog it made holds no execution yet.
    if (creates && main_catalog && main_catalog->executions().empty()) {
      main_catalog.reset();
      remove_catalog_files(common.catalog, store_existed);
    }
    if (!common.request_file.empty()) rethrow_naming_source("--request " + common.request_file);
    throw;
  }
  if (flags.json) {
    const std::vector<std::byte> bytes =
        read_input_artifact({&catalogs.primary(), *catalogs.primary().execution(report.execution)},
                            std::string(stage.printed_artifact));
    std::cout << std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()) << "\n";
  }
  if (report.status == db::Status::kUnstable) {
    std::cerr << stage.name << ": unstable (recorded as execution " << report.execution.value
              << "): " << report.message << "\n";
    return kExitUnstable;
  }
  return kExitOk;
}

}  // namespace

std::string version_text() {
  return "chuteflow " CHUTEFLOW_VERSION " (engine " + std::string(dem::engine_version()) + ")";
}

int stage_main(std::string_view name, int argc, char** argv) {
  const StageDeclaration* found = find_stage(name);
  if (found == nullptr || found->add_options == nullptr) {
    std::cerr << name << ": no stage executable of that name\n";
    return kExitFailure;
  }
  const StageDeclaration& stage = *found;
  CLI::App app(std::string(stage.description), std::string(stage.name));
  app.set_version_flag("--version", version_text());
  app.option_defaults()->always_capture_default();
  if (!stage.example.empty()) app.footer("Example: " + std::string(stage.example));
  CommonOptions common;
  StageFlags flags;
  app.add_option("--catalog", common.catalog, "the catalog file (SQLite)");
  app.add_option("--threads", common.threads,
                 stage.runs_simulation
                     ? "threads of the engine (results do not depend on it)"
                     : "unused: this stage runs no simulation (accepted like every stage)")
      ->check(CLI::Range(1, dem::kMaxThreads));
  // What the workflow runner and cluster jobs pass: not for a user, so not in --help.
  app.add_option("--request", common.request_file,
                 "a stage request file (JSON, as the workflow runner writes it) instead of flags")
      ->group("");
  app.add_option("--shard", common.shard,
                 "write to this per-job catalog shard instead of --catalog (cluster jobs); "
                 "--catalog is then only read")
      ->group("");
  app.add_option("--read-catalog", common.read_catalogs,
                 "further catalogs (shards of upstream jobs) to read inputs from")
      ->group("");
  stage.add_options(app, flags);
  if (!stage.printed_artifact.empty()) {
    app.add_flag("--json", flags.json,
                 "print the " + std::string(stage.printed_artifact) + " as JSON");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return exit_code_of_parse(app.exit(error));
  }
  try {
    return run(stage, common, flags);
  } catch (...) {
    return exit_code_of_current_exception(stage.name, std::cerr);
  }
}

}  // namespace chuteflow::pipeline
