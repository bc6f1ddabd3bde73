// A series of ProfileFrames as bytes, for the pipeline's artifact store.
//
// Layout (version 2), integers and IEEE doubles little-endian:
//   [0, 4)   magic "CFPF"
//   [4, 8)   u32 format version
//   [8, 12)  u32 CRC-32 (zlib) of every byte from offset 12 to the end
//   [12, 20) u64 size of the uncompressed payload
//   [20, 28) u64 frame count
//   [28, ..) the payload, zlib-compressed (bins above the layer are zeros and shrink to little):
//            per frame: time, box_x, box_z, theta_rad, bins.y_min, bins.width (f64),
//            bins.count (u64), particle_count (i64), total_volume, total_mass (f64), then per bin
//            volume, mass, momentum (3), velocity moment xx yy zz xy xz yz (6), contact moment
//            row-major (9), offset mass, offset square mass, offset momentum (3): 25 doubles.
//            Version 1 (read, not written) stops at the contact moment: 20 doubles, no offset
//            moments.
// Doubles are stored bit for bit, so a round trip is exact.
#pragma once

#include "dem/measure/profile_frame.h"

#include <cstdint>
#include <span>
#include <vector>

namespace chuteflow::pipeline::sample {

inline constexpr std::uint32_t kProfileCodecVersion = 2;

std::vector<std::uint8_t> encode_profile_frames(std::span<const dem::measure::ProfileFrame> frames);

/// Throws dem::SerializationError for a truncated or corrupt buffer (checksum), another format,
/// or a version outside 1..kProfileCodecVersion.
std::vector<dem::measure::ProfileFrame> decode_profile_frames(std::span<const std::uint8_t> bytes);

}  // namespace chuteflow::pipeline::sample
