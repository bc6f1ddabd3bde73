// libFuzzer target: the artifact decoders a stage runs on what it reads from the store, the
// engine state (dem/serialization.h) and the profile frames (pipeline/sample/profile_codec.h).
// Any bytes either decode or throw dem::SerializationError.
//
// The first byte picks the decoder and whether the buffer's checksum is first made to match
// (odd/even: state/frames; 0-1 as given, 2-3 with a matching checksum). Without that, nearly
// every mutation stops at the checksum and the fuzzer never reaches the decoding behind it: a
// damaged file is caught there, but a crafted one passes it.
#include "pipeline/sample/profile_codec.h"

#include "dem/errors.h"
#include "dem/serialization.h"

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace {

// The layouts of dem/serialization.cpp and pipeline/sample/profile_codec.cpp.
constexpr std::size_t kStateHeader = 20;      // magic[8], version u32, payload size u64
constexpr std::size_t kFramesHeader = 28;     // magic[4], version u32, crc32 u32, sizes u64 x2
constexpr std::size_t kFramesCrcFrom = 12;

void match_state_checksum(std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < kStateHeader + 8) return;
  const std::uint64_t size = bytes.size() - kStateHeader - 8;
  std::memcpy(bytes.data() + 12, &size, sizeof(size));
  std::uint64_t hash = 0xcbf29ce484222325ULL;  // FNV-1a, as the engine writes it
  for (std::size_t i = kStateHeader; i < kStateHeader + size; ++i) {
    hash ^= bytes[i];
    hash *= 0x100000001b3ULL;
  }
  std::memcpy(bytes.data() + kStateHeader + size, &hash, sizeof(hash));
}

void match_frames_checksum(std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < kFramesHeader) return;
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), bytes.data() + kFramesCrcFrom,
                          static_cast<uInt>(bytes.size() - kFramesCrcFrom));
  for (std::size_t i = 0; i < 4; ++i) bytes[8 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0] % 4;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  try {
    if (mode % 2 == 0) {
      if (mode == 2) match_state_checksum(bytes);
      chuteflow::dem::deserialize(std::as_bytes(std::span(bytes)));
    } else {
      if (mode == 3) match_frames_checksum(bytes);
      chuteflow::pipeline::sample::decode_profile_frames(bytes);
    }
  } catch (const chuteflow::dem::SerializationError&) {
  }
  return 0;
}
