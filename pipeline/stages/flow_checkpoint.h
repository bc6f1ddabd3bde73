// The flow stage's checkpoint: the engine state and everything the flow has accumulated so far
// (time-series samples, measured profile frames), one CBOR document. A rerun after a kill
// resumes from it bit for bit.
#pragma once

#include "dem/drivers/flow.h"
#include "dem/measure/profile_kernel.h"
#include "dem/state.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace chuteflow::pipeline {

/// What a flow has accumulated; saved with each checkpoint.
struct FlowRecord {
  std::vector<dem::TimeSeriesSample> samples;
  std::vector<dem::measure::ProfileFrame> frames;
};

std::vector<std::byte> encode_checkpoint(const dem::State& state, const FlowRecord& record);

/// Throws dem::SerializationError, saying what is wrong, for any bytes that are not a
/// checkpoint of this format (truncated, damaged, another document).
std::pair<dem::State, FlowRecord> decode_checkpoint(std::span<const std::byte> bytes);

std::vector<std::byte> to_std_bytes(std::span<const std::uint8_t> bytes);

}  // namespace chuteflow::pipeline
