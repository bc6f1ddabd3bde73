// Fills a ReportData from the catalog: runs from the executions, time series from the flows,
// bulk rows, rheology points, profiles and spectra from the samples, the latest fit with its
// laws sampled on a grid of I and their confidence bands, and the predictions.
//
// What each record is read from (see docs/report.md for the names):
//   runs         every execution: stage, status, wall time, particle-steps/s
//   contacts     every flow's scalars max_overlap, overlap_above_5_percent,
//                overlap_above_10_percent, max_impact_speed, contact_steps
//   series       the flow's time series "flow": t, ke, y_com (and h_bulk if it has one), for
//                every sample that judged its flow (done, accelerating, arrested); h_bulk from
//                the sample's series "sample"; the steady window from its "sample_result"
//   bulk         the sample's bulk row and its scalars h_bulk, slip_velocity,
//                steady_kinetic_energy, t95
//   rheology     one point per sampled run: its bulk I, mu, phi, N1/P, N2/P
//   profiles     the sample's profile "steady"; predicted profiles from predictions compared to it
//   spectra      the sample's spectra y_com, h_bulk, ke
//   fits         the latest fit whose laws chuteflow::fit knows
//   predictions  every predict execution's rows
//   accuracy     read from filter.accuracy_points, when that file exists (the study is no stage)
#pragma once

#include "pipeline/report/report_data.h"

#include "db/catalog.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace chuteflow::pipeline::report {

struct ReportFilter {
  std::string title = "chuteflow report";
  /// Only these executions (e.g. those of one workflow's plan); empty: the whole catalog.
  std::vector<db::ExecutionId> executions;
  /// The accuracy study's accuracy_points.json (accuracy_points.h); empty or absent: none.
  std::filesystem::path accuracy_points;
};

/// A flow's contact figures from its scalars; none when it stored none (a catalog older than
/// these scalars). The label is left to the caller.
std::optional<ContactFigures> contact_figures(const std::vector<db::NamedValue>& scalars);

/// The warning an execution's message carries, empty when none: the message of a run that has a
/// result (a prediction outside its laws' calibrated range, unidentifiable laws, a flow that came
/// to rest, a momentum balance off, the cause of an unstable run), but not a note (a prediction
/// answered inside the range says so) nor a failure's error.
std::string warning_of(const db::Execution& e);

ReportData load_report_data(const db::Catalog& catalog, const ReportFilter& filter = {});

}  // namespace chuteflow::pipeline::report
