// The runner's view of a workflow while it runs: each running stage's progress (simulated time
// over its target, particle-steps/s, ETA) and the whole workflow's share done and ETA.
//
// The stages already report their progress: run by the runner, their output is a log file, where
// ProgressReporter writes a plain line every ~10 s (progress.h). The board reads the last such
// line of each running stage's log; it needs no channel of its own, and works the same for stages
// run side by side. On a terminal it redraws a block of lines under the runner's event lines (the
// runner hides it before printing an event); elsewhere it writes timestamped lines at a steady
// interval.
//
// The workflow's share done weighs each stage by its CPU time from the cost model (settle and
// flow; the other stages take seconds and count kQuickStageSeconds); its ETA is the elapsed wall
// time scaled by what remains of that share.
#pragma once

#include "pipeline/progress.h"

#include <chrono>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::pipeline {

/// The weight of a stage that runs no simulation (sample, fit, predict, report: seconds, beside
/// the minutes to hours of a flow), in CPU seconds.
inline constexpr double kQuickStageSeconds = 1.0;

/// What a stage's last progress line says (format_progress's figures, read back).
struct StageProgress {
  double sim_time = 0.0;
  double end_time = 0.0;
  double particle_steps_per_second = 0.0;
  double eta_seconds = -1.0;  // < 0: not yet known
  double fraction() const;
};

/// The figures of one line written by format_progress ("... 48.0% t=240.0/500.0  1.95e+06
/// particle-steps/s  ETA 2m05s"); none for any other line.
std::optional<StageProgress> parse_progress(std::string_view line);

/// The last `bytes` of a file (all of a shorter one); empty when it cannot be read.
std::string file_tail(const std::filesystem::path& file, std::size_t bytes);

/// The last progress line in the tail of a log file; none when it has none (yet) or is unreadable.
std::optional<StageProgress> latest_progress(const std::filesystem::path& log);

/// format_duration read back ("1h02m", "2m05s", "7s"); -1 for "?" or anything else.
double parse_duration(std::string_view text);

/// "2026-12-22T12:30:05Z": a line's time stamp, UTC.
std::string utc_stamp(std::chrono::system_clock::time_point when);

struct ProgressBoardOptions {
  std::string workflow;  // its name
  bool terminal = false;
  std::chrono::milliseconds line_interval{30000};  // no terminal: a block of lines this often
  int columns = 0;  // terminal: its width, lines are cut to it (0: not cut)
};

class ProgressBoard {
 public:
  using Clock = std::chrono::steady_clock;

  ProgressBoard(std::ostream& out, ProgressBoardOptions options,
                Clock::time_point now = Clock::now());

  /// A stage of the workflow that is to run, its log and its weight (CPU seconds).
  void add(std::size_t node, std::string title, std::filesystem::path log, double weight);
  void started(std::size_t node, Clock::time_point now = Clock::now());
  void finished(std::size_t node);

  /// Terminal: erases the drawn block, so that an event line can be printed in its place.
  void hide();
  /// Reads the running stages' logs; terminal: redraws the block; elsewhere: prints the lines
  /// when the interval has passed since the last ones.
  void show(Clock::time_point now = Clock::now(),
            std::chrono::system_clock::time_point wall = std::chrono::system_clock::now());

  /// The lines of the block at `now`: one per running stage, then the workflow's.
  std::vector<std::string> lines(Clock::time_point now) const;

 private:
  struct Stage {
    std::size_t node = 0;
    std::string title;
    std::filesystem::path log;
    double weight = 0.0;
    bool running = false;
    bool done = false;
    Clock::time_point started;
    std::optional<StageProgress> progress;
    Clock::time_point progress_seen;  // when this line was first read
  };
  Stage* find(std::size_t node);
  void refresh(Clock::time_point now);
  std::string stage_line(const Stage& stage, Clock::time_point now) const;
  std::string workflow_line(Clock::time_point now) const;

  std::ostream& out_;
  ProgressBoardOptions options_;
  Clock::time_point start_;
  Clock::time_point last_lines_;
  std::vector<Stage> stages_;
  int drawn_ = 0;  // terminal: lines of the block on screen
};

}  // namespace chuteflow::pipeline
