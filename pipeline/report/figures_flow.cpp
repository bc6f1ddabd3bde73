// Figs. 3 and 15-18: the approach to steady flow, the steady oscillations and their spectra.
#include "pipeline/report/figure_helpers.h"
#include "pipeline/report/figures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace chuteflow::pipeline::report {
namespace {

using figure::format_number;

std::vector<RunLabel> series_and_bulk_labels(const ReportData& data) {
  std::vector<RunLabel> labels;
  for (const auto& s : data.series) labels.push_back(s.label);
  for (const auto& b : data.bulk) labels.push_back(b.label);
  for (const auto& s : data.spectra) labels.push_back(s.label);
  return labels;
}

std::vector<const FlowSeries*> sorted_by_angle(const ReportData& data, const figure::Sweep& sweep) {
  std::vector<const FlowSeries*> out;
  for (const auto& s : data.series) {
    if (sweep.contains(s.label)) out.push_back(&s);
  }
  std::sort(out.begin(), out.end(), [](const FlowSeries* a, const FlowSeries* b) {
    return a->label.theta_deg < b->label.theta_deg;
  });
  return out;
}

Panel energy_time_panel(const ReportData& data, const ReportOptions& options,
                        const figure::Styles& styles, const figure::Sweep& sweep, bool high) {
  const std::string range = (high ? "θ > " : "θ ≤ ") + format_number(options.angle_split_deg) + "°";
  Panel panel{high ? "fig03b_kinetic_energy_high" : "fig03a_kinetic_energy_low", {}};
  panel.plot.title = "Kinetic energy, " + range + " (" + sweep.describe() + ")";
  panel.plot.x.label = figure::kTime;
  panel.plot.y.label = "KE per particle [mgd]";
  panel.plot.no_data_reason = "no kinetic-energy series with " + range;
  for (const auto* s : sorted_by_angle(data, sweep)) {
    if ((s->label.theta_deg > options.angle_split_deg) != high) continue;
    panel.plot.series.push_back(figure::line(figure::angle_title(s->label.theta_deg), s->time,
                                             s->kinetic_energy,
                                             styles.angle_colour(s->label.theta_deg)));
  }
  return panel;
}

// An empty panel against θ.
Panel theta_panel(std::string id, std::string title, std::string y_label, std::string no_data) {
  Panel panel{std::move(id), {}};
  panel.plot.title = std::move(title);
  panel.plot.x.label = figure::kTheta;
  panel.plot.x.margin = true;
  panel.plot.y.label = std::move(y_label);
  panel.plot.y.margin = true;
  panel.plot.no_data_reason = std::move(no_data);
  return panel;
}

// One series per layer height, by increasing θ: `value` picks the plotted quantity of a bulk row.
template <typename Value>
Panel bulk_vs_theta(const ReportData& data, const ReportOptions& options,
                    const figure::Styles& styles, double box, Panel panel, Value value) {
  std::vector<double> heights;
  for (const auto& b : data.bulk) heights.push_back(b.label.layer_height);
  for (double h : figure::distinct(heights, options.match_tolerance)) {
    std::vector<const BulkRow*> rows;
    for (const auto& b : data.bulk) {
      if (figure::near(b.label.layer_height, h, options.match_tolerance) &&
          (!std::isfinite(box) || figure::near(b.label.box_x, box, options.match_tolerance))) {
        rows.push_back(&b);
      }
    }
    std::sort(rows.begin(), rows.end(), [](const BulkRow* a, const BulkRow* b) {
      return a->label.theta_deg < b->label.theta_deg;
    });
    std::vector<double> theta, y, error;
    for (const auto* r : rows) {
      const Measured m = value(*r);
      theta.push_back(r->label.theta_deg);
      y.push_back(m.value);
      error.push_back(m.error);
    }
    panel.plot.series.push_back(figure::error_bars(
        figure::height_title(h), theta, y, error, styles.height_colour(h), styles.height_point(h)));
  }
  return panel;
}

// Lines of at most kNoteWidth characters (a 760 px panel holds about 105 at its font): the head,
// then the items separated by "; ".
std::vector<std::string> wrapped(const std::string& head, const std::vector<std::string>& items) {
  constexpr std::size_t kNoteWidth = 95;
  std::vector<std::string> lines = {head};
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string item = items[k] + (k + 1 < items.size() ? ";" : "");
    if (lines.back().size() + item.size() + 1 > kNoteWidth && lines.back() != head) {
      lines.push_back("    ");
    }
    lines.back() += (lines.back().back() == ' ' ? "" : " ") + item;
  }
  return lines;
}

