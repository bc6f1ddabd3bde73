// The report: the paper's figures drawn from a ReportData by gnuplot, as PNG files in
// <out>/figures/, and one self-contained HTML page <out>/index.html (CSS inline) that shows them
// beside the fitted-parameter tables (with the paper's values), the bulk table and the run table.
#pragma once

#include "pipeline/report/report_data.h"
#include "pipeline/report/report_options.h"

#include <filesystem>
#include <string>
#include <vector>

namespace chuteflow::pipeline::report {

inline constexpr const char* kFigureFolder = "figures";

/// Part of the report stage's key: raise it when a change to the figures or the page should
/// redraw reports that are otherwise up to date (2: Fig. 15 over the stored steady windows,
/// predicted profile lines, notes on the figures; 3: catalog-stamped wall times in the run table,
/// "not identifiable" in the fit tables and the header's counts).
inline constexpr int kReportFormat = 3;

/// One PNG the report wrote.
struct FigureRecord {
  std::string section_id;
  std::string id;
  std::string file;  // relative to the output folder, e.g. "figures/fig03a_kinetic_energy_low.png";
                     // empty when !has_data: no PNG is drawn
  std::string title;
  bool has_data = false;
  std::string no_data_reason;  // what the page says instead, when !has_data
};

struct ReportSummary {
  std::filesystem::path html;
  std::vector<FigureRecord> figures;

  /// "12 figures, 63 panels without data": for the stage's log line.
  std::string counts() const;
};

/// Draws every figure with data and writes the page: the user's flows first, then the figures,
/// a figure or a section with nothing to show folded into one line saying why. Throws ReportConfigError on invalid
/// options, GnuplotError if gnuplot is missing or fails, ReportIoError if a file cannot be written.
ReportSummary write_report(const ReportData& data, const std::filesystem::path& out_dir,
                           const ReportOptions& options);

}  // namespace chuteflow::pipeline::report
