// The report stage's identity and its command line, on real catalog files: the accuracy study's
// points file is part of the report's key (a changed file makes the report stale, an unchanged
// one does not); `chuteflow report WORKFLOW --out DIR` writes the page and its figures into DIR,
// is up to date on a second call, refuses --out beside --request and names a missing catalog.
#include "pipeline/stages/report_stage.h"
#include "pipeline/errors.h"
#include "pipeline/report/report.h"
#include "pipeline/stages/stage_configs.h"

#include "db/catalog.h"
#include "tests/db/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

namespace chuteflow::pipeline {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

class ReportStageTest : public ::testing::Test {
 protected:
  db::testing::ScratchDirectory scratch_{"report-stage"};
  const std::filesystem::path& dir_ = scratch_.path();
};

// A report with no inputs: its key is its config (with the points file's hash) and the engine.
StageRequest report_request(const nlohmann::json& accuracy_points) {
  StageRequest request;
  request.stage = StageKind::report;
  request.label = "t";
  request.config = {{"workflow", "t"}, {"output", "report/t"}};
  if (!accuracy_points.is_null()) request.config["accuracy_points"] = accuracy_points;
  return request;
}

Resolution resolve(db::Catalog& catalog, const StageRequest& request) {
  CatalogStack stack(catalog);
  Resolver resolver = make_resolver(stack);
  return resolver.resolve(request);
}

constexpr const char* kPoints =
    R"([{"quantity": "I", "configuration": "dt-0.01", "cost_s": 10, "relative_error": 0.01}])";
constexpr const char* kOtherPoints =
    R"([{"quantity": "I", "configuration": "dt-0.02", "cost_s": 6, "relative_error": 0.03}])";

TEST_F(ReportStageTest, TheAccuracyPointsFileIsPartOfTheKey) {
  db::Catalog catalog = db::Catalog::open(dir_ / "catalog.db");
  const auto points = dir_ / "accuracy_points.json";
  write_text(points, kPoints);
  const StageRequest request = report_request(points.string());
  const Resolution first = resolve(catalog, request);
  ASSERT_EQ(first.state, ResolutionState::kToRun) << first.reason;
  catalog.commit_stage(catalog.begin_execution(first.key), db::StageOutputs{});
  EXPECT_EQ(resolve(catalog, request).state, ResolutionState::kUpToDate);

  // The same bytes written again (a new modification time): still up to date.
  std::filesystem::remove(points);
  write_text(points, kPoints);
  EXPECT_EQ(resolve(catalog, request).state, ResolutionState::kUpToDate);

  // Other points: stale, and the plan says what changed.
  write_text(points, kOtherPoints);
  const Resolution changed = resolve(catalog, request);
  EXPECT_EQ(changed.state, ResolutionState::kToRun);
  EXPECT_NE(changed.key_hash, first.key_hash);
  EXPECT_THAT(changed.reason, HasSubstr("accuracy_points_sha256"));

  // The key is the content, not the file: the first points again are the recorded report.
  write_text(points, kPoints);
  EXPECT_EQ(resolve(catalog, request).key_hash, first.key_hash);

  // Without the file the report has no speed-accuracy chart: another report.
  std::filesystem::remove(points);
  EXPECT_EQ(resolve(catalog, request).state, ResolutionState::kToRun);
  // The page's format is part of the key too: a report drawn by older code is redrawn.
  EXPECT_EQ(canonical_report_config(request.config).at("report_format"), report::kReportFormat);
}

TEST_F(ReportStageTest, ABadAccuracyPointsSettingNamesTheField) {
  try {
    canonical_report_config(report_request(5).config);
    FAIL() << "accuracy_points = 5 was accepted";
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("report.accuracy_points = 5"));
  }
  // A folder where the file should be cannot be read.
  EXPECT_THROW(canonical_report_config(report_request(dir_.string()).config), InputError);
  // Without the setting the report reads the study's default results file.
  EXPECT_EQ(accuracy_points_path(report_request(nullptr).config),
            std::filesystem::path(kDefaultAccuracyPoints));
}

// The command line, run in dir_ as a user would from the repository root.
class ReportCommandTest : public ReportStageTest {
 protected:
  struct Outcome {
    int exit_code = -1;
    std::string output;
  };

