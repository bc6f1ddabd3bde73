// Figs. 5-12: steady profiles across the layer, DEM symbols and predicted lines, one section per
// layer height and range of θ.
#include "pipeline/report/figure_helpers.h"
#include "pipeline/report/figures.h"

#include <algorithm>
#include <cmath>

namespace chuteflow::pipeline::report {
namespace {

using figure::format_number;

struct ProfileAxis {
  const char* id;
  const char* title;
  const char* label;
  std::vector<double> Profile::*member;
};

const ProfileAxis kProfileAxes[] = {
    {"velocity_x", "Velocity", "v_x [√(gd)]", &Profile::velocity_x},
    {"solids_fraction", "Solids fraction", "φ", &Profile::solids_fraction},
    {"inertial_number", "Inertial number", "I", &Profile::inertial_number},
    {"pressure", "Pressure", "P [mg/d^2]", &Profile::pressure},
    {"shear_stress", "Shear stress", "τ_{yx} [mg/d^2]", &Profile::shear_stress},
    {"n1", "First normal stress difference", "N_1 [mg/d^2]", &Profile::n1},
    {"n2", "Second normal stress difference", "N_2 [mg/d^2]", &Profile::n2},
};

// The paper's figure numbers for the first two layer heights (40d: Figs. 5-8, 20d: Figs. 9-12).
std::string paper_numbers(std::size_t height_index, bool high) {
  if (height_index > 1) return "Profiles";  // a height the paper did not simulate
  const int first = 5 + 4 * static_cast<int>(height_index) + (high ? 2 : 0);
  return "Figs. " + std::to_string(first) + "–" + std::to_string(first + 1);
}

// Bins above the free surface hold almost no grains: their stresses are ~0 and I = d |dv/dy| /
// sqrt(P / rho) diverges there, which would set the scale of the I panel. DEM values are drawn
// where phi is at least this fraction of the profile's largest phi.
constexpr double kLayerFraction = 0.1;
// The lowest bins straddle the bumpy base: partly filled by base spheres (phi well below the
// bulk's) and loaded by the base contacts (N2 ~ -30 where the bulk has ~-1), they would set the
// scale of the stress panels. They are left out up to the first bin at half the largest phi.
constexpr double kBaseFraction = 0.5;

std::vector<double> within_layer(const Profile& p, const std::vector<double>& values) {
  double peak = 0.0;
  for (double phi : p.solids_fraction) {
    if (std::isfinite(phi)) peak = std::max(peak, phi);
  }
  std::vector<double> out(values);
  bool above_base = false;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double phi = k < p.solids_fraction.size() ? p.solids_fraction[k] : kMissing;
    above_base = above_base || !(peak > 0.0) || phi >= kBaseFraction * peak;
    if (!above_base || (peak > 0.0 && !(phi >= kLayerFraction * peak))) out[k] = kMissing;
  }
  return out;
}

const Profile* predicted_for(const ReportData& data, const RunLabel& label) {
  for (const auto& p : data.predicted_profiles) {
    if (p.label.run_id == label.run_id) return &p;
  }
  return nullptr;
}

// Says where the lines come from, or that there are none.
std::string lines_note(const std::vector<std::string>& laws) {
  if (laws.empty()) return "no predicted lines: no laws give a steady flow at these runs";
  std::string names;
  for (const auto& law : laws) names += (names.empty() ? "" : ", ") + (law.empty() ? "?" : law);
  return "lines: predicted from the " + names +
         " laws at each run's θ, settled height and slip velocity";
}

FigureSection profile_section(const ReportData& data, const ReportOptions& options,
                              const figure::Styles& styles, double box, double height,
                              std::size_t height_index, bool high) {
  const std::string range = (high ? "θ > " : "θ ≤ ") + format_number(options.angle_split_deg) + "°";
  std::string height_tag = format_number(height);
  std::replace(height_tag.begin(), height_tag.end(), '.', 'p');  // file stems without dots
  const std::string tag = "L" + height_tag + (high ? "_high" : "_low");
  const std::string numbers = paper_numbers(height_index, high);
  FigureSection section{"profiles_" + tag,
                        (numbers == "Profiles" ? numbers : numbers + ": profiles") + ", " +
                            figure::height_title(height) + ", " + range,
                        "Steady profiles across the layer; symbols DEM (left out: the bins above "
                        "the free surface, where φ is below 10 % of its maximum, and the bins "
                        "within the bumpy base, below the first at half its maximum), lines predicted "
                        "from the fitted laws (same colour, same run).",
                        {}};
  std::vector<const Profile*> chosen;
  for (const auto& p : data.profiles) {
    const bool in_range = (p.label.theta_deg > options.angle_split_deg) == high;
    if (in_range && figure::near(p.label.layer_height, height, options.match_tolerance) &&
        (!std::isfinite(box) || figure::near(p.label.box_x, box, options.match_tolerance))) {
      chosen.push_back(&p);
    }
  }
  std::sort(chosen.begin(), chosen.end(), [](const Profile* a, const Profile* b) {
    return a->label.theta_deg < b->label.theta_deg;
  });
  for (const auto& axis : kProfileAxes) {
    Panel panel{"profile_" + tag + "_" + axis.id, {}};
    panel.plot.title = std::string(axis.title) + ", " + figure::height_title(height) + ", " + range;
    panel.plot.x.label = figure::kHeight;
    panel.plot.y.label = axis.label;
    panel.plot.no_data_reason =
        "no profiles for " + format_number(height) + "d layers with " + range;
    std::vector<std::string> laws;  // of the predicted lines drawn
    for (const auto* p : chosen) {
      const double theta = p->label.theta_deg;
      panel.plot.series.push_back(
          figure::points(figure::angle_title(theta), p->y, within_layer(*p, (*p).*axis.member),
                         styles.angle_colour(theta), styles.angle_point(theta)));
      if (const auto* predicted = predicted_for(data, p->label)) {
        panel.plot.series.push_back(
            figure::line("", predicted->y, (*predicted).*axis.member, styles.angle_colour(theta)));
        if (std::find(laws.begin(), laws.end(), predicted->laws) == laws.end()) {
          laws.push_back(predicted->laws);
        }
      }
    }
    if (!chosen.empty()) panel.plot.notes.push_back(lines_note(laws));
    section.panels.push_back(std::move(panel));
  }
  return section;
}

}  // namespace

std::vector<FigureSection> profile_figures(const ReportData& data, const ReportOptions& options) {
  const figure::Styles styles(data, options);
  std::vector<RunLabel> labels;
  for (const auto& p : data.profiles) labels.push_back(p.label);
  const auto sweep = figure::choose_sweep(labels, options);

  std::vector<double> heights = options.profile_layer_heights;
  std::vector<double> present;
  for (const auto& p : data.profiles) present.push_back(p.label.layer_height);
  for (double h : figure::distinct(present, options.match_tolerance)) {
    if (std::none_of(heights.begin(), heights.end(),
                     [&](double g) { return figure::near(g, h, options.match_tolerance); })) {
      heights.push_back(h);
    }
  }
  std::vector<FigureSection> sections;
  for (std::size_t k = 0; k < heights.size(); ++k) {
    for (bool high : {false, true}) {
      sections.push_back(profile_section(data, options, styles, sweep.box, heights[k], k, high));
    }
  }
  return sections;
}

}  // namespace chuteflow::pipeline::report
