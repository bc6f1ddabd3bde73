#include "pipeline/report/plot.h"

#include "pipeline/report/errors.h"
#include "pipeline/report/gnuplot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

namespace chuteflow::pipeline::report {
namespace {

// Black and red first, as the paper marks its 40d and 20d runs; then a colour-blind-safe cycle.
constexpr std::array<const char*, 11> kPalette = {"#000000", "#d62728", "#1f77b4", "#2ca02c",
                                                  "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
                                                  "#17becf", "#bcbd22", "#7f7f7f"};

std::string colour_of(int index) {
  const auto n = static_cast<int>(kPalette.size());
  return kPalette[static_cast<std::size_t>(((index % n) + n) % n)];
}

constexpr double kMissingValue = std::numeric_limits<double>::quiet_NaN();

std::size_t row_count(const Series& s) {
  std::size_t rows = s.columns.empty() ? 0 : s.columns.front().size();
  for (const auto& c : s.columns) rows = std::min(rows, c.size());
  return rows;
}

std::size_t required_columns(SeriesStyle style) {
  return style == SeriesStyle::kErrorBars || style == SeriesStyle::kBand ? 3 : 2;
}

std::string range_of(const Axis& axis) {
  std::ostringstream out;
  out << std::setprecision(10) << '[';
  if (axis.min)
    out << *axis.min;
  else
    out << '*';
  out << ':';
  if (axis.max)
    out << *axis.max;
  else
    out << '*';
  out << ']';
  return out.str();
}

/// An autoscaled linear x axis whose data span under 2 % of their magnitude (one run, or a few
/// at the same x) would get a dozen ticks with long labels running into each other: it gets
/// +-5 % around its data instead (+-0.5 around 0).
Axis widened_if_flat(Axis axis, const std::vector<Series>& series) {
  if (axis.log_scale || axis.min || axis.max) return axis;
  double low = std::numeric_limits<double>::infinity();
  double high = -low;
  for (const Series& s : series) {
    for (std::size_t row = 0; row < row_count(s); ++row) {
      // a row with a missing value is not drawn (written as NaN whole)
      const bool drawn = std::all_of(s.columns.begin(), s.columns.end(),
                                     [&](const auto& column) { return std::isfinite(column[row]); });
      if (!drawn) continue;
      low = std::min(low, s.columns.front()[row]);
      high = std::max(high, s.columns.front()[row]);
    }
  }
  if (!(low <= high)) return axis;
  const double magnitude = std::max(std::abs(low), std::abs(high));
  if (high - low >= 0.02 * magnitude && high > low) return axis;
  const double centre = 0.5 * (low + high);
  const double half_width = magnitude > 0.0 ? 0.05 * magnitude : 0.5;
  axis.min = centre - half_width;
  axis.max = centre + half_width;
  return axis;
}

std::string plot_clause(const Series& s, const std::string& source, std::size_t index) {
  std::ostringstream out;
  out << source << " index " << index << ' ';
  const std::string colour = " lc rgb " + gnuplot_quote(colour_of(s.colour));
  switch (s.style) {
    case SeriesStyle::kPoints:
      out << "using 1:2 with points pt " << s.point_type << " ps 1.1" << colour;
      break;
    case SeriesStyle::kErrorBars:
      out << "using 1:2:3 with yerrorbars pt " << s.point_type << " ps 1.1" << colour;
      break;
    case SeriesStyle::kLines:
      out << "using 1:2 with lines lw 2" << colour;
      break;
    case SeriesStyle::kDashedLines:
      out << "using 1:2 with lines lw 2 dt 2" << colour;
      break;
    case SeriesStyle::kLinesPoints:
      out << "using 1:2 with linespoints lw 1.5 pt " << s.point_type << " ps 1.1" << colour;
      break;
    case SeriesStyle::kBand:
      out << "using 1:2:3 with filledcurves fs transparent solid 0.22 noborder" << colour;
      break;
  }
  out << (s.title.empty() ? " notitle" : " title " + gnuplot_quote(s.title));
  if (!s.labels.empty()) {
    // The label is the data file's last column, a quoted string.
    out << ", \\\n  '' index " << index << " using 1:2:" << s.columns.size() + 1
        << " with labels left offset char 0.6,0.4 font ',8' noenhanced textcolor rgb '#555555'"
           " notitle";
  }
  return out.str();
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw ReportIoError(path.string() + ": cannot write");
}

std::string preamble(const Plot& plot, const std::filesystem::path& output,
                     const PlotStyle& style) {
  std::ostringstream out;
  out << "set encoding utf8\n"
      << "set terminal pngcairo size " << style.width_px << ',' << style.height_px
      << " enhanced font " << gnuplot_quote(style.font) << " background rgb '#ffffff'\n"
      << "set output " << gnuplot_quote(output.string()) << '\n'
      << "set title " << gnuplot_quote(plot.title) << '\n';
  return out.str();
}

}  // namespace

bool Series::has_finite_point() const {
  if (columns.size() < required_columns(style)) return false;
  for (std::size_t r = 0; r < row_count(*this); ++r) {
    if (std::isfinite(columns[0][r]) && std::isfinite(columns[1][r])) return true;
  }
  return false;
}

bool Plot::has_data() const {
  return std::any_of(series.begin(), series.end(),
                     [](const Series& s) { return s.has_finite_point(); });
}

std::string gnuplot_quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'')
      quoted += "''";
    else if (c == '\n')
      quoted += ' ';
    else
      quoted += c;
  }
  return quoted + "'";
}