// Fig. 15: each run from the start t0 of the steady window its sample analysed (the window its
// spectra are over), for at most options.oscillation_window; a run without a stored window is not
// drawn from some other window but named under the plot, with the reason.
Panel window_panel(const ReportData& data, const ReportOptions& options,
                   const figure::Styles& styles, const figure::Sweep& sweep, bool centre_of_mass) {
  Panel panel{centre_of_mass ? "fig15b_centre_of_mass_time" : "fig15a_bulk_height_time", {}};
  panel.plot.title = std::string(centre_of_mass ? "Centre of mass" : "Bulk layer height") +
                     " in the steady window (" + sweep.describe() + ")";
  panel.plot.x.label = "t − t_0 [√(d/g)]";
  panel.plot.y.label = centre_of_mass ? "y_{com} [d]" : "h_{bulk} [d]";
  constexpr double kNoEnd = std::numeric_limits<double>::infinity();
  std::vector<std::string> without_window;
  for (const auto* s : sorted_by_angle(data, sweep)) {
    if (s->time.empty()) continue;
    const std::string angle = figure::angle_title(s->label.theta_deg);
    const double t0 = s->steady_from;
    if (!std::isfinite(t0)) {
      without_window.push_back(
          angle + (s->no_window_reason.empty() ? "" : " (" + s->no_window_reason + ")"));
      continue;
    }
    const double end = std::min(t0 + options.oscillation_window,
                                std::isfinite(s->steady_to) ? s->steady_to : kNoEnd);
    const auto& times =
        centre_of_mass || s->bulk_height_time.empty() ? s->time : s->bulk_height_time;
    const auto& values = centre_of_mass ? s->y_com : s->bulk_height;
    std::vector<double> t, y;
    for (std::size_t k = 0; k < std::min(times.size(), values.size()); ++k) {
      if (times[k] >= t0 && times[k] <= end) {
        t.push_back(times[k] - t0);
        y.push_back(values[k]);
      }
    }
    panel.plot.series.push_back(figure::line(angle, t, y, styles.angle_colour(s->label.theta_deg)));
  }
  panel.plot.no_data_reason =
      without_window.empty() ? "no time series in a steady window" : "no run with a steady window";
  if (!without_window.empty()) {
    panel.plot.notes = wrapped("no steady window, not drawn: ", without_window);
  }
  return panel;
}

std::string quantity_name(SpectrumQuantity q) {
  switch (q) {
    case SpectrumQuantity::kCentreOfMass:
      return "y_{com}";
    case SpectrumQuantity::kBulkHeight:
      return "h_{bulk}";
    case SpectrumQuantity::kKineticEnergy:
      return "KE";
  }
  return "";
}

constexpr SpectrumQuantity kSpectrumQuantities[] = {SpectrumQuantity::kCentreOfMass,
                                                    SpectrumQuantity::kBulkHeight,
                                                    SpectrumQuantity::kKineticEnergy};

std::vector<double> cut_at(const std::vector<double>& f, double f_max) {
  std::vector<double> out(f);
  for (double& x : out) {
    if (x > f_max) x = kMissing;
  }
  return out;
}

Panel spectra_by_angle(const ReportData& data, const ReportOptions& options,
                       const figure::Styles& styles, const figure::Sweep& sweep, bool high) {
  const std::string range =
      (high ? "θ ≥ " : "θ < ") + format_number(options.spectrum_split_deg) + "°";
  Panel panel{high ? "fig16b_centre_of_mass_spectra_high" : "fig16a_centre_of_mass_spectra_low",
              {}};
  panel.plot.title = "Spectrum of y_{com}, " + range + " (" + sweep.describe() + ")";
  panel.plot.x.label = figure::kFrequency;
  panel.plot.x.min = 0.0;
  panel.plot.x.max = options.max_spectrum_frequency;
  panel.plot.y.label = "amplitude of y_{com} [d]";
  panel.plot.no_data_reason = "no centre-of-mass spectra with " + range;
  std::vector<const Spectrum*> chosen;
  for (const auto& s : data.spectra) {
    if (s.quantity == SpectrumQuantity::kCentreOfMass && sweep.contains(s.label) &&
        (s.label.theta_deg >= options.spectrum_split_deg) == high) {
      chosen.push_back(&s);
    }
  }
  std::sort(chosen.begin(), chosen.end(), [](const Spectrum* a, const Spectrum* b) {
    return a->label.theta_deg < b->label.theta_deg;
  });
  for (const auto* s : chosen) {
    panel.plot.series.push_back(figure::line(figure::angle_title(s->label.theta_deg),
                                             cut_at(s->frequency, options.max_spectrum_frequency),
                                             s->amplitude,
                                             styles.angle_colour(s->label.theta_deg)));
  }
  return panel;
}

