// The report stage: the HTML report of a workflow's results (pipeline/report), recorded as an
// execution (artifact "report_index", the page) so that an unchanged workflow's report is up to
// date like any other stage. Its inputs are every result of the workflow.
#pragma once

#include "pipeline/stages/stage_runner.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace chuteflow::pipeline {

/// Where the report looks for the accuracy study's points unless request.config.accuracy_points
/// says otherwise (bench/accuracy/combine.py writes it).
inline constexpr const char* kDefaultAccuracyPoints = "bench/accuracy/results/accuracy_points.json";

/// The accuracy points file a report request draws: config.accuracy_points, else
/// kDefaultAccuracyPoints, relative to the working directory. Throws InputError naming the field
/// when accuracy_points is not a non-empty string.
std::filesystem::path accuracy_points_path(const nlohmann::json& config);

/// The report's identity: its config plus "accuracy_points_sha256", the SHA-256 of the accuracy
/// points file's bytes (null when there is no such file). The study is no stage, so without it a
/// new study would leave the report up to date. Throws InputError when the file exists but cannot
/// be read.
nlohmann::json canonical_report_config(const nlohmann::json& config);

/// Writes the report to request.config.output (relative to the working directory) from the
/// results in `results` (the main catalog; on a cluster the execution itself goes to a shard).
StageReport run_report(const StageRequest& request, StageContext& context,
                       const db::Catalog& results);

}  // namespace chuteflow::pipeline
