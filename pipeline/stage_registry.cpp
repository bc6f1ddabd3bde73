#include "pipeline/stage_registry.h"

#include "pipeline/stages/stage_configs.h"
#include "pipeline/stages/stages.h"

#include <array>
#include <stdexcept>

namespace chuteflow::pipeline {
namespace {

// The one table of stages, in pipeline order. A row's designated fields are its whole
// declaration; fields left out keep StageDeclaration's defaults.
const std::array<StageDeclaration, 6> kStages = {{
    {
        .kind = StageKind::settle,
        .name = "settle",
        .command = "settle",
        .description =
            "settle: insert a scene's particles above the bumpy base and let them come to rest.\n"
            "Reads: --config scene.json (dem/scene.h). Writes to the catalog: an execution, the\n"
            "settled state (artifact settled_state), scalars layer_height, "
            "bulk_solids_fraction.",
        .runs_simulation = true,
        .records_scene = true,
        .creates_catalog = true,
        .parse_config = parse_settle_config,
        .example = "settle --config scene.json --catalog chuteflow.db",
        .add_options = settle_options,
        .complete_request = settle_request,
        .run = settle_stage,
    },
    {
        .kind = StageKind::flow,
        .name = "flow",
        .input_role = "settled",
        .upstream = StageKind::settle,
        .command = "flow",
        .description =
            "flow: tilt a settled bed to theta and run it, checkpointing as it goes (a killed\n"
            "run resumes from its last checkpoint). Reads: the settle execution\n"
            "(--settled ID|KEY) and --config flow.json and/or --theta/--duration. Writes: the\n"
            "time series 'flow', the profile frames, the final state, checkpoints. Exits 3\n"
            "(blocked) when the settle ended unstable.",
        .runs_simulation = true,
        .parse_config = parse_typed_config<FlowStageConfig>,
        .example = "flow --settled 1 --theta 26 --duration 500 --catalog chuteflow.db",
        .add_options = flow_options,
        .complete_request = flow_request,
        .run = flow_stage,
    },
    {
        .kind = StageKind::sample,
        .name = "sample",
        .input_role = "flow",
        .upstream = StageKind::flow,
        .command = "sample",
        .description =
            "sample: steady state, time-averaged profiles, bulk averages with error bars and\n"
            "spectra of one flow. Reads: the flow execution (--flow ID|KEY), optional --config\n"
            "sample.json. Writes: a bulk row with the verdict (steady, accelerating, arrested,\n"
            "unstable; rheology only when steady), onset_time, t95, and for a steady flow the\n"
            "profiles, the momentum-balance errors, the h_bulk series and the spectra.",
        // An unstable flow's angle is listed in the bulk view as unstable.
        .input_policy = InputPolicy::kDoneOrUnstable,
        .parse_config = parse_sample_config,
        .example = "sample --flow 2 --catalog chuteflow.db",
        .add_options = sample_options,
        .complete_request = sample_request,
        .run = sample_stage,
    },
    {
        .kind = StageKind::fit,
        .name = "fit",
        .input_role = "runs",
        .upstream = StageKind::sample,
        .command = "fit",
        .description =
            "fit: joint fit of mu(I), phi(I), N1/P, N2/P over the sampled runs matching\n"
            "--where (an SQL expression over the catalog's bulk view; steady rows only), by\n"
            "--method points (bulk averages) or profiles (the global fit of the profiles).\n"
            "Reads only the catalog; runs no simulation. Writes: the fit (laws, parameters,\n"
            "full covariance) and its leave-one-out judgement of both methods.",
        .selects_runs = true,
        .input_policy = InputPolicy::kGathered,
        .merge_policy = MergePolicy::kAfterMerge,
        .parse_config = parse_typed_config<FitStageConfig>,
        .check_inputs = check_fit_inputs,
        .example = "fit --where \"theta_deg <= 38\" --model mk --catalog chuteflow.db",
        .add_options = fit_options,
        .complete_request = fit_request,
        .run = fit_stage,
    },
    {
        .kind = StageKind::predict,
        .name = "predict",
        .input_role = "laws",
        .upstream = StageKind::fit,
        .command = "predict",
        .description =
            "predict: the steady bulk flow (I, phi, H, mu) at --theta from the laws of a fit\n"
            "(--laws NAME/MODEL as a workflow names it, or FIT-EXECUTION-ID) or the paper's\n"
            "(--laws patro2024). Reads only the catalog.\n"
            "Writes: the prediction; --json also prints it.",
        .creates_catalog = true,
        .merge_policy = MergePolicy::kAfterMerge,
        .printed_artifact = "prediction",
        .parse_config = parse_typed_config<PredictStageConfig>,
        .example = "predict --laws patro2024 --theta 30 --json --catalog chuteflow.db",
        .add_options = predict_options,
        .complete_request = predict_request,
        .run = predict_stage,
    },
    {
        // Its inputs are every result of the workflow, by their stages' names.
        .kind = StageKind::report,
        .name = "report",
        .command = "chuteflow report",
        .description = "report: the HTML report of a workflow's results (chuteflow report).",
        .runs_after_failed_inputs = true,
        .input_policy = InputPolicy::kGathered,
        .merge_policy = MergePolicy::kAfterMerge,
        .parse_config = parse_report_config,
    },
}};

}  // namespace

std::span<const StageDeclaration> stage_registry() { return kStages; }

const StageDeclaration& declaration_of(StageKind stage) {
  for (const StageDeclaration& declaration : kStages) {
    if (declaration.kind == stage) return declaration;
  }
  throw std::logic_error("stage registry: a StageKind without a row");
}

const StageDeclaration* find_stage(std::string_view name) {
  for (const StageDeclaration& declaration : kStages) {
    if (declaration.name == name) return &declaration;
  }
  return nullptr;
}

std::string_view stage_name(StageKind stage) { return declaration_of(stage).name; }

std::optional<StageKind> parse_stage(std::string_view name) {
  const StageDeclaration* declaration = find_stage(name);
  if (declaration == nullptr) return std::nullopt;
  return declaration->kind;
}

ParsedConfig parse_stage_config(StageKind stage, const nlohmann::json& config) {
  return declaration_of(stage).parse_config(config);
}

nlohmann::json canonical_stage_config(StageKind stage, const nlohmann::json& config) {
  return parse_stage_config(stage, config).canonical;
}

}  // namespace chuteflow::pipeline