std::vector<double> normalised(const std::vector<double>& v) {
  double peak = 0.0;
  for (double x : v) {
    if (std::isfinite(x)) peak = std::max(peak, std::abs(x));
  }
  std::vector<double> out(v);
  for (double& x : out) x = peak > 0.0 ? x / peak : kMissing;
  return out;
}

Panel spectra_at_angle(const ReportData& data, const ReportOptions& options,
                       const figure::Sweep& sweep, double theta, int index) {
  Panel panel{"fig17" + std::string(1, static_cast<char>('a' + index)) + "_spectra_theta" +
                  format_number(theta),
              {}};
  panel.plot.title = "Spectra at " + figure::angle_title(theta) + " (" + sweep.describe() + ")";
  panel.plot.x.label = figure::kFrequency;
  panel.plot.x.min = 0.0;
  panel.plot.x.max = options.max_spectrum_frequency;
  panel.plot.y.label = "amplitude / its peak";
  panel.plot.no_data_reason = "no spectra at " + format_number(theta) + "°";
  int colour = 0;
  for (SpectrumQuantity q : kSpectrumQuantities) {
    for (const auto& s : data.spectra) {
      if (s.quantity == q && sweep.contains(s.label) &&
          figure::near(s.label.theta_deg, theta, options.match_tolerance)) {
        panel.plot.series.push_back(
            figure::line(quantity_name(q), cut_at(s.frequency, options.max_spectrum_frequency),
                         normalised(s.amplitude), colour));
        break;
      }
    }
    ++colour;
  }
  return panel;
}

Panel spectra_by_box(const ReportData& data, const ReportOptions& options, double layer_height) {
  const double theta = options.box_study_angle_deg;
  Panel panel{"fig18a_centre_of_mass_spectra_boxes", {}};
  panel.plot.title = "Spectrum of y_{com} at " + figure::angle_title(theta) + " by base size";
  panel.plot.x.label = figure::kFrequency;
  panel.plot.x.min = 0.0;
  panel.plot.x.max = options.max_spectrum_frequency;
  panel.plot.y.label = "amplitude of y_{com} [d]";
  panel.plot.no_data_reason = "no centre-of-mass spectra at " + format_number(theta) + "°";
  std::vector<const Spectrum*> chosen;
  for (const auto& s : data.spectra) {
    if (s.quantity == SpectrumQuantity::kCentreOfMass &&
        figure::near(s.label.theta_deg, theta, options.match_tolerance) &&
        (!std::isfinite(layer_height) ||
         figure::near(s.label.layer_height, layer_height, options.match_tolerance))) {
      chosen.push_back(&s);
    }
  }
  std::sort(chosen.begin(), chosen.end(),
            [](const Spectrum* a, const Spectrum* b) { return a->label.box_x < b->label.box_x; });
  int colour = 0;
  for (const auto* s : chosen) {
    panel.plot.series.push_back(
        figure::line(format_number(s->label.box_x) + "d × " + format_number(s->label.box_z) + "d",
                     cut_at(s->frequency, options.max_spectrum_frequency), s->amplitude, colour++));
  }
  return panel;
}

