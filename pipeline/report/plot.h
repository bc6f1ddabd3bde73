// A figure panel as data: axes, series and their styles. render_plot turns it into a gnuplot
// script plus one data file and runs gnuplot; a panel without a finite point is drawn as a
// placeholder that says "no data: <why>", never left blank.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace chuteflow::pipeline::report {

enum class SeriesStyle {
  kPoints,       // columns x, y
  kErrorBars,    // columns x, y, y_error: symbols with vertical error bars
  kLines,        // columns x, y
  kDashedLines,  // columns x, y
  kLinesPoints,  // columns x, y
  kBand,         // columns x, lower, upper: a translucent filled band
};

struct Series {
  std::string title;  // legend entry (gnuplot enhanced text); empty: no legend entry
  SeriesStyle style = SeriesStyle::kPoints;
  int colour = 0;      // index into the report's palette
  int point_type = 7;  // gnuplot point type (7 filled circle, 5 filled square, ...)
  std::vector<std::vector<double>> columns;
  /// Empty, or one text per row, written in small type beside its point (e.g. the setting of an
  /// accuracy-study configuration).
  std::vector<std::string> labels = {};

  bool has_finite_point() const;
};

struct Axis {
  std::string label;  // with its unit, gnuplot enhanced text
  bool log_scale = false;
  std::optional<double> min;
  std::optional<double> max;
  /// An autoscaled range padded by 4 % at both ends, so that points at the ends of the data
  /// stand off the frame (for scattered symbols; curves that start at 0 want none).
  bool margin = false;
};

struct Plot {
  std::string title;
  Axis x;
  Axis y;
  std::vector<Series> series;
  std::string no_data_reason;  // shown when no series has a finite point
  /// Lines written under the plot (or under the no-data reason), e.g. runs left out and why.
  std::vector<std::string> notes;

  bool has_data() const;
};

struct PlotStyle {
  // Declared so that PlotStyle is no aggregate: GCC 12 otherwise warns, falsely, that the font of
  // a temporary ReportOptions{} "may be used uninitialized" (-Wmaybe-uninitialized at -O2).
  PlotStyle() = default;

  int width_px = 760;
  int height_px = 520;
  std::string font = "DejaVu Sans,11";
};

/// The gnuplot data file for a plot: one index block (separated by two blank lines) per series,
/// missing values written as NaN.
std::string gnuplot_data(const Plot& plot);

/// The gnuplot script that draws `plot` from `data_file` into the PNG `output`.
std::string gnuplot_script(const Plot& plot, const std::filesystem::path& data_file,
                           const std::filesystem::path& output, const PlotStyle& style);

struct PlotJob {
  Plot plot;
  std::filesystem::path output;  // the PNG; its stem names the data file
};

/// Writes `<work_dir>/<stem>.dat` per plot and one script `<work_dir>/figures.gp`, then runs
/// gnuplot once to draw every output. Output stems must be unique.
void render_plots(const std::vector<PlotJob>& jobs, const std::filesystem::path& work_dir,
                  const std::string& gnuplot_executable, const PlotStyle& style);

/// Single-quoted gnuplot string literal (a quote inside is doubled).
std::string gnuplot_quote(const std::string& text);

}  // namespace chuteflow::pipeline::report
