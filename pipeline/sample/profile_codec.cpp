#include "pipeline/sample/profile_codec.h"

#include "dem/errors.h"

#include <zlib.h>

#include <array>
#include <bit>
#include <cstring>
#include <string>

namespace chuteflow::pipeline::sample {
namespace {

using dem::SerializationError;
using dem::measure::ProfileFrame;

constexpr std::array<std::uint8_t, 4> kMagic{'C', 'F', 'P', 'F'};
constexpr std::size_t kHeaderSize = 28;
constexpr std::size_t kChecksummedFrom = 12;
// Version 1 frames lack the offset moments (read as zeros: the fluctuation is then taken about
// the bin mean, pipeline/sample/profiles.h).
constexpr std::size_t kDoublesPerBinV1 = 20;
constexpr std::size_t kDoublesPerBin = 25;

class ByteWriter {
 public:
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  void put(std::uint64_t v, int count) {
    for (int i = 0; i < count; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::uint64_t u64() { return get(8); }
  double f64() { return std::bit_cast<double>(u64()); }
  std::size_t remaining() const { return bytes_.size() - offset_; }

 private:
  std::uint64_t get(int count) {
    if (remaining() < static_cast<std::size_t>(count)) {
      throw SerializationError("profile frames: buffer truncated at byte " +
                               std::to_string(offset_));
    }
    std::uint64_t v = 0;
    for (int i = 0; i < count; ++i) v |= static_cast<std::uint64_t>(bytes_[offset_++]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t offset_ = 0;
};

void write_frame(const ProfileFrame& f, ByteWriter& w) {
  for (double v : {f.time, f.box_x, f.box_z, f.theta_rad, f.bins.y_min, f.bins.width}) w.f64(v);
  w.u64(f.bins.count);
  w.u64(static_cast<std::uint64_t>(f.particle_count));
  w.f64(f.total_volume);
  w.f64(f.total_mass);
  for (std::size_t b = 0; b < f.bins.count; ++b) {
    const Eigen::Matrix3d& vv = f.velocity_moment[b];
    w.f64(f.volume[b]);
    w.f64(f.mass[b]);
    for (int a = 0; a < 3; ++a) w.f64(f.momentum[b](a));
    for (double v : {vv(0, 0), vv(1, 1), vv(2, 2), vv(0, 1), vv(0, 2), vv(1, 2)}) w.f64(v);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) w.f64(f.contact_moment[b](r, c));
    }
    w.f64(f.offset_mass[b]);
    w.f64(f.offset_square_mass[b]);
    for (int a = 0; a < 3; ++a) w.f64(f.offset_momentum[b](a));
  }
}

ProfileFrame read_frame(ByteReader& r, std::uint32_t version) {
  const std::size_t doubles_per_bin = version == 1 ? kDoublesPerBinV1 : kDoublesPerBin;
  ProfileFrame f;
  f.time = r.f64();
  f.box_x = r.f64();
  f.box_z = r.f64();
  f.theta_rad = r.f64();
  f.bins.y_min = r.f64();
  f.bins.width = r.f64();
  const std::uint64_t count = r.u64();
  f.particle_count = static_cast<std::int64_t>(r.u64());
  f.total_volume = r.f64();
  f.total_mass = r.f64();
  if (count > r.remaining() / (8 * doubles_per_bin)) {
    throw SerializationError("profile frames: bins.count = " + std::to_string(count) +
                             " exceeds the bytes left");
  }
  f.bins.count = count;
  f.volume.resize(count);
  f.mass.resize(count);
  f.momentum.resize(count);
  f.velocity_moment.resize(count);
  f.contact_moment.resize(count);
  f.offset_mass.assign(count, 0.0);
  f.offset_square_mass.assign(count, 0.0);
  f.offset_momentum.assign(count, Eigen::Vector3d::Zero());
  for (std::size_t b = 0; b < count; ++b) {
    f.volume[b] = r.f64();
    f.mass[b] = r.f64();
    for (int a = 0; a < 3; ++a) f.momentum[b](a) = r.f64();
    Eigen::Matrix3d& vv = f.velocity_moment[b];
    vv(0, 0) = r.f64();
    vv(1, 1) = r.f64();
    vv(2, 2) = r.f64();
    vv(0, 1) = vv(1, 0) = r.f64();
    vv(0, 2) = vv(2, 0) = r.f64();
    vv(1, 2) = vv(2, 1) = r.f64();
    for (int row = 0; row < 3; ++row) {
      for (int c = 0; c < 3; ++c) f.contact_moment[b](row, c) = r.f64();
    }
    if (version == 1) continue;
    f.offset_mass[b] = r.f64();
    f.offset_square_mass[b] = r.f64();
    for (int a = 0; a < 3; ++a) f.offset_momentum[b](a) = r.f64();
  }
  return f;
}

std::uint32_t crc_of(std::span<const std::uint8_t> bytes) {
  return static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), bytes.data(), static_cast<uInt>(bytes.size())));
}

}  // namespace

