// Progress figures and formats, driven by explicit clock values (nothing is timed); the runner's
// board reading them back from the stages' logs.
#include "pipeline/progress.h"
#include "pipeline/progress_board.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace chuteflow::pipeline {
namespace {

using ::testing::HasSubstr;

ProgressOptions options(bool terminal) {
  ProgressOptions o;
  o.label = "flow theta=26";
  o.end_time = 100.0;
  o.particle_count = 1000;
  o.terminal = terminal;
  return o;
}

TEST(Progress, FiguresFromTwoObservations) {
  // 25 time units and 10000 steps of 1000 particles in 10 s: 1e6 particle-steps/s, and the
  // remaining 75 time units at 2.5 per second take 30 s. Exact in binary floating point.
  const ProgressFigures f = progress_figures(options(false), 0.0, 0, 25.0, 10000, 10.0);
  EXPECT_DOUBLE_EQ(f.fraction, 0.25);
  EXPECT_DOUBLE_EQ(f.particle_steps_per_second, 1.0e6);
  EXPECT_DOUBLE_EQ(f.eta_seconds, 30.0);
}

TEST(Progress, ResumedRunCountsOnlyItsOwnSteps) {
  const ProgressFigures f = progress_figures(options(false), 50.0, 20000, 75.0, 30000, 10.0);
  EXPECT_DOUBLE_EQ(f.particle_steps_per_second, 1.0e6);
  EXPECT_DOUBLE_EQ(f.eta_seconds, 10.0);
}

TEST(Progress, DurationFormat) {
  EXPECT_EQ(format_duration(7.2), "7s");
  EXPECT_EQ(format_duration(125), "2m05s");
  EXPECT_EQ(format_duration(3720), "1h02m");
  EXPECT_EQ(format_duration(-1), "?");
}

TEST(Progress, TerminalRedrawsOneLineWithABar) {
  std::ostringstream out;
  const auto t0 = ProgressReporter::Clock::time_point{};
  ProgressReporter reporter(out, options(true), 0.0, 0, t0);
  reporter.update(50.0, 20000, t0 + std::chrono::seconds(10));
  reporter.finish(100.0, 40000, t0 + std::chrono::seconds(20));
  const std::string text = out.str();
  EXPECT_EQ(text.front(), '\r');
  EXPECT_THAT(text, HasSubstr("[###############...............]"));
  EXPECT_THAT(text, HasSubstr("t=50.0/100.0"));
  EXPECT_THAT(text, HasSubstr("2e+06 particle-steps/s"));
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
}

TEST(Progress, LogPrintsPlainLinesEveryInterval) {
  std::ostringstream out;
  const auto t0 = ProgressReporter::Clock::time_point{};
  ProgressReporter reporter(out, options(false), 0.0, 0, t0);
  reporter.update(1.0, 100, t0 + std::chrono::seconds(5));   // too early: nothing
  reporter.update(2.0, 200, t0 + std::chrono::seconds(11));  // a line
  reporter.update(3.0, 300, t0 + std::chrono::seconds(15));  // 4 s later: nothing
  reporter.update(4.0, 400, t0 + std::chrono::seconds(22));  // a line
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_EQ(text.find('#'), std::string::npos);
  EXPECT_THAT(text, HasSubstr("ETA"));
}

// What a stage writes to its log, the runner reads back: figures to print precision.
TEST(ProgressBoard, ReadsBackTheLineAStageWrites) {
  for (const bool terminal : {false, true}) {
    ProgressOptions o = options(terminal);
    o.label = "flow theta_deg=26";
    o.end_time = 500.0;
    const ProgressFigures figures{0.48, 1.95e6, 125.0};
    const auto read = parse_progress(format_progress(o, 240.0, figures));
    ASSERT_TRUE(read) << format_progress(o, 240.0, figures);
    EXPECT_EQ(read->sim_time, 240.0);
    EXPECT_EQ(read->end_time, 500.0);
    EXPECT_DOUBLE_EQ(read->fraction(), 0.48);
    EXPECT_EQ(read->particle_steps_per_second, 1.95e6);  // %.3g of 1.95e6
    EXPECT_EQ(read->eta_seconds, 125.0);
  }
  EXPECT_FALSE(parse_progress("flow: resuming from the checkpoint at t = 240"));
  EXPECT_FALSE(parse_progress("flow theta_deg=26  48.0% t=240.0/500.0  1.95e+06 particle-steps/s"));
}

TEST(ProgressBoard, DurationsReadBack) {
  for (const double s : {0.0, 7.0, 125.0, 3720.0}) {
    EXPECT_EQ(parse_duration(format_duration(s)), s);
  }
  EXPECT_EQ(parse_duration("?"), -1.0);
  EXPECT_EQ(parse_duration("2m0"), -1.0) << "a cut-off line";
  EXPECT_EQ(parse_duration("5x"), -1.0);
}

class ProgressBoardLogs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("chuteflow-progress-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path log(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  std::filesystem::path dir_;
};

// The last complete progress line counts: not a later message, not a half-written line.
TEST_F(ProgressBoardLogs, TheLatestCompleteLineOfALogCounts) {
  const auto path =
      log("flow.log",
          "flow: resuming\n"
          "flow theta_deg=26  10.0% t=50.0/500.0  2e+06 particle-steps/s  ETA 3m00s\n"
          "flow theta_deg=26  20.0% t=100.0/500.0  2.1e+06 particle-steps/s  ETA 2m40s\n"
          "flow theta_deg=26: target error of I not reached by t = 100\n"
          "flow theta_deg=26  30.0% t=150.0/50");
  const auto progress = latest_progress(path);
  ASSERT_TRUE(progress);
  EXPECT_EQ(progress->sim_time, 100.0);
  EXPECT_EQ(progress->eta_seconds, 160.0);
  EXPECT_FALSE(latest_progress(log("empty.log", "")));
  EXPECT_FALSE(latest_progress(dir_ / "missing.log"));
}

// Without a terminal: a block of lines stamped with UTC time once per interval, one per running
// stage and one for the workflow (its share weighted by the stages' CPU seconds).
TEST_F(ProgressBoardLogs, WithoutATerminalTimestampedLinesAtASteadyInterval) {
  std::ostringstream out;
  const auto t0 = ProgressBoard::Clock::time_point{};
  const auto wall = std::chrono::system_clock::from_time_t(1798000000);  // 2026-12-23 04:26:40
  ProgressBoard board(out, {"quick", false, std::chrono::seconds(30)}, t0);
  board.add(
      0, "flow theta_deg=24",
      log("a.log", "flow theta_deg=24  50.0% t=100.0/200.0  1e+06 particle-steps/s  ETA 30s\n"),
      100.0);
  board.add(
      1, "flow theta_deg=26",
      log("b.log", "flow theta_deg=26  25.0% t=50.0/200.0  2e+06 particle-steps/s  ETA 1m00s\n"),
      300.0);
  board.add(2, "fit mk", dir_ / "fit.log", 10.0);
  board.started(0, t0);
  board.started(1, t0);
  board.show(t0 + std::chrono::seconds(10), wall);
  EXPECT_EQ(out.str(), "") << "before the interval";
  board.show(t0 + std::chrono::seconds(31), wall);
  // Done: (100 x 0.5 + 300 x 0.25) / 410 = 30.5 %; ETA: 31 s x (1 - f) / f = 70.7 s, above the
  // longest stage's 60 s.
  EXPECT_EQ(out.str(),
            "2026-12-23T04:26:40Z flow theta_deg=24  50.0% t=100.0/200.0  1e+06 particle-steps/s  "
            "ETA 30s\n"
            "2026-12-23T04:26:40Z flow theta_deg=26  25.0% t=50.0/200.0  2e+06 particle-steps/s  "
            "ETA 1m00s\n"
            "2026-12-23T04:26:40Z workflow quick  30.5%  ETA 1m11s  0 of 3 stages done, "
            "2 running  3e+06 particle-steps/s\n");
  out.str("");
  board.finished(0);
  board.started(2, t0 + std::chrono::seconds(40));
  board.show(t0 + std::chrono::seconds(45), wall);
  EXPECT_EQ(out.str(), "") << "5 s after the last block";
  board.show(t0 + std::chrono::seconds(62), wall);
  const std::string text = out.str();
  EXPECT_THAT(text, HasSubstr("Z fit mk: running 22s\n"));
  // The line read at 31 s is 31 s old: its ETA has run down with it.
  EXPECT_THAT(text, HasSubstr("Z flow theta_deg=26  25.0% t=50.0/200.0  2e+06 particle-steps/s  "
                              "ETA 29s\n"));
  EXPECT_THAT(text, HasSubstr("Z workflow quick  42.7%  ETA 1m23s  1 of 3 stages done, 2 running"));
  EXPECT_EQ(text.find('\033'), std::string::npos);
}

// On a terminal: the block is redrawn in place; hide() erases it for an event line.
TEST_F(ProgressBoardLogs, OnATerminalTheBlockIsRedrawnInPlace) {
  std::ostringstream out;
  const auto t0 = ProgressBoard::Clock::time_point{};
  ProgressBoard board(out, {"quick", true, std::chrono::seconds(30), 40}, t0);
  board.add(
      0, "flow theta_deg=24",
      log("a.log", "flow theta_deg=24  50.0% t=100.0/200.0  1e+06 particle-steps/s  ETA 30s\n"),
      100.0);
  board.started(0, t0);
  board.show(t0 + std::chrono::seconds(1));
  const std::string first = out.str();
  EXPECT_EQ(std::count(first.begin(), first.end(), '\n'), 2);
  EXPECT_THAT(first, ::testing::StartsWith("  flow theta_deg=24  50.0% t=100.0/200."));
  EXPECT_THAT(first, HasSubstr("\nworkflow quick [###############........\n")) << "cut to 39";
  out.str("");
  board.hide();
  EXPECT_EQ(out.str(), "\033[2A\033[J");
  out.str("");
  board.hide();
  EXPECT_EQ(out.str(), "") << "nothing drawn, nothing to erase";
  board.finished(0);
  board.show(t0 + std::chrono::seconds(2));
  EXPECT_EQ(out.str(), "") << "nothing running: no block";
}

}  // namespace
}  // namespace chuteflow::pipeline