  Outcome chuteflow_report(const std::string& arguments) {
    const auto log = dir_ / "log.txt";
    const std::string command = "cd '" + dir_.string() +
                                "' && " CHUTEFLOW_BIN_DIR "/chuteflow report " + arguments +
                                " > '" + log.string() + "' 2>&1";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(log)};
  }

  void SetUp() override {
    ReportStageTest::SetUp();
    // Only the settle stage: the report has no inputs and draws the (empty) catalog at once.
    write_text(dir_ / "w.json", R"({"name": "w", "scene": {"particle_count": 200},
      "flow": {"theta_deg": 26, "duration": 5}, "studies": [{"vary": {"flow.theta_deg": [26]}}],
      "stages": ["settle"]})");
    db::Catalog::open(dir_ / "catalog.db");
  }
};

TEST_F(ReportCommandTest, WritesThePageAndItsFiguresIntoOut) {
  const Outcome first = chuteflow_report("w.json --catalog catalog.db --out chosen");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_THAT(first.output, HasSubstr("wrote chosen/index.html"));
  const std::string html = read_text(dir_ / "chosen" / "index.html");
  ASSERT_FALSE(html.empty());
  // Every figure the page shows is a PNG in DIR/figures; an empty catalog draws none, and lists
  // the paper's panels as lines saying what would fill them.
  const std::regex img("<img src=\"(figures/[^\"]+\\.png)\"");
  std::size_t images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator();
       ++it, ++images) {
    const std::string png = read_text(dir_ / "chosen" / (*it)[1].str());
    ASSERT_GE(png.size(), 8u) << (*it)[1];
    EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n") << (*it)[1];
  }
  EXPECT_EQ(images, 0u);
  EXPECT_THAT(html, HasSubstr("Not in this catalog yet"));
  EXPECT_THAT(first.output, HasSubstr("(0 figures, "));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "report")) << "--out replaces report.output";

  const Outcome again = chuteflow_report("w.json --catalog catalog.db --out chosen");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("up to date (chosen/index.html)"));

  // The catalog holds the report but the folder is gone: it is drawn again, not skipped.
  std::filesystem::remove_all(dir_ / "chosen");
  const Outcome redrawn = chuteflow_report("w.json --catalog catalog.db --out chosen");
  ASSERT_EQ(redrawn.exit_code, 0) << redrawn.output;
  EXPECT_THAT(redrawn.output, HasSubstr("chosen/index.html was missing, redrawn"));
  EXPECT_THAT(redrawn.output, HasSubstr("(0 figures, "));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "chosen" / "index.html"));
}

TEST_F(ReportCommandTest, TheStudysDefaultPointsFileMakesTheReportStale) {
  ASSERT_EQ(chuteflow_report("w.json --catalog catalog.db --out r").exit_code, 0);
  // The accuracy study writes its results where the report looks by default.
  write_text(dir_ / kDefaultAccuracyPoints, kPoints);
  const Outcome stale = chuteflow_report("w.json --catalog catalog.db --out r");
  ASSERT_EQ(stale.exit_code, 0) << stale.output;
  EXPECT_THAT(stale.output, HasSubstr("wrote r/index.html"));
  EXPECT_THAT(read_text(dir_ / "r" / "index.html"), HasSubstr("dt-0.01"));
  const Outcome unchanged = chuteflow_report("w.json --catalog catalog.db --out r");
  EXPECT_THAT(unchanged.output, HasSubstr("up to date"));
}

TEST_F(ReportCommandTest, RefusesOutWithARequestAndNamesAMissingCatalog) {
  write_text(dir_ / "request.json", "{}");
  const Outcome both = chuteflow_report("--request request.json --out elsewhere");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_THAT(both.output, HasSubstr("--out elsewhere"));
  EXPECT_THAT(both.output, HasSubstr("--request"));

  const Outcome missing = chuteflow_report("w.json --catalog nowhere/c.db --out r");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("--catalog nowhere/c.db: no catalog there"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "r")) << "nothing is written without a catalog";
  EXPECT_THAT(missing.output, Not(HasSubstr("wrote")));
}

}  // namespace
}  // namespace chuteflow::pipeline
