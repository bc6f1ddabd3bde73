// Figs. 4, 19 (the rheology: μ, φ, N1/P, N2/P against I with the fitted laws), Fig. 14 (I
// predicted with and without normal stress differences) and the speed-accuracy chart.
#include "pipeline/report/figure_helpers.h"
#include "pipeline/report/figures.h"
#include "pipeline/report/pareto.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace chuteflow::pipeline::report {
namespace {

using figure::format_number;

struct RheologyAxis {
  RheologyQuantity quantity;
  const char* id;
  const char* title;
  const char* label;
  double RheologyPoint::*member;
  double RheologyPoint::*error;  // its standard error
};

constexpr RheologyAxis kRheologyAxes[] = {
    {RheologyQuantity::kFriction, "friction", "Effective friction", "μ = |τ_{yx}|/P",
     &RheologyPoint::mu, &RheologyPoint::mu_err},
    {RheologyQuantity::kSolidsFraction, "solids_fraction", "Solids fraction", "φ",
     &RheologyPoint::solids_fraction, &RheologyPoint::solids_fraction_err},
    {RheologyQuantity::kN1OverP, "n1_over_p", "First normal stress difference", "N_1/P",
     &RheologyPoint::n1_over_p, &RheologyPoint::n1_over_p_err},
    {RheologyQuantity::kN2OverP, "n2_over_p", "Second normal stress difference", "N_2/P",
     &RheologyPoint::n2_over_p, &RheologyPoint::n2_over_p_err},
};

std::string law_title(const std::string& law) {
  static const std::map<std::string, std::string> kTitles = {{"mk", "MK fit"},
                                                             {"jfp", "JFP fit"},
                                                             {"phi_power", "φ_{max} − aI^α fit"},
                                                             {"n1_linear", "AI + B fit"},
                                                             {"n2_quadratic", "FI^2 + GI + H fit"}};
  const auto it = kTitles.find(law);
  return it == kTitles.end() ? law + " fit" : it->second;
}

// The law's name in plain text, for notes (which gnuplot does not read as enhanced text).
std::string law_name(const std::string& law) {
  static const std::map<std::string, std::string> kNames = {
      {"mk", "MK"},
      {"jfp", "JFP"},
      {"phi_power", "φ = φmax − aI^α"},
      {"n1_linear", "N1/P = AI + B"},
      {"n2_quadratic", "N2/P = FI² + GI + H"}};
  const auto it = kNames.find(law);
  return it == kNames.end() ? law : it->second;
}

void add_fits(const ReportData& data, RheologyQuantity quantity, bool high_angles, Plot& plot) {
  // Fig. 4 marks its runs in black and red, so its laws take blue and orange; Fig. 19 colours its
  // runs by angle, so its laws are black and grey.
  const int colours[2][2] = {{2, 4}, {0, 10}};
  int k = 0;
  for (const auto& fit : data.fits) {
    if (fit.quantity != quantity) continue;
    const int colour = colours[high_angles ? 1 : 0][std::min(k, 1)];
    const auto& c = fit.curve;
    plot.series.push_back(
        Series{"95 % band", SeriesStyle::kBand, colour, 7, {c.x, c.lower, c.upper}});
    plot.series.push_back(figure::line(law_title(fit.law), c.x, c.y, colour, k > 0));
    if (!plot.series.back().has_finite_point()) {
      plot.notes.push_back(law_name(fit.law) +
                           " law not drawn: its parameters are not identifiable from these runs");
    }
    ++k;
  }
}

Panel rheology_panel(const ReportData& data, const ReportOptions& options,
                     const figure::Styles& styles, const RheologyAxis& axis, bool high_angles,
                     char letter) {
  const std::string range =
      (high_angles ? "θ ≥ " : "θ ≤ ") + format_number(options.high_angle_from_deg) + "°";
  Panel panel{std::string(high_angles ? "fig19" : "fig04") + letter + "_" + axis.id, {}};
  panel.plot.title = std::string(axis.title) + ", " + range;
  panel.plot.x.label = figure::kInertial;
  panel.plot.x.margin = true;
  panel.plot.y.label = axis.label;
  panel.plot.y.margin = true;
  panel.plot.no_data_reason = "no rheology measurements with " + range;

  const auto in_range = [&](const RheologyPoint& p) {
    return high_angles ? p.label.theta_deg >= options.high_angle_from_deg - options.match_tolerance
                       : p.label.theta_deg <= options.high_angle_from_deg + options.match_tolerance;
  };
  std::vector<double> groups;
  for (const auto& p : data.rheology) {
    if (in_range(p)) groups.push_back(high_angles ? p.label.theta_deg : p.label.layer_height);
  }
  std::vector<Series> measured;
  for (double g : figure::distinct(groups, options.match_tolerance)) {
    std::vector<double> x, y, e;
    for (const auto& p : data.rheology) {
      const double key = high_angles ? p.label.theta_deg : p.label.layer_height;
      if (in_range(p) && figure::near(key, g, options.match_tolerance)) {
        x.push_back(p.inertial_number);
        y.push_back(p.*axis.member);
        e.push_back(p.*axis.error);
      }
    }
    measured.push_back(high_angles
                           ? figure::error_bars(figure::angle_title(g), x, y, e,
                                                styles.angle_colour(g), styles.angle_point(g))
                           : figure::error_bars("DEM, " + figure::height_title(g), x, y, e,
                                                styles.height_colour(g), styles.height_point(g)));
  }
  // Laws only make a figure when there is something to compare them with.
  if (!measured.empty()) add_fits(data, axis.quantity, high_angles, panel.plot);
  panel.plot.series.insert(panel.plot.series.end(), measured.begin(), measured.end());
  return panel;
}

Panel prediction_panel(const ReportData& data, const ReportOptions& options,
                       const figure::Styles& styles, const std::string& model,
                       const std::string& id, const std::string& name) {
  Panel panel{id, {}};
  panel.plot.title = "Inertial number predicted by " + name;
  panel.plot.x.label = figure::kTheta;
  panel.plot.y.label = "I_{bulk}";
  panel.plot.x.margin = true;
  panel.plot.no_data_reason = "no " + name + " predictions: no identifiable " + name + " laws";
  std::vector<std::string>
      sources;  // the laws the predictions came from, e.g. "all/mk", "patro2024"
  for (const auto& p : data.predictions) {
    if (p.model == model && std::find(sources.begin(), sources.end(), p.laws) == sources.end()) {
      sources.push_back(p.laws);
    }
  }
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const std::string source = sources.size() > 1 ? name + " (" + sources[k] + ")" : name;
    const int colour = 2 + 2 * static_cast<int>(k);
    for (bool with_nsd : {true, false}) {
      std::map<long, double> by_theta;  // one value per angle, in steps of the match tolerance
      for (const auto& p : data.predictions) {
        if (p.model == model && p.laws == sources[k] &&
            p.with_normal_stress_differences == with_nsd) {
          by_theta.emplace(std::lround(p.theta_deg / options.match_tolerance), p.inertial_number);
        }
      }
      std::vector<double> x, y;
      for (const auto& [key, value] : by_theta) {
        x.push_back(static_cast<double>(key) * options.match_tolerance);
        y.push_back(value);
      }
      panel.plot.series.push_back(figure::line(
          source + (with_nsd ? " with N_1, N_2" : " without N_1, N_2"), x, y, colour, !with_nsd));
    }
  }
  // DEM symbols only accompany predictions: alone they are Fig. 13(a).
  if (!panel.plot.has_data()) return panel;
  std::vector<RunLabel> labels;
  std::vector<double> heights;
  for (const auto& b : data.bulk) {
    labels.push_back(b.label);
    heights.push_back(b.label.layer_height);
  }
  // One base size: the box study's extra runs at one angle would stack on the sweep's symbols.
  auto sweep = figure::choose_sweep(labels, options);
  sweep.layer_height = kMissing;
  for (double h : figure::distinct(heights, options.match_tolerance)) {
    std::vector<double> x, y, e;
    for (const auto& b : data.bulk) {
      if (sweep.contains(b.label) &&
          figure::near(b.label.layer_height, h, options.match_tolerance)) {
        x.push_back(b.label.theta_deg);
        y.push_back(b.inertial_number.value);
        e.push_back(b.inertial_number.error);
      }
    }
    panel.plot.series.push_back(figure::error_bars("DEM, " + figure::height_title(h), x, y, e,
                                                   styles.height_colour(h),
                                                   styles.height_point(h)));
  }
  return panel;
}

}  // namespace

