// Fig. 15 draws each run over the steady window its sample analysed (the window its spectra are
// over), never over another one; a run without a stored window is named on the figure.
#include "pipeline/report/figures.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace chuteflow::pipeline::report {
namespace {

using ::testing::HasSubstr;

// A run on the 20d base with 40d layer (the reference sweep) over t = 0, 1, ..., 400; y_com and
// h_bulk equal t so that a drawn point's value tells the time it was taken at.
FlowSeries run(double theta, double steady_from, double steady_to, std::string reason = "") {
  FlowSeries s;
  s.label = {"run" + std::to_string(static_cast<int>(theta)), theta, 40.0, 20.0, 20.0};
  for (int k = 0; k <= 400; ++k) {
    s.time.push_back(k);
    s.kinetic_energy.push_back(1.0);
    s.y_com.push_back(k);
    s.bulk_height.push_back(k);
  }
  s.steady_from = steady_from;
  s.steady_to = steady_to;
  s.no_window_reason = std::move(reason);
  return s;
}

const Plot& panel(const std::vector<FigureSection>& sections, const std::string& id) {
  for (const auto& section : sections) {
    for (const auto& p : section.panels) {
      if (p.id == id) return p.plot;
    }
  }
  throw std::runtime_error("no panel " + id);
}

TEST(OscillationFigureTest, DrawsEachRunOverItsStoredSteadyWindow) {
  ReportData data;
  data.series.push_back(run(24.0, 50.0, 120.0));     // window shorter than the 200 t0 shown
  data.series.push_back(run(26.0, 80.0, kMissing));  // open end: up to 200 t0 after t0
  data.series.push_back(run(30.0, kMissing, kMissing, "not steady: accelerating"));
  const auto sections = oscillation_figures(data, ReportOptions{});
  const Plot& com = panel(sections, "fig15b_centre_of_mass_time");
  ASSERT_TRUE(com.has_data());
  // The run without a window is not drawn from the end of its series (the old behaviour) or any
  // other window: two series, and the figure says why the third is missing.
  ASSERT_EQ(com.series.size(), 2u);
  const auto& first = com.series[0].columns;  // x = t - t0, y = value at t
  EXPECT_EQ(com.series[0].title, "θ = 24°");
  EXPECT_EQ(first[0].front(), 0.0);
  EXPECT_EQ(first[1].front(), 50.0) << "starts at the stored onset";
  EXPECT_EQ(first[1].back(), 120.0) << "ends at the stored end of the window";
  const auto& second = com.series[1].columns;
  EXPECT_EQ(second[1].front(), 80.0);
  EXPECT_EQ(second[0].back(), 200.0) << "an open window shows oscillation_window";
  ASSERT_EQ(com.notes.size(), 1u);
  EXPECT_THAT(com.notes[0], HasSubstr("no steady window"));
  EXPECT_THAT(com.notes[0], HasSubstr("θ = 30° (not steady: accelerating)"));
}

TEST(OscillationFigureTest, BulkHeightUsesItsOwnSampleTimes) {
  ReportData data;
  FlowSeries s = run(24.0, 50.0, 120.0);
  // The sample's per-frame h_bulk, at its profile frames (every 10 t0 from 40 to 130).
  s.bulk_height_time.clear();
  s.bulk_height.clear();
  for (double t = 40.0; t <= 130.0; t += 10.0) {
    s.bulk_height_time.push_back(t);
    s.bulk_height.push_back(1000.0 + t);
  }
  data.series.push_back(s);
  const auto sections = oscillation_figures(data, ReportOptions{});
  const Plot& height = panel(sections, "fig15a_bulk_height_time");
  ASSERT_EQ(height.series.size(), 1u);
  const auto& c = height.series[0].columns;
  EXPECT_EQ(c[0], (std::vector<double>{0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0}));
  EXPECT_EQ(c[1].front(), 1050.0);
  EXPECT_EQ(c[1].back(), 1120.0);
}

TEST(OscillationFigureTest, WithoutAnyStoredWindowTheFigureSaysSo) {
  ReportData data;
  data.series.push_back(run(22.0, kMissing, kMissing, "not steady: decelerating"));
  data.series.push_back(run(40.0, kMissing, kMissing, "not steady: accelerating"));
  const auto sections = oscillation_figures(data, ReportOptions{});
  const Plot& com = panel(sections, "fig15b_centre_of_mass_time");
  EXPECT_FALSE(com.has_data());
  EXPECT_EQ(com.no_data_reason, "no run with a steady window");
  std::string notes;
  for (const auto& line : com.notes) notes += line + "\n";
  EXPECT_THAT(notes, HasSubstr("no steady window, not drawn: θ = 22° (not steady: decelerating);"));
  EXPECT_THAT(notes, HasSubstr("θ = 40° (not steady: accelerating)"));
  // The placeholder image carries the notes too.
  const std::string script = gnuplot_script(com, "p.dat", "p.png", PlotStyle{});
  EXPECT_THAT(script, HasSubstr("no data: no run with a steady window"));
  EXPECT_THAT(script, HasSubstr("(not steady: accelerating)"));
}

TEST(OscillationFigureTest, ManyRunsWithoutAWindowWrapIntoShortLines) {
  ReportData data;
  for (double theta = 20.0; theta <= 44.0; theta += 1.0) {
    data.series.push_back(run(theta, kMissing, kMissing, "not steady: accelerating"));
  }
  const auto sections = oscillation_figures(data, ReportOptions{});
  const Plot& com = panel(sections, "fig15b_centre_of_mass_time");
  ASSERT_GT(com.notes.size(), 1u);
  // 95 bytes, a few more for the multi-byte θ and °: the width of a 760 px panel's line.
  for (const auto& line : com.notes) EXPECT_LE(line.size(), 110u) << line;
}

}  // namespace
}  // namespace chuteflow::pipeline::report
