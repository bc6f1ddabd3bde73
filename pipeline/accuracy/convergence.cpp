#include "pipeline/accuracy/convergence.h"

#include "dem/drivers/flow.h"
#include "pipeline/errors.h"
#include "pipeline/sample/analyze.h"
#include "pipeline/sample/errors.h"

#include <cmath>
#include <utility>

namespace chuteflow::pipeline::accuracy {

void ConvergenceTarget::validate() const {
  sample::require_config(relative_error > 0.0 && relative_error < 1.0, "convergence.relative_error",
                         relative_error, "must satisfy 0 < e < 1");
  sample::require_config(check_interval > 0.0 && std::isfinite(check_interval),
                         "convergence.check_interval", check_interval, "must be > 0");
  sample::require_config(first_check >= 0.0 && std::isfinite(first_check),
                         "convergence.first_check", first_check, "must be >= 0");
  sample::require_config(min_blocks >= 2, "convergence.min_blocks", static_cast<double>(min_blocks),
                         "must be >= 2");
}

bool meets_target(const sample::SampleResult& result, double relative_error,
                  std::size_t min_blocks) {
  const sample::Estimate& inertial = result.bulk_averages.inertial_number;
  return result.steady.verdict == sample::FlowVerdict::steady && result.rheology_valid &&
         result.block_count >= min_blocks && std::isfinite(inertial.value) &&
         std::isfinite(inertial.error) && inertial.value > 0.0 &&
         inertial.error <= relative_error * inertial.value;
}

ConvergenceMonitor::ConvergenceMonitor(ConvergenceTarget target, sample::SampleConfig sample_config)
    : target_(target), sample_config_(std::move(sample_config)), next_check_(target.first_check) {
  target_.validate();
}

bool ConvergenceMonitor::check(const sample::TimeSeries& series,
                               std::span<const dem::measure::ProfileFrame> frames, double time) {
  if (reached_ || time + 1e-9 < next_check_) return reached_;
  next_check_ = time + target_.check_interval;
  ++analyses_;
  try {
    last_ = sample::analyze(series, frames, sample_config_);
  } catch (const sample::DataError&) {
    return false;  // too few samples or frames for the statistics yet
  }
  reached_ = meets_target(last_, target_.relative_error, target_.min_blocks);
  return reached_;
}

ConvergedFlow run_flow_to_target(dem::State settled, const dem::FlowConfig& config,
                                 const ConvergenceTarget& target,
                                 const sample::SampleConfig& sample_config,
                                 const dem::measure::BinSpec& bins) {
  ConvergenceMonitor monitor(target, sample_config);
  ConvergedFlow out;
  dem::FlowCallbacks callbacks = recording_callbacks(out.recording, bins);
  const auto record_frame = callbacks.on_frame;
  callbacks.on_frame = [&](const dem::ParticleFrame& frame) {
    record_frame(frame);
    monitor.check(out.recording.series, out.recording.frames, frame.time);
  };
  callbacks.stop_requested = [&] { return monitor.reached(); };
  out.end_state = dem::flow(std::move(settled), config, callbacks);
  out.reached = monitor.reached();
  out.analyses = monitor.analyses();
  out.result = out.reached
                   ? monitor.last_result()
                   : sample::analyze(out.recording.series, out.recording.frames, sample_config);
  out.stop_time = out.recording.frames.empty() ? 0.0 : out.recording.frames.back().time;
  return out;
}

}  // namespace chuteflow::pipeline::accuracy
