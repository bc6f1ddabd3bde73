// The report drawn from synthetic data and from no data: every figure is a real, non-blank PNG;
// figures with data show coloured series, figures without say "no data"; the page shows them all.
#include "pipeline/report/report.h"
#include "pipeline/report/errors.h"
#include "pipeline/report/figures.h"
#include "pipeline/report/html_page.h"

#include "png_inspect.h"
#include "synthetic_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <string>

namespace chuteflow::pipeline::report {
namespace {

using testing::inspect_png;

// With CHUTEFLOW_REPORT_TEST_KEEP set, the reports are left in the temporary folder to be looked
// at.
bool keep_output() {
  return std::getenv("CHUTEFLOW_REPORT_TEST_KEEP") != nullptr;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("chuteflow-report-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::set<std::string> image_sources(const std::string& html) {
  std::set<std::string> sources;
  const std::regex img("<img src=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator();
       ++it) {
    sources.insert((*it)[1]);
  }
  return sources;
}

// Thresholds: a drawn 760x520 panel has axes, tick labels, a legend and antialiased text, so
// hundreds of colours and several per cent of non-white pixels; a blank or single-colour image
// has 1 colour and 0 %. A coloured series of a few hundred points or a line across the panel
// covers well over 100 clearly chromatic pixels, while the placeholder is drawn in greys only.
constexpr std::size_t kMinColours = 16;
constexpr double kMinInk = 0.01;
constexpr std::size_t kMinChromatic = 100;

// One report per fixture, drawn once per test process (ctest runs each test in its own).
class FullReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(fresh_dir("full"));
    const ReportOptions options;
    summary_ = new ReportSummary(write_report(testing::synthetic_report_data(), *dir_, options));
  }
  static void TearDownTestSuite() {
    if (!keep_output()) std::filesystem::remove_all(*dir_);
    delete summary_;
    delete dir_;
  }
  static std::filesystem::path* dir_;
  static ReportSummary* summary_;
};

class EmptyReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(fresh_dir("empty"));
    const ReportOptions options;
    summary_ = new ReportSummary(write_report(ReportData{}, *dir_, options));
  }
  static void TearDownTestSuite() {
    if (!keep_output()) std::filesystem::remove_all(*dir_);
    delete summary_;
    delete dir_;
  }
  static std::filesystem::path* dir_;
  static ReportSummary* summary_;
};

std::filesystem::path* FullReportTest::dir_ = nullptr;
ReportSummary* FullReportTest::summary_ = nullptr;
std::filesystem::path* EmptyReportTest::dir_ = nullptr;
ReportSummary* EmptyReportTest::summary_ = nullptr;

TEST_F(FullReportTest, WritesThePapersFigures) {
  std::set<std::string> sections;
  for (const auto& f : summary_->figures) sections.insert(f.section_id);
  for (const char* s : {"fig03", "fig04", "profiles_L40_low", "profiles_L40_high",
                        "profiles_L20_low", "profiles_L20_high", "fig13", "fig14", "fig15", "fig16",
                        "fig17", "fig18", "fig19", "accuracy"}) {
    EXPECT_TRUE(sections.count(s)) << s;
  }
  // 4 + 4 + 4 x 7 profiles + 4 + 2 + 2 + 2 + 3 + 3 + 4 + 5 panels.
  EXPECT_EQ(summary_->figures.size(), 61u);
}

TEST_F(FullReportTest, EveryFigureIsADrawnPng) {
  for (const auto& f : summary_->figures) {
    SCOPED_TRACE(f.file);
    EXPECT_TRUE(f.has_data) << f.no_data_reason;
    const auto facts = inspect_png(*dir_ / f.file);
    ASSERT_TRUE(facts.signature_ok);
    EXPECT_EQ(facts.ihdr_width, 760u);
    EXPECT_EQ(facts.ihdr_height, 520u);
    ASSERT_TRUE(facts.decoded) << facts.decode_error;
    EXPECT_GE(facts.distinct_colours, kMinColours);
    EXPECT_GE(facts.non_white_fraction, kMinInk);
    EXPECT_GE(facts.chromatic_pixels, kMinChromatic);
  }
}

