#include "pipeline/stages/report_stage.h"

#include "pipeline/errors.h"
#include "pipeline/report/catalog_loader.h"
#include "pipeline/report/report.h"
#include "pipeline/stages/stage_configs.h"

#include "db/sha256.h"

#include <fstream>
#include <set>
#include <sstream>

namespace chuteflow::pipeline {

namespace {

// The executions of a request's inputs, followed down to the settled beds.
void collect(const StageRequest& request, Resolver& resolver, std::set<std::int64_t>& ids) {
  for (const auto& [role, inputs] : request.inputs) {
    for (const StageRequest& input : inputs) {
      const Resolution& resolution = resolver.resolve(input);
      if (resolution.existing) ids.insert(resolution.existing->execution.id.value);
      collect(input, resolver, ids);
    }
  }
}

}  // namespace

std::filesystem::path accuracy_points_path(const nlohmann::json& config) {
  const auto it = config.find("accuracy_points");
  if (it == config.end()) return kDefaultAccuracyPoints;
  if (!it->is_string() || it->get<std::string>().empty()) {
    throw InputError("report.accuracy_points = " + it->dump() +
                     ": must be a non-empty path (default " + kDefaultAccuracyPoints + ")");
  }
  return it->get<std::string>();
}

nlohmann::json canonical_report_config(const nlohmann::json& config) {
  const std::filesystem::path path = accuracy_points_path(config);
  nlohmann::json canonical = config;
  canonical["report_format"] = report::kReportFormat;
  canonical["accuracy_points_sha256"] = nullptr;
  if (!std::filesystem::exists(path)) return canonical;
  std::ifstream in(path, std::ios::binary);
  if (!in || !std::filesystem::is_regular_file(path)) {
    throw InputError("report.accuracy_points = " + path.string() + ": cannot be read");
  }
  std::stringstream bytes;
  bytes << in.rdbuf();
  canonical["accuracy_points_sha256"] = db::sha256_hex(bytes.str());
  return canonical;
}

StageReport run_report(const StageRequest& request, StageContext& context,
                       const db::Catalog& results) {
  Resolver resolver = make_resolver(context.catalogs);
  const Resolution& resolution = resolver.resolve(request);
  StageReport report;
  report.key_hash = resolution.key_hash;
  if (resolution.state == ResolutionState::kWaiting) {
    throw InputError(request.title() + ": cannot run yet: " + resolution.reason);
  }
  const std::string output = request.config.value("output", "report");
  const std::filesystem::path page = std::filesystem::path(output) / "index.html";
  std::set<std::int64_t> ids;
  collect(request, resolver, ids);
  report::ReportFilter filter;
  filter.title = "chuteflow: " + request.config.value("workflow", request.label);
  for (std::int64_t id : ids) filter.executions.push_back(db::ExecutionId{id});
  // The accuracy study is no stage: its points are read from the file whose hash is in the key
  // (canonical_report_config), relative to the folder the runner was started in.
  filter.accuracy_points = accuracy_points_path(request.config);
  const auto draw = [&] {
    return report::write_report(report::load_report_data(results, filter), output,
                                report::ReportOptions{});
  };

  if (resolution.state == ResolutionState::kUpToDate) {
    report.execution = resolution.existing->execution.id;
    report.up_to_date = true;
    if (std::filesystem::exists(page)) {
      context.log << request.title() << ": up to date (" << page.string() << ")\n";
      return report;
    }
    // The catalog holds this report; its folder was removed or is another: draw it again.
    const report::ReportSummary summary = draw();
    context.log << request.title() << ": up to date; " << page.string() << " was missing, redrawn ("
                << summary.counts() << ")\n";
    return report;
  }

  db::Catalog& catalog = context.catalogs.primary();
  report.execution = catalog.begin_execution(resolution.key);
  try {
    const report::ReportSummary summary = draw();
    std::ifstream in(summary.html, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    db::StageOutputs outputs;
    outputs.artifacts.push_back(
        {"report_index", store_text_artifact(catalog, "report", bytes.str())});
    catalog.commit_stage(report.execution, outputs);
    context.log << request.title() << ": wrote " << summary.html.string() << " ("
                << summary.counts() << ")\n";
  } catch (const std::exception& error) {
    catalog.mark_failed(report.execution, db::Status::kFailed, error.what());
    throw;
  }
  return report;
}

}  // namespace chuteflow::pipeline