std::string gnuplot_data(const Plot& plot) {
  std::ostringstream out;
  out << std::setprecision(10);
  for (const auto& s : plot.series) {
    if (!s.has_finite_point()) continue;
    for (std::size_t r = 0; r < row_count(s); ++r) {
      // A row without its value is written as NaN whole: gnuplot's autoscale would still take
      // its x (a profile's empty bins above the surface would stretch the y axis to the top of
      // the measured box).
      const bool missing = !std::isfinite(s.columns[0][r]) || !std::isfinite(s.columns[1][r]);
      for (std::size_t c = 0; c < s.columns.size(); ++c) {
        const double v = missing ? kMissingValue : s.columns[c][r];
        out << (c ? " " : "");
        if (std::isfinite(v))
          out << v;
        else
          out << "NaN";
      }
      if (!s.labels.empty()) {
        std::string label = r < s.labels.size() ? s.labels[r] : "";
        std::erase(label, '"');  // the column is a double-quoted string
        out << " \"" << label << '"';
      }
      out << '\n';
    }
    out << "\n\n";
  }
  return out.str();
}

std::string gnuplot_script(const Plot& plot, const std::filesystem::path& data_file,
                           const std::filesystem::path& output, const PlotStyle& style) {
  std::ostringstream out;
  out << preamble(plot, output, style);
  if (!plot.has_data()) {
    const std::string reason =
        plot.no_data_reason.empty() ? "nothing to plot" : plot.no_data_reason;
    out << "unset key\nunset tics\nunset border\nunset xlabel\nunset ylabel\n"
        << "set object 1 rectangle from graph 0.02,0.04 to graph 0.98,0.96 fillcolor rgb '#f4f4f4' "
           "fillstyle solid 1.0 border lc rgb '#999999' lw 1\n"
        << "set label 1 " << gnuplot_quote("no data: " + reason)
        << " at graph 0.5,0.5 center noenhanced font ',14' textcolor rgb '#444444' front\n";
    for (std::size_t k = 0; k < plot.notes.size(); ++k) {
      out << "set label " << k + 2 << ' ' << gnuplot_quote(plot.notes[k]) << " at graph 0.5,"
          << 0.42 - 0.06 * static_cast<double>(k)
          << " center noenhanced textcolor rgb '#444444' front\n";
    }
    out << "plot [0:1][0:1] 2 notitle\n";
    return out.str();
  }
  if (!plot.notes.empty()) {
    // Room under the x label for one line per note, in a dark red that reads as a caveat.
    out << "set bmargin " << 4 + plot.notes.size() << '\n';
    for (std::size_t k = 0; k < plot.notes.size(); ++k) {
      out << "set label " << k + 1 << ' ' << gnuplot_quote(plot.notes[k]) << " at screen 0.01,"
          << 0.015 + 0.038 * static_cast<double>(plot.notes.size() - 1 - k)
          << " left noenhanced textcolor rgb '#8b0000'\n";
    }
  }
  out << "set xlabel " << gnuplot_quote(plot.x.label) << '\n'
      << "set ylabel " << gnuplot_quote(plot.y.label) << '\n'
      << "set grid lc rgb '#e0e0e0'\n"
      << "set key outside right top vertical Left reverse box lc rgb '#bbbbbb' spacing 1.15\n"
      << "set bars small\n";
  // gnuplot's offsets pad autoscaled ranges only: left, right, top, bottom.
  const auto pad = [](bool on) { return on ? "graph 0.04" : "0"; };
  out << "set offsets " << pad(plot.x.margin) << ", " << pad(plot.x.margin) << ", "
      << pad(plot.y.margin) << ", " << pad(plot.y.margin) << '\n';
  if (plot.x.log_scale) out << "set logscale x\nset format x '10^{%L}'\n";
  if (plot.y.log_scale) out << "set logscale y\nset format y '10^{%L}'\n";
  out << "set xrange " << range_of(widened_if_flat(plot.x, plot.series)) << "\nset yrange "
      << range_of(plot.y) << '\n';

  // Data-file indices count only the series written (those with a finite point); bands are drawn
  // first so that symbols and lines lie on top of them.
  std::vector<std::pair<std::size_t, const Series*>> drawn;
  std::size_t index = 0;
  for (const auto& s : plot.series) {
    if (s.has_finite_point()) drawn.emplace_back(index++, &s);
  }
  std::stable_partition(drawn.begin(), drawn.end(),
                        [](const auto& d) { return d.second->style == SeriesStyle::kBand; });
  out << "plot ";
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    // gnuplot's '' repeats the previous file name.
    const std::string source = k == 0 ? gnuplot_quote(data_file.string()) : "''";
    out << (k ? ", \\\n  " : "") << plot_clause(*drawn[k].second, source, drawn[k].first);
  }
  out << '\n';
  return out.str();
}

void render_plots(const std::vector<PlotJob>& jobs, const std::filesystem::path& work_dir,
                  const std::string& gnuplot_executable, const PlotStyle& style) {
  if (jobs.empty()) return;
  std::filesystem::create_directories(work_dir);
  // One gnuplot process for all panels: its start-up (fonts, cairo) costs far more than a panel.
  std::ostringstream script;
  for (const auto& job : jobs) {
    const auto data_file = work_dir / (job.output.stem().string() + ".dat");
    write_text(data_file, gnuplot_data(job.plot));
    script << "reset session\n" << gnuplot_script(job.plot, data_file, job.output, style);
  }
  script << "unset output\n";
  const auto script_file = work_dir / "figures.gp";
  write_text(script_file, script.str());
  run_gnuplot(gnuplot_executable, script_file, work_dir / "gnuplot.log");
}

}  // namespace chuteflow::pipeline::report
