// A flow that stops as soon as its bulk inertial number is known well enough, instead of after a
// fixed time.
//
// Every `check_interval` of simulated time (at a profile frame) the recording so far is analysed
// by the sample stage's own rule (pipeline/sample/analyze.h: steady state from KE(t), bulk region,
// block errors over ceil(5 tau) frames). The flow stops when the run is steady, has rheology rows,
// and the block standard error of bulk I is below `relative_error` x I. The stop goes through the
// engine's FlowCallbacks::stop_requested, so the stopped flow returns its state at that step.
// ConvergenceMonitor is the rule alone, for callers with their own callbacks (the flow stage).
#pragma once

#include "dem/measure/bin_spec.h"
#include "dem/scene.h"
#include "dem/state.h"
#include "pipeline/accuracy/flow_recorder.h"
#include "pipeline/sample/sample_config.h"
#include "pipeline/sample/sample_result.h"
#include "pipeline/sample/time_series.h"

#include <span>

namespace chuteflow::pipeline::accuracy {

struct ConvergenceTarget {
  double relative_error = 0.02;  ///< block standard error of bulk I over bulk I
  double check_interval = 10.0;  ///< simulated time between analyses, in sqrt(d/g)
  double first_check = 30.0;     ///< no analysis before this time (the start-up transient)
  /// Independent blocks the steady window must hold: an error bar from two or three blocks is
  /// itself so uncertain that a rule stopping at the first small one stops on a lucky estimate
  /// (the study saw 0.14 % from 2 blocks where the reference's 5 gave 2.3 %).
  std::size_t min_blocks = 5;
  /// Throws pipeline::InputError naming the field and the bound.
  void validate() const;
};

/// The stop rule: fed the recording at each frame, says when the target is met.
class ConvergenceMonitor {
 public:
  /// Throws pipeline::InputError for an invalid target.
  ConvergenceMonitor(ConvergenceTarget target, sample::SampleConfig sample_config);

  /// Analyses the recording so far if a check is due at `time` (a frame's time); true once the
  /// target is met (and from then on).
  bool check(const sample::TimeSeries& series, std::span<const dem::measure::ProfileFrame> frames,
             double time);

  bool reached() const { return reached_; }
  int analyses() const { return analyses_; }
  /// The latest analysis (empty before the first one that had enough data).
  const sample::SampleResult& last_result() const { return last_; }
  const ConvergenceTarget& target() const { return target_; }

 private:
  ConvergenceTarget target_;
  sample::SampleConfig sample_config_;
  double next_check_;
  int analyses_ = 0;
  bool reached_ = false;
  sample::SampleResult last_;
};

struct ConvergedFlow {
  bool reached = false;    ///< false: config.duration ran out first
  double stop_time = 0.0;  ///< time of the last recorded frame
  int analyses = 0;        ///< how many times the recording was analysed
  FlowRecording recording;
  sample::SampleResult result;  ///< the analysis of the whole recording at the stop
  dem::State end_state;         ///< the engine state at the stop
};

/// Runs dem::flow from a settled state for at most config.duration, stopping early at the target.
/// Throws what dem::flow throws (ConfigError, UnstableError) and sample::DataError if even the
/// full recording cannot be analysed.
ConvergedFlow run_flow_to_target(dem::State settled, const dem::FlowConfig& config,
                                 const ConvergenceTarget& target,
                                 const sample::SampleConfig& sample_config,
                                 const dem::measure::BinSpec& bins);

/// Whether a result meets the target: steady, rheology rows, at least `min_blocks` blocks, and
/// error(I) <= target I.
bool meets_target(const sample::SampleResult& result, double relative_error,
                  std::size_t min_blocks = ConvergenceTarget{}.min_blocks);

}  // namespace chuteflow::pipeline::accuracy