FigureSection rheology_figures(const ReportData& data, const ReportOptions& options,
                               bool high_angles) {
  const figure::Styles styles(data, options);
  FigureSection section;
  if (high_angles) {
    section = {"fig19",
               "Fig. 19: rheology at the highest inclinations",
               "μ, φ, N1/P and N2/P against I for θ ≥ " +
                   format_number(options.high_angle_from_deg) +
                   "°, one colour per angle, with the laws fitted to all runs.",
               {}};
  } else {
    section = {"fig04",
               "Fig. 4: rheology",
               "μ, φ, N1/P and N2/P against I; symbols DEM with their standard errors (black: "
               "the thickest layer, red: the next), lines the fitted laws with their 95 % confidence bands from the fit's "
               "covariance.",
               {}};
  }
  char letter = 'a';
  for (const auto& axis : kRheologyAxes) {
    section.panels.push_back(rheology_panel(data, options, styles, axis, high_angles, letter++));
  }
  return section;
}

FigureSection prediction_figures(const ReportData& data, const ReportOptions& options) {
  const figure::Styles styles(data, options);
  FigureSection section{"fig14",
                        "Fig. 14: the role of the normal stress differences",
                        "Bulk inertial number predicted from the fitted laws with (solid) and "
                        "without (dashed) the normal stress differences, against DEM (symbols). "
                        "Predictions the workflow did not record are computed by the report from "
                        "the same laws at the same angles and settled heights.",
                        {}};
  section.panels.push_back(
      prediction_panel(data, options, styles, "jfp", "fig14a_prediction_jfp", "JFP"));
  section.panels.push_back(
      prediction_panel(data, options, styles, "mk", "fig14b_prediction_mk", "MK"));
  return section;
}

