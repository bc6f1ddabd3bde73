// The accuracy study's points (bench/accuracy/combine.py writes accuracy_points.json):
//   [{"quantity": "I", "configuration": "dt-...", "cost_s": 12.3, "relative_error": 0.01,
//     "z": 0.8}, ...]
// cost_s is the CPU seconds of the variant's flow to its steady result, z its deviation from the
// reference in combined standard errors; a null or absent number reads as NaN.
#pragma once

#include "pipeline/report/report_data.h"

#include <filesystem>
#include <vector>

namespace chuteflow::pipeline::report {

/// Throws ReportIoError naming the file when it cannot be read or is not such a list.
std::vector<AccuracyPoint> read_accuracy_points(const std::filesystem::path& path);

}  // namespace chuteflow::pipeline::report
