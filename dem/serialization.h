// State to bytes and back, for checkpoints and settled beds (the pipeline writes the bytes).
//
// Format (little-endian): magic "CHUTEDEM", u32 format version, u64 payload length, payload,
// u64 FNV-1a checksum of the payload. The payload holds the canonical scene JSON and every
// field of State. A truncated buffer, a wrong magic, an unknown version or a checksum mismatch
// throws SerializationError.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "dem/state.h"

namespace chuteflow::dem {

/// The version written; every version from 1 up is read (what a version lacks stays at its
/// default: version 1 has no impact speeds and no contact figures, version 2 no time-step
/// history).
inline constexpr std::uint32_t kStateFormatVersion = 3;

std::vector<std::byte> serialize(const State& state);
State deserialize(std::span<const std::byte> bytes);

}  // namespace chuteflow::dem
