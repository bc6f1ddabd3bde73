#include "pipeline/report/html_page.h"

#include "pipeline/report/paper_tables.h"
#include "pipeline/report/pareto.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace chuteflow::pipeline::report {
namespace {

constexpr const char* kStyle = R"css(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 0 auto; max-width: 1640px;
       padding: 0 24px 48px; color: #222; background: #fff; line-height: 1.45; }
header { border-bottom: 2px solid #333; margin-bottom: 8px; }
h1 { font-size: 1.7em; margin: 18px 0 4px; }
h2 { font-size: 1.25em; margin: 30px 0 4px; border-bottom: 1px solid #ccc; padding-bottom: 3px; }
h3 { font-size: 1.05em; margin: 18px 0 6px; }
p.caption { margin: 2px 0 10px; color: #444; max-width: 1100px; }
nav ol { columns: 3; column-gap: 32px; padding-left: 20px; margin: 6px 0 12px; }
nav a { color: #1f4e9c; text-decoration: none; }
.grid { display: grid; grid-template-columns: repeat(2, minmax(0, 1fr)); gap: 14px 18px; }
@media (max-width: 1000px) { .grid { grid-template-columns: minmax(0, 1fr); } }
figure { margin: 0; border: 1px solid #e2e2e2; border-radius: 4px; padding: 6px; background: #fff; }
figure img { width: 100%; height: auto; display: block; }
figcaption { font-size: 0.88em; color: #333; padding: 4px 2px 0; }
p.nodata, ul.nodata { color: #8a5a00; font-size: 0.9em; }
ul.warnings li { color: #8a5a00; }
details summary { cursor: pointer; color: #1f4e9c; margin: 8px 0; }
.tables { display: flex; flex-wrap: wrap; gap: 12px 36px; align-items: flex-start; }
table { border-collapse: collapse; font-size: 0.9em; margin: 4px 0 12px; }
th, td { border-bottom: 1px solid #ddd; padding: 3px 10px; text-align: right; white-space: nowrap; }
th { background: #f2f2f2; } td.text, th.text { text-align: left; }
caption { caption-side: top; text-align: left; font-weight: bold; padding: 4px 0; }
.wide { overflow-x: auto; max-width: 100%; }
.status-done { color: #1a7f37; } .status-failed { color: #c62828; font-weight: bold; }
.status-running, .status-pending { color: #8a5a00; }
footer { margin-top: 36px; font-size: 0.85em; color: #666; }
)css";

std::string number(double value, int precision = 4) {
  if (!std::isfinite(value)) return "—";
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

std::string with_error(const Measured& m) {
  if (!std::isfinite(m.value)) return "—";
  if (!std::isfinite(m.error)) return number(m.value);
  return number(m.value) + " ± " + number(m.error, 2);
}

std::string cell(const std::string& html, bool text = false) {
  return text ? "<td class=\"text\">" + html + "</td>" : "<td>" + html + "</td>";
}

std::string box_text(const RunLabel& l) {
  if (!std::isfinite(l.box_x)) return "—";
  return number(l.box_x) + " × " + number(l.box_z);
}

// The columns that say which flow a row is: θ, layer height, base.
constexpr const char* kLabelHeaders = "<th>θ [°]</th><th>L<sub>y</sub> [d]</th><th>base [d]</th>";

std::string label_cells(const RunLabel& l) {
  return cell(number(l.theta_deg)) + cell(number(l.layer_height)) + cell(box_text(l));
}

bool has_data(const FigureSection& section) {
  return std::any_of(section.panels.begin(), section.panels.end(),
                     [](const Panel& p) { return p.plot.has_data(); });
}

std::string no_data_text(const Panel& panel) {
  return enhanced_to_html(panel.plot.title) + " — no data: " +
         html_escape(panel.plot.no_data_reason);
}

// The sections with data, their panels without data folded into one line under the figures.
std::string figures_html(const std::vector<FigureSection>& sections, const std::string& folder,
                         const PlotStyle& style) {
  std::ostringstream out;
  for (const auto& section : sections) {
    if (!has_data(section)) continue;
    out << "<section id=\"" << html_escape(section.id) << "\">\n<h2>"
        << enhanced_to_html(section.heading) << "</h2>\n<p class=\"caption\">"
        << enhanced_to_html(section.caption) << "</p>\n<div class=\"grid\">\n";
    std::string missing;
    for (const auto& panel : section.panels) {
      if (!panel.plot.has_data()) {
        missing += (missing.empty() ? "" : "; ") + no_data_text(panel);
        continue;
      }
      out << "<figure><img src=\"" << html_escape(folder + "/" + panel.id + ".png")
          << "\" width=\"" << style.width_px << "\" height=\"" << style.height_px << "\" alt=\""
          << html_escape(panel.plot.title) << "\"><figcaption>"
          << enhanced_to_html(panel.plot.title);
      for (const auto& note : panel.plot.notes) out << "<br>" << html_escape(note);
      out << "</figcaption></figure>\n";
    }
    out << "</div>\n";
    if (!missing.empty()) out << "<p class=\"nodata\">Not drawn: " << missing << ".</p>\n";
    out << "</section>\n";
  }
  return out.str();
}

// One line per section without any data, saying what would fill it.
std::string empty_sections_html(const std::vector<FigureSection>& sections) {
  std::ostringstream out;
  for (const auto& section : sections) {
    if (has_data(section) || section.panels.empty()) continue;
    std::vector<std::string> reasons;
    for (const auto& panel : section.panels) {
      const std::string reason = html_escape(panel.plot.no_data_reason);
      if (std::find(reasons.begin(), reasons.end(), reason) == reasons.end())
        reasons.push_back(reason);
    }
    out << "<li id=\"" << html_escape(section.id) << "\"><b>"
        << enhanced_to_html(section.heading) << "</b> (" << section.panels.size()
        << (section.panels.size() == 1 ? " panel" : " panels") << "): no data: ";
    for (std::size_t k = 0; k < reasons.size(); ++k) out << (k ? "; " : "") << reasons[k];
    out << "</li>\n";
  }
  const std::string items = out.str();
  if (items.empty()) return "";
  return "<section id=\"empty\">\n<h2>Not in this catalog yet</h2>\n<p class=\"caption\">The "
         "paper's figures that these runs cannot draw, and the runs that would fill them.</p>\n"
         "<ul class=\"nodata\">\n" +
         items + "</ul>\n</section>\n";
}

// The messages of executions that finished with a result: warnings (a prediction outside the
// laws' calibrated range, unidentifiable laws, a momentum balance off), each once with its runs.
std::string warnings_html(const ReportData& data) {
  std::vector<std::pair<std::string, std::vector<std::string>>> warnings;  // text, run ids
  for (const auto& r : data.runs) {
    if (r.message.empty() || r.status == "failed" || r.status == "running") continue;
    const std::string text = r.stage + ": " + r.message;
    auto it = std::find_if(warnings.begin(), warnings.end(),
                           [&](const auto& w) { return w.first == text; });
    if (it == warnings.end()) it = warnings.insert(warnings.end(), {text, {}});
    it->second.push_back(r.label.run_id);
  }
  for (const auto& r : data.runs) {
    if (r.status != "failed") continue;
    warnings.push_back({r.stage + " failed: " + (r.message.empty() ? "no message" : r.message),
                        {r.label.run_id}});
  }
  if (warnings.empty()) return "";
  std::ostringstream out;
  out << "<h3>Warnings</h3>\n<ul class=\"warnings\">\n";
  for (const auto& [text, ids] : warnings) {
    out << "<li>" << html_escape(text) << " (" << (ids.size() == 1 ? "run " : "runs ");
    for (std::size_t k = 0; k < ids.size(); ++k) out << (k ? ", " : "") << html_escape(ids[k]);
    out << ")</li>\n";
  }
  out << "</ul>\n";
  return out.str();
}

std::string fit_tables(const ReportData& data) {
  std::vector<std::string> laws;
  for (const auto& f : data.fits) {
    if (std::find(laws.begin(), laws.end(), f.law) == laws.end()) laws.push_back(f.law);
  }
  for (const auto& p : kPaperParameters) {
    if (std::find(laws.begin(), laws.end(), p.law) == laws.end()) laws.emplace_back(p.law);
  }
  std::ostringstream out;
  out << "<div class=\"tables\">\n";
  for (const auto& law : laws) {
    const auto fit = std::find_if(data.fits.begin(), data.fits.end(),
                                  [&](const LawFit& f) { return f.law == law; });
    out << "<table><caption>" << law_equation(law)
        << "</caption>\n<tr><th class=\"text\">parameter</th><th>this fit ± "
           "s.e.</th><th>paper</th></tr>\n";
    std::vector<std::string> names;
    if (fit != data.fits.end()) {
      for (const auto& p : fit->parameters) names.push_back(p.name);
    }
    for (const auto& p : kPaperParameters) {
      if (p.law == law && std::find(names.begin(), names.end(), p.name) == names.end()) {
        names.emplace_back(p.name);
      }
    }
    for (const auto& name : names) {
      std::string symbol = html_escape(name);
      std::string paper = "—";
      for (const auto& p : kPaperParameters) {
        if (p.law == law && p.name == name) {
          symbol = std::string(p.symbol);
          paper = number(p.value);
        }
      }
      std::string ours = "not fitted";
      if (fit != data.fits.end()) {
        for (const auto& p : fit->parameters) {
          // A fitted parameter without a value is one the runs do not constrain.
          if (p.name == name) {
            ours = std::isfinite(p.value) ? with_error({p.value, p.std_error}) : "not identifiable";
          }
        }
      }
      out << "<tr>" << cell(symbol, true) << cell(ours) << cell(paper) << "</tr>\n";
    }
    out << "</table>\n";
  }
  out << "</div>\n";
  return out.str();
}

template <typename T>
std::vector<const T*> by_label(const std::vector<T>& rows) {
  std::vector<const T*> out;
  for (const auto& r : rows) out.push_back(&r);
  std::stable_sort(out.begin(), out.end(), [](const T* a, const T* b) {
    if (a->label.layer_height != b->label.layer_height)
      return a->label.layer_height > b->label.layer_height;
    if (a->label.box_x != b->label.box_x) return a->label.box_x < b->label.box_x;
    return a->label.theta_deg < b->label.theta_deg;
  });
  return out;
}

std::string bulk_table(const ReportData& data) {
  if (data.bulk.empty()) return "<p>No steady-state bulk averages in the catalog.</p>\n";
  std::ostringstream out;
  out << "<div class=\"wide\"><table>\n<tr>" << kLabelHeaders
      << "<th>I</th><th>φ</th><th>μ</th><th>N<sub>1</sub>/P</th><th>N<sub>2</sub>/P</th>"
         "<th>h<sub>bulk</sub> [d]</th><th>v<sub>slip</sub> [√(gd)]</th>"
         "<th>KE [mgd]</th><th>T<sub>95</sub> [√(d/g)]</th><th class=\"text\">run</th></tr>\n";
  for (const auto* b : by_label(data.bulk)) {
    const auto point = std::find_if(data.rheology.begin(), data.rheology.end(),
                                    [&](const RheologyPoint& p) {
                                      return p.label.run_id == b->label.run_id;
                                    });
    const bool known = point != data.rheology.end();
    const auto ratio = [&](double RheologyPoint::*value, double RheologyPoint::*error) {
      return known ? with_error({(*point).*value, (*point).*error}) : std::string("—");
    };
    out << "<tr>" << label_cells(b->label) << cell(with_error(b->inertial_number))
        << cell(with_error(b->solids_fraction))
        << cell(ratio(&RheologyPoint::mu, &RheologyPoint::mu_err))
        << cell(ratio(&RheologyPoint::n1_over_p, &RheologyPoint::n1_over_p_err))
        << cell(ratio(&RheologyPoint::n2_over_p, &RheologyPoint::n2_over_p_err))
        << cell(with_error(b->bulk_height))
        << cell(with_error(b->slip_velocity)) << cell(with_error(b->kinetic_energy))
        << cell(number(b->t95)) << cell(html_escape(b->label.run_id), true) << "</tr>\n";
  }
  out << "</table></div>\n";
  return out.str();
}

// A share of contact-steps in percent.
std::string percent(double share) {
  return std::isfinite(share) ? number(100.0 * share, 3) + " %" : "—";
}

// Each flow's overlap figures, with what they mean for the stiffness sensitivity.
std::string contact_table(const ReportData& data) {
  if (data.contacts.empty()) return "";
  std::ostringstream out;
  out << "<h3>Overlaps and impacts</h3>\n<p class=\"caption\">How deep the grains overlapped "
         "in each flow, over all its contact-steps. Deep overlaps at fast impacts are Hertz's law, "
         "not a failure (at E = 10<sup>7</sup> Pa a grain hitting a base sphere at 40 √(gd) "
         "overlaps it by 0.1 d), but such a grain is softer than a rigid one: at a given impact "
         "speed the overlap scales as E<sup>−2/5</sup>. The larger the shares above 0.05 d and "
         "0.1 d, the more I and φ depend on the stiffness; to measure it, rerun one angle at a "
         "ten times stiffer E (overlaps about 2.5 times smaller) and compare "
         "(docs/stability.md).</p>\n"
      << "<div class=\"wide\"><table>\n<tr>" << kLabelHeaders
      << "<th>largest overlap [d]</th><th>contact-steps &gt; 0.05 d</th>"
         "<th>&gt; 0.1 d</th><th>fastest impact [√(gd)]</th><th>contact-steps</th>"
         "<th class=\"text\">flow run</th></tr>\n";
  for (const auto* c : by_label(data.contacts)) {
    out << "<tr>" << label_cells(c->label) << cell(number(c->max_overlap, 3))
        << cell(percent(c->above_5_percent)) << cell(percent(c->above_10_percent))
        << cell(number(c->max_impact_speed, 3)) << cell(number(c->contact_steps, 3))
        << cell(html_escape(c->label.run_id), true) << "</tr>\n";
  }
  out << "</table></div>\n";
  return out.str();
}

std::string run_table(const ReportData& data) {
  if (data.runs.empty()) return "<p>No runs in the catalog.</p>\n";
  std::ostringstream out;
  out << "<div class=\"wide\"><table>\n<tr><th class=\"text\">stage</th><th class=\"text\">run</th>"
         "<th>θ [°]</th><th>L<sub>y</sub> [d]</th><th>base [d]</th><th class=\"text\">status</th>"
         "<th>wall time [s]</th><th>particle-steps/s</th></tr>\n";
  for (const auto& r : data.runs) {
    out << "<tr>" << cell(html_escape(r.stage), true) << cell(html_escape(r.label.run_id), true)
        << cell(number(r.label.theta_deg)) << cell(number(r.label.layer_height))
        << cell(box_text(r.label)) << "<td class=\"text status-" << html_escape(r.status) << "\">"
        << html_escape(r.status) << "</td>" << cell(number(r.wall_time_s, 5))
        << cell(number(r.particle_steps_per_s, 4)) << "</tr>\n";
  }
  out << "</table></div>\n";
  return out.str();
}

/// Each fit's leave-one-out judgement by both methods, and which predicts the left-out runs
/// better: the one that predicted more of them, then the lower chi^2 per sample (the rule of
/// fit::better_predictor; docs/rheology.md, "Out of sample").
std::string out_of_sample_table(const ReportData& data) {
  if (data.out_of_sample.empty()) return "";
  std::ostringstream out;
  out << "<table><caption>Out of sample: each angle left out, predicted by the laws fitted to "
         "the others</caption>\n<tr><th class=\"text\">fit</th><th class=\"text\">method</th>"
         "<th>χ² per profile sample</th><th>RMS bulk pull</th><th>runs predicted</th></tr>\n";
  for (const auto& r : data.out_of_sample) {
    out << "<tr><td class=\"text\">" << html_escape(r.fit) << "</td><td class=\"text\">"
        << html_escape(r.method) << "</td><td>" << number(r.chi2_per_sample) << "</td><td>"
        << number(r.rms_bulk_pull) << "</td><td>" << number(r.predicted_runs) << "</td></tr>\n";
  }
  out << "</table>\n";
  for (const auto& a : data.out_of_sample) {
    for (const auto& b : data.out_of_sample) {
      if (a.fit != b.fit || a.method != "points" || b.method != "profiles") continue;
      const bool a_better = a.predicted_runs != b.predicted_runs
                                ? a.predicted_runs > b.predicted_runs
                                : a.chi2_per_sample < b.chi2_per_sample;
      const bool neither = a.predicted_runs == 0 && b.predicted_runs == 0;
      out << "<p class=\"caption\">" << html_escape(a.fit) << ": "
          << (neither ? std::string("neither method predicted a left-out run.")
                      : std::string(a_better ? "points" : "profiles") +
                            " predicts the left-out runs better.")
          << "</p>\n";
    }
  }
  return out.str();
}

std::string pareto_table(const ReportData& data) {
  std::vector<std::string> quantities;
  for (const auto& p : data.accuracy) {
    if (std::find(quantities.begin(), quantities.end(), p.quantity) == quantities.end()) {
      quantities.push_back(p.quantity);
    }
  }
  if (quantities.empty()) return "";
  const auto within = [](const AccuracyPoint& p) { return std::isfinite(p.z) && p.z <= 2.0; };
  std::ostringstream out;
  out << "<div class=\"tables\">\n<table><caption>Pareto fronts of the accuracy study (deviation: "
         "relative for I, φ, μ; absolute for N1/P, N2/P)</caption>\n"
         "<tr><th class=\"text\">quantity</th><th class=\"text\">configuration</th>"
         "<th>cost [CPU s]</th><th>deviation</th><th>z</th></tr>\n";
  for (const auto& q : quantities) {
    for (std::size_t k : pareto_front(data.accuracy, q)) {
      const auto& p = data.accuracy[k];
      out << "<tr>" << cell(enhanced_to_html(q), true) << cell(html_escape(p.configuration), true)
          << cell(number(p.cost_s)) << cell(number(p.relative_error, 3)) << cell(number(p.z, 2))
          << "</tr>\n";
    }
  }
  out << "</table>\n<table><caption>The cheapest configuration within its statistical error "
         "(z ≤ 2)</caption>\n<tr><th class=\"text\">quantity</th><th class=\"text\">"
         "configuration</th><th>cost [CPU s]</th><th>deviation</th><th>z</th></tr>\n";
  for (const auto& q : quantities) {
    const AccuracyPoint* cheapest = nullptr;
    for (const auto& p : data.accuracy) {
      if (p.quantity == q && within(p) && std::isfinite(p.cost_s) &&
          (!cheapest || p.cost_s < cheapest->cost_s)) {
        cheapest = &p;
      }
    }
    out << "<tr>" << cell(enhanced_to_html(q), true)
        << (cheapest ? cell(html_escape(cheapest->configuration), true) +
                           cell(number(cheapest->cost_s)) +
                           cell(number(cheapest->relative_error, 3)) + cell(number(cheapest->z, 2))
                     : cell("none within its error", true) + cell("") + cell("") + cell(""))
        << "</tr>\n";
  }
  out << "</table>\n</div>\n";
  return out.str();
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string enhanced_to_html(const std::string& text) {
  std::string out;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if ((c == '_' || c == '^') && k + 1 < text.size()) {
      const char* tag = c == '_' ? "sub" : "sup";
      std::string inner;
      if (text[k + 1] == '{') {
        const auto close = text.find('}', k + 2);
        const auto end = close == std::string::npos ? text.size() : close;
        inner = text.substr(k + 2, end - (k + 2));
        k = end;
      } else {
        inner = text.substr(k + 1, 1);
        k += 1;
      }
      out += std::string("<") + tag + ">" + html_escape(inner) + "</" + tag + ">";
    } else {
      out += html_escape(std::string(1, c));
    }
  }
  return out;
}

std::string html_page(const ReportData& data, const std::vector<FigureSection>& sections,
                      const std::string& figure_folder, const PlotStyle& style) {
  // A bulk row without I is a run that was sampled but not steady (e.g. decelerating); a law
  // whose parameters have no values was fitted but is not identifiable.
  const auto steady = std::count_if(data.bulk.begin(), data.bulk.end(), [](const BulkRow& b) {
    return std::isfinite(b.inertial_number.value);
  });
  const auto identifiable = std::count_if(data.fits.begin(), data.fits.end(), [](const LawFit& f) {
    return std::all_of(f.parameters.begin(), f.parameters.end(),
                       [](const FittedParameter& p) { return std::isfinite(p.value); });
  });
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
      << html_escape(data.title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n"
      << "<header><h1>" << html_escape(data.title)
      << "</h1>\n<p class=\"caption\">Granular chute flow "
      << "rheology after Patro &amp; Tripathi. Units: lengths d, times √(d/g), velocities √(gd), "
      << "stresses mg/d², energies mgd. " << data.runs.size() << " stage runs, " << steady
      << " steady flows, " << data.fits.size() << " fitted laws (" << identifiable
      << " identifiable).</p></header>\n"
      << "<nav><ol>\n<li><a href=\"#flows\">Your flows</a></li>\n";
  for (const auto& s : sections) {
    if (!has_data(s)) continue;
    out << "<li><a href=\"#" << html_escape(s.id) << "\">" << enhanced_to_html(s.heading)
        << "</a></li>\n";
  }
  const std::string empty = empty_sections_html(sections);
  out << "<li><a href=\"#tables\">Fitted parameters</a></li>\n"
      << (empty.empty() ? "" : "<li><a href=\"#empty\">Not in this catalog yet</a></li>\n")
      << "</ol></nav>\n"
      << "<section id=\"flows\">\n<h2>Your flows</h2>\n<p class=\"caption\">The steady bulk "
         "averages of each sampled run, ± one standard error.</p>\n"
      << bulk_table(data) << warnings_html(data) << contact_table(data) << "<details id=\"runs\"><summary>All "
      << data.runs.size() << " stage runs</summary>\n"
      << run_table(data) << "</details>\n</section>\n"
      << figures_html(sections, figure_folder, style)
      << "<section id=\"tables\">\n<h2>Fitted parameters beside the paper's (Tables I–IV)</h2>\n"
      << "<p class=\"caption\">Standard errors from the fit's covariance; the paper gives "
         "none.</p>\n"
      << fit_tables(data) << out_of_sample_table(data) << "</section>\n<section id=\"pareto\">\n"
      << pareto_table(data) << "</section>\n"
      << empty << "<footer>Drawn by chuteflow with gnuplot.</footer>\n</body>\n</html>\n";
  return out.str();
}

}  // namespace chuteflow::pipeline::report
