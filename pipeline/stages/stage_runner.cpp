#include "pipeline/stages/stage_runner.h"

#include "pipeline/errors.h"
#include "pipeline/stages/stage_configs.h"

#include "dem/errors.h"

#include <algorithm>

namespace chuteflow::pipeline {

std::vector<std::byte> read_input_artifact(const FoundExecution& input, const std::string& role) {
  for (const db::OutputArtifact& artifact : input.catalog->artifacts(input.execution.id)) {
    if (artifact.role == role) return input.catalog->read_artifact(artifact.artifact.hash);
  }
  throw InputError("execution " + std::to_string(input.execution.id.value) + " (" +
                   input.execution.key.stage + ") has no output artifact \"" + role + "\"");
}

db::ArtifactRef store_text_artifact(db::Catalog& catalog, std::string_view kind,
                                    std::string_view text) {
  return catalog.store_artifact(kind, std::as_bytes(std::span(text.data(), text.size())));
}

namespace {

db::StageOutputs run_body(const StageWork& work) {
  switch (work.request.stage) {
    case StageKind::settle:
      return settle_stage(work);
    case StageKind::flow:
      return flow_stage(work);
    case StageKind::sample:
      return sample_stage(work);
    case StageKind::fit:
      return fit_stage(work);
    case StageKind::predict:
      return predict_stage(work);
    case StageKind::report:
      break;
  }
  throw InputError("the report is made by `chuteflow report`, not by a stage executable");
}

}  // namespace

StageReport run_stage(const StageRequest& request, StageContext& context) {
  Resolver resolver = make_resolver(context.catalogs);
  const Resolution& resolution = resolver.resolve(request);
  StageReport report;
  report.key_hash = resolution.key_hash;
  switch (resolution.state) {
    case ResolutionState::kUpToDate:
    case ResolutionState::kRecorded:
      report.execution = resolution.existing->execution.id;
      report.status = resolution.existing->execution.status;
      report.message = resolution.existing->execution.message;
      report.up_to_date = true;
      context.log << request.title() << ": up to date, " << resolution.reason << "\n";
      return report;
    case ResolutionState::kWaiting:
      throw InputError(request.title() + ": cannot run yet: " + resolution.reason);
    case ResolutionState::kBlocked:
      throw BlockedError(request.title() + ": blocked: " + resolution.reason);
    case ResolutionState::kToRun:
      break;
  }
  if (request.stage == StageKind::fit) {
    // Checked before anything is recorded: a fit without data is bad input, not a failed run.
    const bool any_bulk = std::any_of(
        resolution.inputs.begin(), resolution.inputs.end(), [](const InputExecution& input) {
          return input.found.catalog->bulk(input.found.execution.id).has_value();
        });
    if (!any_bulk) {
      throw InputError(request.title() + ": no steady sampled run matches where \"" +
                       request.config.value("where", "") + "\" (" +
                       std::to_string(resolution.inputs.size()) + " runs selected)");
    }
  }
  db::Catalog& catalog = context.catalogs.primary();
  db::BeginOptions begin;
  begin.threads = context.threads;
  if (request.stage == StageKind::settle)
    begin.scene_hash = catalog.put_scene(resolution.key.config);
  report.execution = catalog.begin_execution(resolution.key, begin);
  context.log << request.title() << ": running as execution " << report.execution.value << " (key "
              << short_hash(resolution.key_hash) << ")\n";
  try {
    const db::StageOutputs outputs =
        run_body({request, resolution, report.execution, context, resolver});
    catalog.commit_stage(report.execution, outputs);
    report.status = outputs.status;
    report.message = outputs.message;
  } catch (const dem::UnstableError& error) {
    catalog.mark_failed(report.execution, db::Status::kUnstable, error.what());
    report.status = db::Status::kUnstable;
    report.message = error.what();
  } catch (const std::exception& error) {
    catalog.mark_failed(report.execution, db::Status::kFailed, error.what());
    throw;
  }
  context.log << request.title() << ": " << db::to_string(report.status)
              << (report.message.empty() ? "" : ": " + report.message) << " (execution "
              << report.execution.value << ")\n";
  return report;
}

}  // namespace chuteflow::pipeline
