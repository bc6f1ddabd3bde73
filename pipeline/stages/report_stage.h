// The report stage: the HTML report of a workflow's results (pipeline/report), recorded as an
// execution (artifact "report_index", the page) so that an unchanged workflow's report is up to
// date like any other stage. Its inputs are every result of the workflow.
#pragma once

#include "pipeline/stages/stage_runner.h"

namespace chuteflow::pipeline {

/// Where the report looks for the accuracy study's points unless request.config.accuracy_points
/// says otherwise (bench/accuracy/combine.py writes it).
inline constexpr const char* kDefaultAccuracyPoints = "bench/accuracy/results/accuracy_points.json";

/// Writes the report to request.config.output (relative to the working directory) from the
/// results in `results` (the main catalog; on a cluster the execution itself goes to a shard).
StageReport run_report(const StageRequest& request, StageContext& context,
                       const db::Catalog& results);

}  // namespace chuteflow::pipeline