std::vector<std::uint8_t> encode_profile_frames(std::span<const ProfileFrame> frames) {
  ByteWriter payload;
  for (const ProfileFrame& frame : frames) write_frame(frame, payload);
  const std::vector<std::uint8_t>& raw = payload.bytes();
  uLongf compressed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> out(kHeaderSize + compressed_size);
  const int status = compress2(out.data() + kHeaderSize, &compressed_size, raw.data(),
                               static_cast<uLong>(raw.size()), Z_DEFAULT_COMPRESSION);
  if (status != Z_OK) {
    throw SerializationError("profile frames: zlib compress2 failed with status " +
                             std::to_string(status));
  }
  out.resize(kHeaderSize + compressed_size);
  ByteWriter header;
  for (std::uint8_t c : kMagic) header.bytes().push_back(c);
  header.u32(kProfileCodecVersion);
  header.u32(0);  // checksum, filled in below
  header.u64(raw.size());
  header.u64(frames.size());
  std::memcpy(out.data(), header.bytes().data(), kHeaderSize);
  const std::uint32_t crc = crc_of(std::span<const std::uint8_t>(out).subspan(kChecksummedFrom));
  for (std::size_t i = 0; i < 4; ++i) out[8 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  return out;
}

std::vector<ProfileFrame> decode_profile_frames(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kHeaderSize) {
    throw SerializationError("profile frames: " + std::to_string(bytes.size()) +
                             " bytes, shorter than the " + std::to_string(kHeaderSize) +
                             "-byte header");
  }
  if (!std::equal(kMagic.begin(), kMagic.end(), bytes.begin())) {
    throw SerializationError("profile frames: not a profile-frame buffer (magic is not CFPF)");
  }
  ByteReader header(bytes.subspan(4, kHeaderSize - 4));
  const std::uint32_t version = header.u32();
  if (version < 1 || version > kProfileCodecVersion) {
    throw SerializationError("profile frames: format version " + std::to_string(version) +
                             ", this build reads versions 1 to " +
                             std::to_string(kProfileCodecVersion));
  }
  const std::uint32_t stored_crc = header.u32();
  if (stored_crc != crc_of(bytes.subspan(kChecksummedFrom))) {
    throw SerializationError("profile frames: checksum mismatch (corrupt buffer)");
  }
  const std::uint64_t raw_size = header.u64();
  const std::uint64_t frame_count = header.u64();
  const auto compressed = bytes.subspan(kHeaderSize);
  // Deflate expands at most about 1032:1: a larger stated size is damage (found by fuzzing a
  // buffer whose checksum matches), and must not be allocated.
  if (raw_size > 1032 * static_cast<std::uint64_t>(compressed.size()) + 64) {
    throw SerializationError("profile frames: the header states " + std::to_string(raw_size) +
                             " bytes from " + std::to_string(compressed.size()) +
                             " compressed ones (corrupt buffer)");
  }
  std::vector<std::uint8_t> raw(raw_size);
  uLongf produced = static_cast<uLongf>(raw_size);
  const int status =
      uncompress(raw.data(), &produced, compressed.data(), static_cast<uLong>(compressed.size()));
  if (status != Z_OK || produced != raw_size) {
    throw SerializationError("profile frames: payload does not decompress (zlib status " +
                             std::to_string(status) + ")");
  }
  ByteReader reader(raw);
  std::vector<ProfileFrame> frames;
  if (frame_count > raw_size) {  // every frame takes bytes: a larger count is damage
    throw SerializationError("profile frames: " + std::to_string(frame_count) + " frames in " +
                             std::to_string(raw_size) + " bytes (corrupt buffer)");
  }
  frames.reserve(frame_count);
  for (std::uint64_t i = 0; i < frame_count; ++i) frames.push_back(read_frame(reader, version));
  if (reader.remaining() != 0) {
    throw SerializationError("profile frames: " + std::to_string(reader.remaining()) +
                             " bytes left after the last frame");
  }
  return frames;
}

}  // namespace chuteflow::pipeline::sample
