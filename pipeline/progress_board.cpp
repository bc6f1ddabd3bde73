#include "pipeline/progress_board.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>

namespace chuteflow::pipeline {

namespace {

constexpr std::size_t kLogTail = 4096;  // a progress line is < 200 characters

double seconds(ProgressBoard::Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

double StageProgress::fraction() const {
  return end_time > 0.0 ? std::clamp(sim_time / end_time, 0.0, 1.0) : 0.0;
}

double parse_duration(std::string_view text) {
  if (text.empty()) return -1.0;
  double total = 0.0;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t digits = i;
    while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) ++digits;
    if (digits == i || digits == text.size()) return -1.0;  // a number, then its unit
    const double value = std::stod(std::string(text.substr(i, digits - i)));
    switch (text[digits]) {
      case 'h':
        total += 3600.0 * value;
        break;
      case 'm':
        total += 60.0 * value;
        break;
      case 's':
        total += value;
        break;
      default:
        return -1.0;
    }
    i = digits + 1;
  }
  return total;
}

std::optional<StageProgress> parse_progress(std::string_view line) {
  const std::size_t at = line.rfind(" t=");
  if (at == std::string_view::npos) return std::nullopt;
  const std::string rest(line.substr(at + 3));
  StageProgress progress;
  char eta[32] = {};
  if (std::sscanf(rest.c_str(), "%lf/%lf %lf particle-steps/s ETA %31s", &progress.sim_time,
                  &progress.end_time, &progress.particle_steps_per_second, eta) != 4) {
    return std::nullopt;
  }
  const std::string_view eta_text(eta);
  progress.eta_seconds = parse_duration(eta_text);
  if (progress.eta_seconds < 0.0 && eta_text != "?") return std::nullopt;  // a cut-off line
  return progress;
}

std::string file_tail(const std::filesystem::path& file, std::size_t bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size <= 0) return {};
  const std::streamoff tail = std::min(size, static_cast<std::streamoff>(bytes));
  std::string text(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(text.data(), tail);
  return text;
}

std::optional<StageProgress> latest_progress(const std::filesystem::path& log) {
  const std::string text = file_tail(log, kLogTail);
  // Complete lines only: the last one may be half written.
  std::size_t end = text.find_last_of('\n');
  while (end != std::string::npos && end > 0) {
    const std::size_t begin = text.find_last_of('\n', end - 1);
    const std::size_t from = begin == std::string::npos ? 0 : begin + 1;
    if (auto progress = parse_progress(std::string_view(text).substr(from, end - from))) {
      return progress;
    }
    if (begin == std::string::npos) break;
    end = begin;
  }
  return std::nullopt;
}

std::string utc_stamp(std::chrono::system_clock::time_point when) {
  const std::time_t time = std::chrono::system_clock::to_time_t(when);
  std::tm utc{};
  gmtime_r(&time, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

ProgressBoard::ProgressBoard(std::ostream& out, ProgressBoardOptions options, Clock::time_point now)
    : out_(out), options_(std::move(options)), start_(now), last_lines_(now) {}

void ProgressBoard::add(std::size_t node, std::string title, std::filesystem::path log,
                        double weight) {
  Stage stage;
  stage.node = node;
  stage.title = std::move(title);
  stage.log = std::move(log);
  stage.weight = std::max(0.0, weight);
  stages_.push_back(std::move(stage));
}

ProgressBoard::Stage* ProgressBoard::find(std::size_t node) {
  const auto it =
      std::find_if(stages_.begin(), stages_.end(), [&](const Stage& s) { return s.node == node; });
  return it == stages_.end() ? nullptr : &*it;
}

void ProgressBoard::started(std::size_t node, Clock::time_point now) {
  if (Stage* stage = find(node)) {
    stage->running = true;
    stage->started = now;
  }
}

void ProgressBoard::finished(std::size_t node) {
  if (Stage* stage = find(node)) {
    stage->running = false;
    stage->done = true;
  }
}

void ProgressBoard::refresh(Clock::time_point now) {
  for (Stage& stage : stages_) {
    if (!stage.running) continue;
    auto progress = latest_progress(stage.log);
    if (!progress) continue;
    const bool same = stage.progress && stage.progress->sim_time == progress->sim_time;
    if (!same) stage.progress_seen = now;
    stage.progress = progress;
  }
}

std::string ProgressBoard::stage_line(const Stage& stage, Clock::time_point now) const {
  if (!stage.progress) {
    return (options_.terminal ? "  " : "") + stage.title + ": running " +
           format_duration(seconds(now - stage.started));
  }
  const StageProgress& p = *stage.progress;
  ProgressOptions options;
  options.label = stage.title;
  options.end_time = p.end_time;
  ProgressFigures figures;
  figures.fraction = p.fraction();
  figures.particle_steps_per_second = p.particle_steps_per_second;
  // The line is as old as the stage's reporting interval: its ETA has run down since.
  figures.eta_seconds = p.eta_seconds < 0.0
                            ? -1.0
                            : std::max(0.0, p.eta_seconds - seconds(now - stage.progress_seen));
  // Without its own bar (the workflow's line has one), so that it fits a terminal's width.
  return (options_.terminal ? "  " : "") + format_progress(options, p.sim_time, figures);
}

std::string ProgressBoard::workflow_line(Clock::time_point now) const {
  double total = 0.0;
  double done = 0.0;
  double rate = 0.0;
  double longest_eta = 0.0;  // the running stage that ends last: the workflow ends no earlier
  int finished = 0;
  int running = 0;
  for (const Stage& stage : stages_) {
    total += stage.weight;
    if (stage.done) {
      done += stage.weight;
      ++finished;
    } else if (stage.running) {
      ++running;
      if (!stage.progress) continue;
      done += stage.weight * stage.progress->fraction();
      rate += stage.progress->particle_steps_per_second;
      longest_eta =
          std::max(longest_eta, stage.progress->eta_seconds - seconds(now - stage.progress_seen));
    }
  }
  ProgressFigures figures;
  figures.fraction = total > 0.0 ? std::clamp(done / total, 0.0, 1.0) : 0.0;
  figures.particle_steps_per_second = rate;
  if (figures.fraction > 0.0 && figures.fraction < 1.0) {
    const double elapsed = seconds(now - start_);
    figures.eta_seconds =
        std::max(elapsed * (1.0 - figures.fraction) / figures.fraction, longest_eta);
  }
  std::string line = "workflow " + options_.workflow;
  if (options_.terminal) {
    const int width = 30;
    const int filled = static_cast<int>(std::lround(figures.fraction * width));
    line += " [" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
  }
  // The ETA before the rate: a line cut to the terminal's width loses the rate first.
  char text[200];
  std::snprintf(text, sizeof text,
                " %5.1f%%  ETA %s  %d of %zu stages done, %d running  %.3g particle-steps/s",
                100.0 * figures.fraction, format_duration(figures.eta_seconds).c_str(), finished,
                stages_.size(), running, figures.particle_steps_per_second);
  return line + text;
}

std::vector<std::string> ProgressBoard::lines(Clock::time_point now) const {
  std::vector<std::string> block;
  for (const Stage& stage : stages_) {
    if (stage.running) block.push_back(stage_line(stage, now));
  }
  block.push_back(workflow_line(now));
  return block;
}

void ProgressBoard::hide() {
  if (drawn_ == 0) return;
  // Up to the block's first line, then erase to the end of the screen.
  out_ << "\033[" << drawn_ << "A\033[J" << std::flush;
  drawn_ = 0;
}

void ProgressBoard::show(Clock::time_point now, std::chrono::system_clock::time_point wall) {
  const bool any_running =
      std::any_of(stages_.begin(), stages_.end(), [](const Stage& s) { return s.running; });
  if (!options_.terminal) {
    if (!any_running || now - last_lines_ < options_.line_interval) return;
    refresh(now);
    const std::string stamp = utc_stamp(wall);
    for (const std::string& line : lines(now)) out_ << stamp << " " << line << "\n";
    out_ << std::flush;
    last_lines_ = now;
    return;
  }
  hide();
  if (!any_running) return;
  refresh(now);
  for (const std::string& line : lines(now)) {
    // A wrapped line would break the count of lines to erase.
    const std::string shown =
        options_.columns > 1 && line.size() >= static_cast<std::size_t>(options_.columns)
            ? line.substr(0, static_cast<std::size_t>(options_.columns) - 1)
            : line;
    out_ << shown << "\n";
    ++drawn_;
  }
  out_ << std::flush;
}

}  // namespace chuteflow::pipeline
