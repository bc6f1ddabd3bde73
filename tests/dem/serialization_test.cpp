// State serialization: exact round trip, typed errors on truncated, corrupt or foreign buffers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dem/drivers/settle.h"
#include "dem/errors.h"
#include "dem/serialization.h"
#include "dem/simulation.h"
#include "tests/dem/scenes.h"

namespace chuteflow::dem {
namespace {

using ::testing::HasSubstr;
using testing::bitwise_equal;

State state_with_contacts() {
  SceneConfig scene = paper_scene(6.0, 150);
  Simulation simulation(insert_particles(scene), 1, InstabilityLimits{});
  simulation.advance(4000);  // the bottom layers reach the base
  return simulation.state();
}

TEST(Serialization, RoundTripIsExact) {
  const State state = state_with_contacts();
  ASSERT_FALSE(state.contacts.empty());
  const State copy = deserialize(serialize(state));
  EXPECT_EQ(copy.scene.to_json(), state.scene.to_json());
  EXPECT_EQ(copy.dt, state.dt);
  EXPECT_EQ(copy.step, state.step);
  EXPECT_EQ(copy.phase, state.phase);
  EXPECT_EQ(copy.particles.id, state.particles.id);
  EXPECT_TRUE(bitwise_equal(copy.particles.position, state.particles.position));
  EXPECT_TRUE(bitwise_equal(copy.particles.angular_velocity, state.particles.angular_velocity));
  EXPECT_TRUE(bitwise_equal(copy.particles.torque, state.particles.torque));
  EXPECT_TRUE(bitwise_equal(copy.list_reference_position, state.list_reference_position));
  EXPECT_TRUE(bitwise_equal(copy.base_position, state.base_position));
  ASSERT_EQ(copy.contacts.size(), state.contacts.size());
  EXPECT_EQ(copy.contacts.back().partner, state.contacts.back().partner);
  EXPECT_EQ(serialize(copy), serialize(state));
}

std::string deserialize_error(const std::vector<std::byte>& bytes) {
  try {
    deserialize(bytes);
  } catch (const SerializationError& error) {
    return error.what();
  }
  return "no error";
}

TEST(Serialization, RejectsTruncatedCorruptAndForeignBuffers) {
  const std::vector<std::byte> bytes = serialize(state_with_contacts());

  std::vector<std::byte> truncated(bytes.begin(), bytes.begin() + bytes.size() / 2);
  EXPECT_THAT(deserialize_error(truncated), HasSubstr("truncated"));
  EXPECT_THAT(deserialize_error(std::vector<std::byte>(bytes.begin(), bytes.begin() + 5)),
              HasSubstr("truncated"));

  std::vector<std::byte> corrupt = bytes;
  corrupt[bytes.size() / 2] ^= std::byte{0x01};
  EXPECT_THAT(deserialize_error(corrupt), HasSubstr("checksum"));

  std::vector<std::byte> foreign = bytes;
  foreign[0] = std::byte{'X'};
  EXPECT_THAT(deserialize_error(foreign), HasSubstr("magic"));

  std::vector<std::byte> newer = bytes;
  newer[8] = std::byte{99};  // the version follows the 8-byte magic
  EXPECT_THAT(deserialize_error(newer), HasSubstr("version 99"));
}

}  // namespace
}  // namespace chuteflow::dem
