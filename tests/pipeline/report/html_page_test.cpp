#include "pipeline/report/html_page.h"

#include <gtest/gtest.h>

namespace chuteflow::pipeline::report {
namespace {

TEST(HtmlPageTest, EscapesMarkup) {
  EXPECT_EQ(html_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
}

TEST(HtmlPageTest, TurnsEnhancedTextIntoSubAndSuperscripts) {
  EXPECT_EQ(enhanced_to_html("τ_{yx} [mg/d^2]"), "τ<sub>yx</sub> [mg/d<sup>2</sup>]");
  EXPECT_EQ(enhanced_to_html("N_1/P"), "N<sub>1</sub>/P");
  EXPECT_EQ(enhanced_to_html("x<y"), "x&lt;y");
}

TEST(HtmlPageTest, APanelWithoutDataSaysWhy) {
  FigureSection section{"s", "Section", "caption", {}};
  Panel panel{"p1", {}};
  panel.plot.title = "Velocity";
  panel.plot.no_data_reason = "no profiles";
  section.panels.push_back(panel);
  const auto html = html_page(ReportData{}, {section}, "figures", PlotStyle{});
  EXPECT_EQ(html.find("<img"), std::string::npos) << "no picture of nothing";
  EXPECT_NE(html.find("no data: no profiles"), std::string::npos);
}

// In a section with data, the panels without are one line under the figures.
TEST(HtmlPageTest, PanelsWithoutDataFoldIntoOneLineUnderTheFigures) {
  FigureSection section{"s", "Section", "caption", {}};
  Panel drawn{"p1", {}};
  drawn.plot.title = "Velocity";
  drawn.plot.series.push_back({"DEM", SeriesStyle::kPoints, 0, 7, {{1.0}, {2.0}}});
  Panel empty_a{"p2", {}}, empty_b{"p3", {}};
  empty_a.plot.title = "Pressure";
  empty_a.plot.no_data_reason = "no 40d layers";
  empty_b.plot.title = "Shear";
  empty_b.plot.no_data_reason = "no 20d layers";
  section.panels = {drawn, empty_a, empty_b};
  const auto html = html_page(ReportData{}, {section}, "figures", PlotStyle{});
  EXPECT_NE(html.find("<img src=\"figures/p1.png\""), std::string::npos);
  EXPECT_EQ(html.find("figures/p2.png"), std::string::npos);
  EXPECT_NE(html.find("<p class=\"nodata\">Not drawn: Pressure — no data: no 40d layers; Shear — "
                      "no data: no 20d layers.</p>"),
            std::string::npos);
}

TEST(HtmlPageTest, APanelsNotesFollowItsCaption) {
  FigureSection section{"s", "Section", "caption", {}};
  Panel panel{"p1", {}};
  panel.plot.title = "Centre of mass";
  panel.plot.series.push_back({"DEM", SeriesStyle::kPoints, 0, 7, {{1.0}, {2.0}}});
  panel.plot.notes = {"no steady window, not drawn: θ = 26° (not steady: accelerating)"};
  section.panels.push_back(panel);
  const auto html = html_page(ReportData{}, {section}, "figures", PlotStyle{});
  EXPECT_NE(html.find("<br>no steady window, not drawn: θ = 26° (not steady: accelerating)"),
            std::string::npos);
}

// A fitted law whose parameters the runs do not constrain (NaN) is "not identifiable", a law not
// fitted at all "not fitted", beside the paper's values.
TEST(HtmlPageTest, TheFitTableSaysWhichParametersAreNotIdentifiable) {
  ReportData data;
  data.fits.push_back(
      {"n1_linear", RheologyQuantity::kN1OverP, {{"A", 0.2, 0.07}, {"B", kMissing, kMissing}}, {}});
  const auto html = html_page(data, {}, "figures", PlotStyle{});
  EXPECT_NE(html.find("<td>not identifiable</td><td>-0.003</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>not fitted</td><td>0.383</td>"), std::string::npos) << "MK mu_s";
  EXPECT_NE(html.find("1 fitted laws (0 identifiable)"), std::string::npos);
}

// Each flow's overlaps in one row, shares in percent, with the note on stiffness sensitivity;
// no table without figures.
TEST(HtmlPageTest, TheOverlapTableShowsEachFlowsContactFigures) {
  EXPECT_EQ(html_page(ReportData{}, {}, "figures", PlotStyle{}).find("Overlaps and impacts"),
            std::string::npos);
  ReportData data;
  data.contacts.push_back({{"7", 38.0, 20.0, 20.0, 20.0}, 0.1017, 0.012, 0.0004, 41.2, 3.1e8});
  const auto html = html_page(data, {}, "figures", PlotStyle{});
  EXPECT_NE(html.find("<td>38</td><td>20</td><td>20 × 20</td><td>0.102</td><td>1.2 %</td>"
                      "<td>0.04 %</td><td>41.2</td><td>3.1e+08</td><td class=\"text\">7</td>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("E<sup>−2/5</sup>"), std::string::npos);
}

}  // namespace
}  // namespace chuteflow::pipeline::report