Panel dominant_frequency(const ReportData& data, const ReportOptions& options,
                         const figure::Sweep& sweep, bool by_box) {
  Panel panel{by_box ? "fig18c_dominant_frequency_box" : "fig18b_dominant_frequency_theta", {}};
  panel.plot.title = by_box ? "Dominant frequency at " +
                                  figure::angle_title(options.box_study_angle_deg) + " vs base size"
                            : "Dominant frequency vs θ (" + sweep.describe() + ")";
  panel.plot.x.label = by_box ? "base length [d]" : figure::kTheta;
  panel.plot.y.label = "dominant frequency [√(g/d)]";
  // Symbols at the first and last angle stand off the frame.
  panel.plot.x.margin = true;
  panel.plot.y.margin = true;
  panel.plot.no_data_reason = "no spectra with a dominant frequency";
  int colour = 0;
  for (SpectrumQuantity q : kSpectrumQuantities) {
    // A spectrum without a dominant peak has a largest bin, not a frequency of the flow: it is
    // marked with an open symbol and not joined to the others.
    std::vector<std::pair<double, double>> xy, no_peak;
    for (const auto& s : data.spectra) {
      if (s.quantity != q) continue;
      const bool chosen = by_box ? figure::near(s.label.theta_deg, options.box_study_angle_deg,
                                                options.match_tolerance) &&
                                       (!std::isfinite(sweep.layer_height) ||
                                        figure::near(s.label.layer_height, sweep.layer_height,
                                                     options.match_tolerance))
                                 : sweep.contains(s.label);
      if (chosen) {
        (s.dominant ? xy : no_peak)
            .emplace_back(by_box ? s.label.box_x : s.label.theta_deg, s.dominant_frequency);
      }
    }
    const auto columns = [](std::vector<std::pair<double, double>> points) {
      std::sort(points.begin(), points.end());
      std::vector<double> x, y;
      for (const auto& [a, b] : points) {
        x.push_back(a);
        y.push_back(b);
      }
      return std::vector<std::vector<double>>{x, y};
    };
    const int point = 7 + 2 * colour;  // filled; point - 1 is the same symbol open
    panel.plot.series.push_back(
        Series{quantity_name(q), SeriesStyle::kLinesPoints, colour, point, columns(xy)});
    if (!no_peak.empty()) {
      panel.plot.series.push_back(Series{quantity_name(q) + ", no dominant peak",
                                         SeriesStyle::kPoints, colour, point - 1,
                                         columns(no_peak)});
    }
    ++colour;
  }
  return panel;
}

}  // namespace

FigureSection energy_figures(const ReportData& data, const ReportOptions& options) {
  const figure::Styles styles(data, options);
  const auto sweep = figure::choose_sweep(series_and_bulk_labels(data), options);
  FigureSection section{
      "fig03",
      "Fig. 3: kinetic energy and the approach to steady flow",
      "Mean kinetic energy per particle against time, the steady kinetic energy and "
      "T95, the time to reach 95 % of it, against the inclination θ. Error bars: "
      "standard errors of the steady mean.",
      {}};
  section.panels.push_back(energy_time_panel(data, options, styles, sweep, false));
  section.panels.push_back(energy_time_panel(data, options, styles, sweep, true));

  section.panels.push_back(
      bulk_vs_theta(data, options, styles, sweep.box,
                    theta_panel("fig03c_steady_kinetic_energy", "Steady kinetic energy",
                                "steady KE per particle [mgd]", "no steady-state bulk averages"),
                    [](const BulkRow& b) { return b.kinetic_energy; }));
  section.panels.push_back(
      bulk_vs_theta(data, options, styles, sweep.box,
                    theta_panel("fig03d_t95", "Time to 95 % of the steady kinetic energy",
                                "T_{95} [√(d/g)]", "no T95 values"),
                    [](const BulkRow& b) {
                      return Measured{b.t95, kMissing};
                    }));
  return section;
}

