#include "pipeline/stages/stage_runner.h"

#include "pipeline/errors.h"
#include "pipeline/stage_registry.h"
#include "pipeline/stages/stage_configs.h"

#include "dem/errors.h"

#include <cmath>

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

bool feeds_fit(const FoundExecution& sampled) {
  if (sampled.execution.status != db::Status::kDone) return false;
  const std::optional<db::BulkResult> bulk = sampled.catalog->bulk(sampled.execution.id);
  return bulk && (bulk->verdict.empty() || bulk->verdict == kSteadyVerdict);
}

SettledBed settled_bed(const FoundExecution& settled) {
  SettledBed bed{std::nan(""), std::nan("")};
  for (const db::NamedValue& value : settled.catalog->scalars(settled.execution.id)) {
    const double measured = value.measured.value;
    if (value.name == "layer_height" && measured > 0.0) bed.height = measured;
    if (value.name == "bulk_solids_fraction" && measured > 0.0 && measured < 1.0) bed.phi = measured;
  }
  return bed;
}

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
  const StageDeclaration& stage = declaration_of(request.stage);
  if (stage.run == nullptr) {
    throw InputError(request.title() + ": is run by `" + std::string(stage.command) +
                     "`, not by a stage executable");
  }
  // Checked before anything is recorded: e.g. a fit without data is bad input, not a failed run.
  if (stage.check_inputs != nullptr) stage.check_inputs(request, resolution);
  db::Catalog& catalog = context.catalogs.primary();
  db::BeginOptions begin;
  begin.threads = context.threads;
  if (stage.records_scene) begin.scene_hash = catalog.put_scene(resolution.key.config);
  report.execution = catalog.begin_execution(resolution.key, begin);
  context.log << request.title() << ": running as execution " << report.execution.value << " (key "
              << short_hash(resolution.key_hash) << ")\n";
  try {
    const db::StageOutputs outputs =
        stage.run({request, resolution, report.execution, context, resolver});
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
