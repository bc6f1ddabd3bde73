#include "pipeline/report/figures.h"
#include "pipeline/report/plot.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace chuteflow::pipeline::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const double kNaN = std::nan("");

TEST(PlotTest, QuotesStringsForGnuplot) {
  EXPECT_EQ(gnuplot_quote("it's"), "'it''s'");
}

TEST(PlotTest, APlotWithoutFinitePointsIsAPlaceholder) {
  Plot plot;
  plot.title = "Pressure";
  plot.no_data_reason = "no profiles for 40d layers";
  plot.series.push_back({"all NaN", SeriesStyle::kPoints, 0, 7, {{kNaN, 1.0}, {2.0, kNaN}}});
  EXPECT_FALSE(plot.has_data());
  const auto script = gnuplot_script(plot, "p.dat", "p.png", PlotStyle{});
  EXPECT_THAT(script, HasSubstr("'no data: no profiles for 40d layers'"));
  EXPECT_THAT(script, HasSubstr("set output 'p.png'"));
  EXPECT_THAT(script, Not(HasSubstr("p.dat")));
}

TEST(PlotTest, SkipsEmptySeriesAndDrawsBandsFirst) {
  Plot plot;
  plot.series.push_back({"points", SeriesStyle::kPoints, 0, 7, {{1.0, 2.0}, {3.0, kNaN}}});
  plot.series.push_back({"empty", SeriesStyle::kLines, 1, 7, {{}, {}}});
  plot.series.push_back({"band", SeriesStyle::kBand, 2, 7, {{1.0, 2.0}, {0.5, 0.6}, {0.7, 0.8}}});
  ASSERT_TRUE(plot.has_data());
  // Two written blocks; a row whose value is missing is NaN whole, so that its x does not widen
  // the autoscaled range.
  EXPECT_EQ(gnuplot_data(plot), "1 3\nNaN NaN\n\n\n1 0.5 0.7\n2 0.6 0.8\n\n\n");
  const auto script = gnuplot_script(plot, "p.dat", "p.png", PlotStyle{});
  EXPECT_THAT(script, Not(HasSubstr("empty")));
  const auto band = script.find("index 1 using 1:2:3 with filledcurves");
  const auto points = script.find("index 0 using 1:2 with points");
  ASSERT_NE(band, std::string::npos);
  ASSERT_NE(points, std::string::npos);
  EXPECT_LT(band, points);
  EXPECT_THAT(script, HasSubstr("plot 'p.dat' index 1"));
}

TEST(PlotTest, PadsOnlyTheAxesThatAskForAMargin) {
  // Symbols against theta stand off the frame; a spectrum's amplitude axis must not grow below 0.
  Plot plot;
  plot.series.push_back({"points", SeriesStyle::kPoints, 0, 7, {{24.0, 28.0}, {1.0, 2.0}}});
  plot.x.margin = true;
  EXPECT_THAT(gnuplot_script(plot, "p.dat", "p.png", PlotStyle{}),
              HasSubstr("set offsets graph 0.04, graph 0.04, 0, 0\n"));
  plot.x.margin = false;
  EXPECT_THAT(gnuplot_script(plot, "p.dat", "p.png", PlotStyle{}),
              HasSubstr("set offsets 0, 0, 0, 0\n"));
}

TEST(PlotTest, AFlatXRangeIsWidenedSoThatTickLabelsDoNotCollide) {
  // One run at I = 0.2 (the quickstart with one steady angle): autoscaled, gnuplot would tick
  // 0.2000, 0.2005, ... into each other. +-5 % of 0.2 instead; a row with a missing value
  // (x = 5) is not drawn and must not count.
  Plot plot;
  plot.series.push_back({"DEM", SeriesStyle::kPoints, 0, 7, {{0.2, 5.0}, {0.47, kNaN}}});
  EXPECT_THAT(gnuplot_script(plot, "p.dat", "p.png", PlotStyle{}),
              HasSubstr("set xrange [0.19:0.21]\n"));
  // A spread-out x keeps gnuplot's autoscale.
  plot.series.push_back({"more", SeriesStyle::kPoints, 1, 7, {{0.4}, {0.56}}});
  EXPECT_THAT(gnuplot_script(plot, "p.dat", "p.png", PlotStyle{}),
              HasSubstr("set xrange [*:*]\n"));
}

// A point's label is the data file's last column, drawn by a labels clause on the same block.
TEST(PlotTest, PointsCarryTheirLabels) {
  Plot plot;
  plot.series.push_back(
      {"runs", SeriesStyle::kPoints, 0, 7, {{1.0, 2.0}, {3.0, 4.0}}, {"dt-0.04", "a \"b\""}});
  EXPECT_EQ(gnuplot_data(plot), "1 3 \"dt-0.04\"\n2 4 \"a b\"\n\n\n");
  EXPECT_THAT(gnuplot_script(plot, "p.dat", "p.png", PlotStyle{}),
              HasSubstr("'' index 0 using 1:2:3 with labels left"));
}

// The speed-accuracy chart labels each configuration's point with its setting.
TEST(PlotTest, TheAccuracyChartLabelsEachPointWithItsSetting) {
  ReportData data;
  data.accuracy = {{"I", "box-10.0 (1/3 seeds)", 100.0, 0.05, 1.0},
                   {"I", "E-10000000.0", 50.0, 0.2, 5.0},
                   {"phi", "dt-0.04", 10.0, 0.01, 1.0}};
  const FigureSection section = accuracy_figures(data, ReportOptions{});
  const Plot& plot = section.panels.at(0).plot;  // I
  ASSERT_EQ(plot.series.size(), 3u);
  EXPECT_EQ(plot.series[1].labels, (std::vector<std::string>{"box-10"}));    // within error
  EXPECT_EQ(plot.series[2].labels, (std::vector<std::string>{"E-1e+07"}));  // outside
}

}  // namespace
}  // namespace chuteflow::pipeline::report