namespace {

/// A configuration's setting as a point's label: "box-10.0 (1/3 seeds)" -> "box-10",
/// "E-10000000.0" -> "E-1e+07" (the seed counts are in the study's summary).
std::string setting_label(const std::string& configuration) {
  std::string label = configuration.substr(0, configuration.find(" ("));
  const std::size_t dash = label.rfind('-');
  if (dash == std::string::npos) return label;
  const std::string number = label.substr(dash + 1);
  char* end = nullptr;
  const double value = std::strtod(number.c_str(), &end);
  if (number.empty() || *end != '\0') return label;
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return label.substr(0, dash + 1) + text;
}

}  // namespace

FigureSection accuracy_figures(const ReportData& data, const ReportOptions&) {
  FigureSection section{"accuracy",
                        "Speed and accuracy",
                        "Cost (CPU seconds of the flow to a steady result) against the deviation "
                        "from the reference run of each configuration of the accuracy study "
                        "(docs/accuracy.md), one panel per quantity (relative for I, φ, μ; "
                        "absolute for N1/P, N2/P). Filled: within the "
                        "comparison's statistical error (z ≤ 2); open: outside it. The line joins "
                        "the Pareto front (no other configuration is both cheaper and closer).",
                        {}};
  // The study's quantities (bench/accuracy/combine.py), one panel each, so that every report
  // has the same figure files.
  // N1/P and N2/P are compared by their absolute deviation (N1/P ~ 0: a relative one means
  // nothing), the others by their relative one.
  struct Quantity {
    const char* name;   // as in the points
    const char* file;   // panel id suffix
    const char* label;  // gnuplot enhanced text
    const char* deviation;
  };
  const Quantity quantities[] = {{"I", "I", "I", "relative deviation of I"},
                                 {"phi", "phi", "φ", "relative deviation of φ"},
                                 {"mu", "mu", "μ", "relative deviation of μ"},
                                 {"N1/P", "N1P", "N_1/P", "absolute deviation of N_1/P"},
                                 {"N2/P", "N2P", "N_2/P", "absolute deviation of N_2/P"}};
  for (const auto& [q, file, label, deviation] : quantities) {
    Panel panel{std::string("accuracy_") + file, {}};
    panel.plot.title = std::string("Speed against accuracy: ") + label;
    panel.plot.x.label = "cost [CPU s]";
    panel.plot.x.log_scale = true;
    panel.plot.y.label = std::string(deviation) + " from the reference";
    panel.plot.y.log_scale = true;
    panel.plot.x.margin = panel.plot.y.margin = true;
    // One reason for every panel, so that the folded section says it once.
    panel.plot.no_data_reason =
        "no accuracy-study points (bench/accuracy/results/accuracy_points.json, written by "
        "bench/accuracy/combine.py from the runs of workflows/accuracy.json)";
    std::vector<double> in_x, in_y, out_x, out_y, front_x, front_y;
    std::vector<std::string> in_labels, out_labels;
    for (const auto& p : data.accuracy) {
      if (p.quantity != q) continue;
      const bool within = std::isfinite(p.z) && p.z <= 2.0;
      (within ? in_x : out_x).push_back(p.cost_s);
      (within ? in_y : out_y).push_back(p.relative_error);
      (within ? in_labels : out_labels).push_back(setting_label(p.configuration));
    }
    for (std::size_t k : pareto_front(data.accuracy, q)) {
      front_x.push_back(data.accuracy[k].cost_s);
      front_y.push_back(data.accuracy[k].relative_error);
    }
    // Open squares on the line: a front of one configuration is still marked.
    panel.plot.series.push_back(
        Series{"Pareto front", SeriesStyle::kLinesPoints, 2, 4, {front_x, front_y}});
    // Each point labelled with its setting.
    panel.plot.series.push_back(
        Series{"within error", SeriesStyle::kPoints, 0, 7, {in_x, in_y}, in_labels});
    panel.plot.series.push_back(
        Series{"outside error", SeriesStyle::kPoints, 1, 6, {out_x, out_y}, out_labels});
    section.panels.push_back(std::move(panel));
  }
  return section;
}

}  // namespace chuteflow::pipeline::report
