// ProfileFrame series to bytes and back: exact round trip, rejection of damaged buffers.
#include "pipeline/sample/profile_codec.h"
#include "dem/errors.h"
#include "dem/measure/profile_kernel.h"
#include "random_series.h"

#include <gtest/gtest.h>

namespace chuteflow::pipeline::sample {
namespace {

using dem::measure::BinSpec;
using dem::measure::ProfileFrame;

std::vector<ProfileFrame> random_frames(std::size_t count, std::size_t bins) {
  dem::PortableRng rng(31);
  std::vector<ProfileFrame> frames;
  for (std::size_t f = 0; f < count; ++f) {
    dem::ParticleFrame frame;
    frame.time = 10.0 + 0.5 * static_cast<double>(f);
    frame.box_x = frame.box_z = 3.0;
    frame.theta_rad = 0.5;
    for (int i = 0; i < 30; ++i) {
      frame.position.emplace_back(rng.uniform(0, 3), rng.uniform(0.5, 4.0), rng.uniform(0, 3));
      frame.velocity.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      frame.radius.push_back(rng.uniform(0.45, 0.55));
      frame.mass.push_back(1.0);
      if (i > 0) {
        frame.contacts.push_back({.i = i,
                                  .partner = i - 1,
                                  .branch = frame.position[static_cast<std::size_t>(i)] -
                                            frame.position[static_cast<std::size_t>(i - 1)],
                                  .force_on_i = {rng.uniform(-1, 1), rng.uniform(0, 2), 0.1}});
      }
    }
    frame.angular_velocity.assign(frame.position.size(), Eigen::Vector3d::Zero());
    frames.push_back(
        dem::measure::measure_profile(frame, BinSpec{.y_min = 0.0, .width = 0.5, .count = bins}));
  }
  return frames;
}

void expect_identical(const ProfileFrame& a, const ProfileFrame& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.box_x, b.box_x);
  EXPECT_EQ(a.box_z, b.box_z);
  EXPECT_EQ(a.theta_rad, b.theta_rad);
  EXPECT_EQ(a.bins, b.bins);
  EXPECT_EQ(a.particle_count, b.particle_count);
  EXPECT_EQ(a.total_volume, b.total_volume);
  EXPECT_EQ(a.total_mass, b.total_mass);
  EXPECT_EQ(a.volume, b.volume);
  EXPECT_EQ(a.mass, b.mass);
  for (std::size_t k = 0; k < a.bins.count; ++k) {
    EXPECT_EQ(a.momentum[k], b.momentum[k]);
    EXPECT_EQ(a.velocity_moment[k], b.velocity_moment[k]);
    EXPECT_EQ(a.contact_moment[k], b.contact_moment[k]);
    EXPECT_EQ(a.offset_mass[k], b.offset_mass[k]);
    EXPECT_EQ(a.offset_square_mass[k], b.offset_square_mass[k]);
    EXPECT_EQ(a.offset_momentum[k], b.offset_momentum[k]);
  }
}

TEST(ProfileCodec, RoundTripIsBitExact) {
  const std::vector<ProfileFrame> frames = random_frames(12, 40);
  const std::vector<std::uint8_t> bytes = encode_profile_frames(frames);
  const std::vector<ProfileFrame> back = decode_profile_frames(bytes);
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) expect_identical(frames[f], back[f]);
  EXPECT_TRUE(decode_profile_frames(encode_profile_frames({})).empty());
}

TEST(ProfileCodec, EmptyBinsCompress) {
  // Material fills the lowest 8 of 80 bins; the zeros above shrink to little. Raw size is
  // 80 bins x 25 doubles x 8 bytes per frame; expect well under half of it.
  const std::vector<ProfileFrame> frames = random_frames(4, 80);
  const std::size_t raw = 4 * 80 * 25 * 8;
  EXPECT_LT(encode_profile_frames(frames).size(), raw / 2);
}

TEST(ProfileCodec, RejectsDamagedBuffers) {
  const std::vector<std::uint8_t> bytes = encode_profile_frames(random_frames(3, 20));
  std::vector<std::uint8_t> flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_THROW(decode_profile_frames(flipped), dem::SerializationError);
  std::vector<std::uint8_t> header_flip = bytes;
  header_flip[14] ^= 0x01;  // the payload size, under the checksum
  EXPECT_THROW(decode_profile_frames(header_flip), dem::SerializationError);
  const std::vector<std::uint8_t> truncated(bytes.begin(), bytes.end() - 7);
  EXPECT_THROW(decode_profile_frames(truncated), dem::SerializationError);
  EXPECT_THROW(decode_profile_frames(std::span(bytes).first(10)), dem::SerializationError);
  std::vector<std::uint8_t> newer = bytes;
  newer[4] = static_cast<std::uint8_t>(kProfileCodecVersion + 1);
  EXPECT_THROW(decode_profile_frames(newer), dem::SerializationError);
  std::vector<std::uint8_t> other = bytes;
  other[0] = 'X';
  EXPECT_THROW(decode_profile_frames(other), dem::SerializationError);
}

}  // namespace
}  // namespace chuteflow::pipeline::sample
