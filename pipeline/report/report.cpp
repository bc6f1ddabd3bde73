#include "pipeline/report/report.h"

#include "pipeline/report/errors.h"
#include "pipeline/report/figures.h"
#include "pipeline/report/html_page.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>
#include <stdexcept>
#include <utility>

namespace chuteflow::pipeline::report {
namespace {

// A folder for gnuplot's scripts and data, removed when the report is done unless kept.
class WorkFolder {
 public:
  WorkFolder(const std::filesystem::path& out_dir, bool keep) : keep_(keep) {
    if (keep_) {
      path_ = out_dir / kFigureFolder / "gnuplot";
      std::filesystem::create_directories(path_);
      return;
    }
    std::string pattern = (std::filesystem::temp_directory_path() / "chuteflow-report-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw ReportIoError("cannot create a temporary folder");
    path_ = pattern;
  }
  ~WorkFolder() {
    if (!keep_) {
      std::error_code ignored;
      std::filesystem::remove_all(path_, ignored);
    }
  }
  WorkFolder(const WorkFolder&) = delete;
  WorkFolder& operator=(const WorkFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  bool keep_;
  std::filesystem::path path_;
};

}  // namespace

std::vector<FigureSection> build_figures(const ReportData& data, const ReportOptions& options) {
  std::vector<FigureSection> sections;
  const auto append = [&](std::vector<FigureSection> more) {
    for (auto& s : more) sections.push_back(std::move(s));
  };
  sections.push_back(energy_figures(data, options));
  sections.push_back(rheology_figures(data, options, false));
  append(profile_figures(data, options));
  sections.push_back(bulk_figures(data, options));
  sections.push_back(prediction_figures(data, options));
  append(oscillation_figures(data, options));
  sections.push_back(rheology_figures(data, options, true));
  sections.push_back(accuracy_figures(data, options));

  std::set<std::string> ids;
  for (const auto& s : sections) {
    for (const auto& p : s.panels) {
      if (!ids.insert(p.id).second) throw std::logic_error("two report panels share the id " + p.id);
    }
  }
  return sections;
}

std::string ReportSummary::counts() const {
  const auto drawn = std::count_if(figures.begin(), figures.end(),
                                   [](const FigureRecord& f) { return f.has_data; });
  return std::to_string(drawn) + " figures, " +
         std::to_string(figures.size() - static_cast<std::size_t>(drawn)) +
         " panels without data";
}

ReportSummary write_report(const ReportData& data, const std::filesystem::path& out_dir,
                           const ReportOptions& options) {
  options.validate();
  const auto figure_dir = out_dir / kFigureFolder;
  std::filesystem::create_directories(figure_dir);
  const WorkFolder work(out_dir, options.keep_gnuplot_sources);

  const auto sections = build_figures(data, options);
  ReportSummary summary;
  std::vector<PlotJob> jobs;
  for (const auto& section : sections) {
    for (const auto& panel : section.panels) {
      // A panel without data is one line of the page (what would fill it), not a picture.
      const bool has_data = panel.plot.has_data();
      if (has_data) jobs.push_back({panel.plot, figure_dir / (panel.id + ".png")});
      summary.figures.push_back(
          {section.id, panel.id,
           has_data ? std::string(kFigureFolder) + "/" + panel.id + ".png" : std::string(),
           panel.plot.title, has_data, has_data ? "" : panel.plot.no_data_reason});
    }
  }
  render_plots(jobs, work.path(), options.gnuplot_executable, options.plot_style);
  summary.html = out_dir / "index.html";
  std::ofstream html(summary.html, std::ios::binary);
  html << html_page(data, sections, kFigureFolder, options.plot_style);
  if (!html) throw ReportIoError(summary.html.string() + ": cannot write");
  return summary;
}

}  // namespace chuteflow::pipeline::report