TEST_F(EmptyReportTest, ListsThePapersPanelsWithoutDrawingThem) {
  // The same panels as a report with every kind of data, each with its reason and no PNG.
  std::set<std::string> expected, written;
  for (const auto& section : build_figures(testing::synthetic_report_data(), ReportOptions())) {
    for (const auto& panel : section.panels) expected.insert(panel.id);
  }
  for (const auto& f : summary_->figures) written.insert(f.id);
  EXPECT_EQ(written, expected);
  for (const auto& f : summary_->figures) {
    SCOPED_TRACE(f.id);
    EXPECT_FALSE(f.has_data);
    EXPECT_FALSE(f.no_data_reason.empty());
    EXPECT_TRUE(f.file.empty());
  }
  EXPECT_TRUE(std::filesystem::is_empty(*dir_ / kFigureFolder));
}

void expect_page_references_every_figure(const ReportSummary& summary) {
  const auto html = read_text(summary.html);
  std::set<std::string> expected;
  for (const auto& f : summary.figures) {
    if (f.has_data) expected.insert(f.file);
  }
  EXPECT_EQ(image_sources(html), expected);
}

TEST_F(FullReportTest, ThePageReferencesEveryFigure) {
  expect_page_references_every_figure(*summary_);
}
TEST_F(EmptyReportTest, ThePageReferencesEveryFigure) {
  expect_page_references_every_figure(*summary_);
}

TEST_F(EmptyReportTest, ThePageFoldsEachSectionWithoutDataIntoOneLine) {
  const auto html = read_text(summary_->html);
  for (const auto& f : summary_->figures) {
    EXPECT_NE(html.find(html_escape(f.no_data_reason)), std::string::npos) << f.no_data_reason;
  }
  std::set<std::string> sections;
  for (const auto& f : summary_->figures) sections.insert(f.section_id);
  std::size_t lines = 0;
  for (auto at = html.find("<li id=\""); at != std::string::npos; at = html.find("<li id=\"", at + 1))
    ++lines;
  EXPECT_EQ(lines, sections.size());
  EXPECT_THAT(html, ::testing::HasSubstr("Not in this catalog yet"));
  EXPECT_THAT(html, ::testing::HasSubstr("No runs in the catalog."));
  // The paper's parameters are listed even with nothing fitted.
  EXPECT_THAT(html, ::testing::HasSubstr("<td>not fitted</td><td>1.002</td>"));
}

TEST_F(FullReportTest, ThePageShowsFittedParametersBesideThePapers) {
  const auto html = read_text(summary_->html);
  // The synthetic fit is the paper's value times 1 + relative_error / 2, e.g. mu_s 0.383 -> 0.3887.
  EXPECT_THAT(html, ::testing::HasSubstr("<td>0.3887 ± 0.011</td><td>0.383</td>"));
  EXPECT_THAT(html, ::testing::HasSubstr("<td>-0.07995 ± 0.0039</td><td>-0.078</td>"));
}

TEST_F(FullReportTest, ThePageListsRunsWithStatusAndSpeed) {
  const auto html = read_text(summary_->html);
  EXPECT_THAT(html, ::testing::HasSubstr("status-failed"));
  EXPECT_THAT(html, ::testing::HasSubstr("<td>1.9e+06</td>"));
}

// The user's flows (the bulk table with the warnings) come before the paper's figures.
TEST_F(FullReportTest, TheUsersFlowsAndWarningsComeFirst) {
  const auto html = read_text(summary_->html);
  const auto flows = html.find("<section id=\"flows\">");
  const auto warnings = html.find("<h3>Warnings</h3>");
  const auto first_figure = html.find("<figure>");
  ASSERT_NE(flows, std::string::npos);
  ASSERT_NE(warnings, std::string::npos);
  EXPECT_LT(flows, first_figure);
  EXPECT_LT(warnings, first_figure);
  EXPECT_THAT(html, ::testing::HasSubstr("flow failed: interrupted"));
}

TEST(ReportOptionsTest, RejectsOutOfBoundsOptionsNamingTheField) {
  ReportOptions options;
  options.match_tolerance = 0.0;
  EXPECT_THROW(
      {
        try {
          options.validate();
        } catch (const ReportConfigError& e) {
          EXPECT_THAT(e.what(), ::testing::HasSubstr("report.match_tolerance"));
          throw;
        }
      },
      ReportConfigError);
  ReportOptions tiny;
  tiny.plot_style.width_px = 100;
  EXPECT_THROW(tiny.validate(), ReportConfigError);
}

TEST(ReportGnuplotTest, AMissingGnuplotIsATypedError) {
  ReportOptions options;
  options.gnuplot_executable = "chuteflow-no-such-gnuplot";
  const auto dir = fresh_dir("missing-gnuplot");
  EXPECT_THROW(write_report(testing::synthetic_report_data(), dir, options), GnuplotError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace chuteflow::pipeline::report