FigureSection bulk_figures(const ReportData& data, const ReportOptions& options) {
  const figure::Styles styles(data, options);
  const auto sweep = figure::choose_sweep(series_and_bulk_labels(data), options);
  FigureSection section{
      "fig13",
      "Fig. 13: bulk flow against inclination",
      "Steady bulk inertial number, solids fraction, bulk layer height and slip "
      "velocity against θ; symbols DEM (standard errors), lines the MK model with "
      "normal stress differences (solid: fitted laws, dashed: the paper's).",
      {}};
  struct Quantity {
    const char* id;
    const char* title;
    const char* label;
    Measured (*dem)(const BulkRow&);
    double (*predicted)(const BulkPrediction&);
  };
  const Quantity quantities[] = {
      {"fig13a_bulk_inertial_number", "Bulk inertial number", "I_{bulk}",
       [](const BulkRow& b) { return b.inertial_number; },
       [](const BulkPrediction& p) { return p.inertial_number; }},
      {"fig13b_bulk_solids_fraction", "Bulk solids fraction", "φ_{bulk}",
       [](const BulkRow& b) { return b.solids_fraction; },
       [](const BulkPrediction& p) { return p.solids_fraction; }},
      {"fig13c_bulk_height", "Bulk layer height", "h_{bulk} [d]",
       [](const BulkRow& b) { return b.bulk_height; },
       [](const BulkPrediction& p) { return p.bulk_height; }},
      {"fig13d_slip_velocity", "Slip velocity at the base", "v_{slip} [√(gd)]",
       [](const BulkRow& b) { return b.slip_velocity; }, nullptr},
  };
  for (const auto& q : quantities) {
    Panel panel =
        bulk_vs_theta(data, options, styles, sweep.box,
                      theta_panel(q.id, q.title, q.label, "no steady-state bulk averages"), q.dem);
    if (q.predicted) {
      std::vector<std::pair<std::string, double>> groups;  // (laws, settled height)
      for (const auto& p : data.predictions) {
        const bool known = std::any_of(groups.begin(), groups.end(), [&](const auto& g) {
          return g.first == p.laws &&
                 figure::near(g.second, p.layer_height, options.match_tolerance);
        });
        if (p.model == "mk" && p.with_normal_stress_differences && !known) {
          groups.emplace_back(p.laws, p.layer_height);
        }
      }
      for (const auto& [laws, h] : groups) {
        std::vector<std::pair<double, double>> xy;
        std::vector<double> outside;  // angles predicted outside the laws' calibrated range
        std::string why;
        for (const auto& p : data.predictions) {
          if (p.model == "mk" && p.with_normal_stress_differences && p.laws == laws &&
              figure::near(p.layer_height, h, options.match_tolerance)) {
            xy.emplace_back(p.theta_deg, q.predicted(p));
            if (!p.outside_calibration.empty()) {
              outside.push_back(p.theta_deg);
              why = p.outside_calibration;
            }
          }
        }
        if (!outside.empty()) {
          std::sort(outside.begin(), outside.end());
          panel.plot.notes.push_back(
              "MK " + laws + " (settled height " + format_number(h) + "d): θ = " +
              format_number(outside.front()) + (outside.size() > 1 ? "–" + format_number(outside.back()) : "") +
              "° predicted " + why);
        }
        std::sort(xy.begin(), xy.end());
        std::vector<double> x, y;
        for (const auto& [a, b] : xy) {
          x.push_back(a);
          y.push_back(b);
        }
        const bool paper = laws == "patro2024";
        panel.plot.series.push_back(figure::line("MK " + laws + ", " + figure::height_title(h), x,
                                                 y, styles.height_colour(h), paper));
      }
    }
    section.panels.push_back(std::move(panel));
  }
  return section;
}

std::vector<FigureSection> oscillation_figures(const ReportData& data,
                                               const ReportOptions& options) {
  const figure::Styles styles(data, options);
  const auto sweep = figure::choose_sweep(series_and_bulk_labels(data), options);
  std::vector<Panel> at_angles;
  for (std::size_t k = 0; k < options.spectrum_angles_deg.size(); ++k) {
    at_angles.push_back(spectra_at_angle(data, options, sweep, options.spectrum_angles_deg[k],
                                         static_cast<int>(k)));
  }
  return {
      {"fig15",
       "Fig. 15: steady oscillations",
       "Bulk layer height and centre of mass from the start t_0 of the steady window each run's "
       "sample analysed (the window of its spectra); a run without one is named under the plot.",
       {window_panel(data, options, styles, sweep, false),
        window_panel(data, options, styles, sweep, true)}},
      {"fig16",
       "Fig. 16: spectra of the centre of mass",
       "Amplitude spectra of the steady centre-of-mass height, low and high inclinations.",
       {spectra_by_angle(data, options, styles, sweep, false),
        spectra_by_angle(data, options, styles, sweep, true)}},
      {"fig17", "Fig. 17: spectra of three quantities",
       "Spectra of the centre of mass, the bulk layer height and the kinetic energy at the same "
       "inclination, each divided by its peak so that the frequencies of their peaks compare "
       "directly.",
       std::move(at_angles)},
      {"fig18",
       "Fig. 18: dominant frequency, inclination and box size",
       "Centre-of-mass spectra for different base sizes, and the dominant frequency of each "
       "quantity against θ and against the base length; open symbols, not joined: spectra "
       "without a dominant peak (their largest bin).",
       {spectra_by_box(data, options, sweep.layer_height),
        dominant_frequency(data, options, sweep, false),
        dominant_frequency(data, options, sweep, true)}},
  };
}

}  // namespace chuteflow::pipeline::report
