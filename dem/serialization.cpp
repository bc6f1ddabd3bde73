#include "dem/serialization.h"

#include <array>
#include <bit>
#include <cstring>
#include <string>
#include <type_traits>

#include "dem/errors.h"

namespace chuteflow::dem {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the state format is little-endian; add byte swapping for this platform");

constexpr std::array<char, 8> kMagic = {'C', 'H', 'U', 'T', 'E', 'D', 'E', 'M'};
constexpr std::size_t kHeaderSize = kMagic.size() + sizeof(std::uint32_t) + sizeof(std::uint64_t);

std::uint64_t fnv1a(std::span<const std::byte> bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const std::byte b : bytes) {
    hash ^= static_cast<std::uint64_t>(b);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

// The payload's fields are listed once, in transfer(); a Writer and a Reader each give io() its
// direction. Every value is stored raw (trivially copyable, little-endian), an Eigen vector as
// its three doubles, a vector as its u64 length and its elements, the scene as its canonical
// JSON text.

/// Bytes a value of T takes in the payload (for the corrupt-length check of arrays).
template <class T>
constexpr std::size_t encoded_size() {
  if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
    return 3 * sizeof(double);
  } else if constexpr (std::is_same_v<T, Contact>) {
    return 2 * sizeof(std::int32_t) + 2 * encoded_size<Eigen::Vector3d>();
  } else {
    return sizeof(T);
  }
}

class Writer {
 public:
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void io(const T& v) {
    const auto* begin = reinterpret_cast<const std::byte*>(&v);
    bytes_.insert(bytes_.end(), begin, begin + sizeof(T));
  }
  void io(const Eigen::Vector3d& v) {
    for (int c = 0; c < 3; ++c) io(v[c]);
  }
  void io(const Phase& phase) { io(static_cast<std::uint8_t>(phase)); }
  void io(const Contact& c) {
    io(c.id);
    io(c.partner);
    io(c.spring);
    io(c.force);
  }
  template <class T>
  void io(const std::vector<T>& values) {
    io(static_cast<std::uint64_t>(values.size()));
    for (const T& v : values) io(v);
  }
  void io(const std::string& s) {
    io(static_cast<std::uint64_t>(s.size()));
    const auto* begin = reinterpret_cast<const std::byte*>(s.data());
    bytes_.insert(bytes_.end(), begin, begin + s.size());
  }
  void io(const SceneConfig& scene) { io(scene.to_json().dump()); }
  std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

class Reader {
 public:
  explicit Reader(std::span<const std::byte> bytes) : bytes_(bytes) {}

  template <class T>
  requires std::is_trivially_copyable_v<T>
  void io(T& v) { std::memcpy(&v, take(sizeof(T)).data(), sizeof(T)); }
  void io(Eigen::Vector3d& v) {
    for (int c = 0; c < 3; ++c) io(v[c]);
  }
  void io(Phase& phase) {
    std::uint8_t code = 0;
    io(code);
    if (code > static_cast<std::uint8_t>(Phase::kFlowing)) {
      throw SerializationError("state buffer is corrupt: unknown phase");
    }
    phase = static_cast<Phase>(code);
  }
  void io(Contact& c) {
    io(c.id);
    io(c.partner);
    io(c.spring);
    io(c.force);
  }
  template <class T>
  void io(std::vector<T>& values) {
    std::uint64_t count = 0;
    io(count);
    if (count > remaining() / encoded_size<T>()) {
      throw SerializationError("state buffer is corrupt: an array of " + std::to_string(count) +
                               " elements does not fit in the remaining " +
                               std::to_string(remaining()) + " bytes");
    }
    values.resize(count);
    for (T& v : values) io(v);
  }
  void io(std::string& s) {
    std::uint64_t size = 0;
    io(size);
    if (size > remaining()) throw SerializationError("state buffer is corrupt: bad string size");
    const auto bytes = take(size);
    s.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  void io(SceneConfig& scene) {
    std::string text;
    io(text);
    try {
      scene = SceneConfig::from_json(nlohmann::json::parse(text));
    } catch (const std::exception& error) {
      throw SerializationError(std::string("state buffer holds an invalid scene: ") + error.what());
    }
  }
  /// Reads a value of T.
  template <class T>
  T value() {
    T v{};
    io(v);
    return v;
  }
  std::size_t remaining() const { return bytes_.size() - offset_; }

 private:
  std::span<const std::byte> take(std::size_t size) {
    if (size > remaining()) {
      throw SerializationError("state buffer is truncated: needed " + std::to_string(size) +
                               " more bytes at offset " + std::to_string(offset_) + ", have " +
                               std::to_string(remaining()));
    }
    const auto part = bytes_.subspan(offset_, size);
    offset_ += size;
    return part;
  }

  std::span<const std::byte> bytes_;
  std::size_t offset_ = 0;
};

/// The payload, in order: the one list of State's fields for both directions. Version 1 ends
/// at neighbor_rebuilds; version 2 adds the contacts' impact speeds and the contact figures,
/// version 3 the time step's origin and history (dem/time_step.h, adaptive).
template <class Codec, class StateRef>
void transfer(Codec& codec, StateRef& state, std::uint32_t version) {
  codec.io(state.scene);
  codec.io(state.dt);
  codec.io(state.phase);
  codec.io(state.theta_rad);
  codec.io(state.step);
  codec.io(state.layer_height);
  auto& p = state.particles;
  codec.io(p.id);
  codec.io(p.position);
  codec.io(p.velocity);
  codec.io(p.angular_velocity);
  codec.io(p.force);
  codec.io(p.torque);
  codec.io(p.radius);
  codec.io(p.mass);
  codec.io(state.base_position);
  codec.io(state.base_radius);
  codec.io(state.list_reference_position);
  codec.io(state.contacts);
  codec.io(state.large_overlap_warnings);
  codec.io(state.neighbor_rebuilds);
  if (version < 2) return;
  for (auto& contact : state.contacts) codec.io(contact.impact_speed);
  auto& figures = state.contact_statistics;
  codec.io(figures.contact_steps);
  codec.io(figures.above_5_percent);
  codec.io(figures.above_10_percent);
  codec.io(figures.max_overlap);
  codec.io(figures.max_impact_speed);
  codec.io(figures.collisions);
  codec.io(figures.gaining_collisions);
  if (version < 3) return;
  codec.io(state.time_origin);
  codec.io(state.step_origin);
  codec.io(state.recent_impact_speed);
  codec.io(state.time_steps);
}

}  // namespace

std::vector<std::byte> serialize(const State& state) {
  Writer payload;
  transfer(payload, state, kStateFormatVersion);

  Writer out;
  for (const char c : kMagic) out.io(c);
  out.io(kStateFormatVersion);
  out.io(static_cast<std::uint64_t>(payload.bytes().size()));
  std::vector<std::byte> bytes = std::move(out.bytes());
  bytes.insert(bytes.end(), payload.bytes().begin(), payload.bytes().end());
  const std::uint64_t checksum = fnv1a(payload.bytes());
  const auto* sum = reinterpret_cast<const std::byte*>(&checksum);
  bytes.insert(bytes.end(), sum, sum + sizeof(checksum));
  return bytes;
}

State deserialize(std::span<const std::byte> bytes) {
  Reader header(bytes);
  if (bytes.size() < kHeaderSize) {
    throw SerializationError("state buffer is truncated: " + std::to_string(bytes.size()) +
                             " bytes, shorter than the header");
  }
  for (const char c : kMagic) {
    if (header.value<char>() != c) {
      throw SerializationError("not a chuteflow DEM state: wrong magic header");
    }
  }
  const auto version = header.value<std::uint32_t>();
  if (version < 1 || version > kStateFormatVersion) {
    throw SerializationError("state format version " + std::to_string(version) +
                             " is not supported (this engine reads versions 1 to " +
                             std::to_string(kStateFormatVersion) + ")");
  }
  const auto size = header.value<std::uint64_t>();
  if (size > header.remaining() || header.remaining() - size < sizeof(std::uint64_t)) {
    throw SerializationError("state buffer is truncated: payload of " + std::to_string(size) +
                             " bytes and its checksum do not fit in " +
                             std::to_string(header.remaining()) + " bytes");
  }
  const auto payload_bytes = bytes.subspan(kHeaderSize, size);
  std::uint64_t checksum = 0;
  std::memcpy(&checksum, bytes.subspan(kHeaderSize + size, sizeof(checksum)).data(),
              sizeof(checksum));
  if (checksum != fnv1a(payload_bytes)) {
    throw SerializationError("state buffer is corrupt: checksum mismatch");
  }

  Reader in(payload_bytes);
  State state;
  transfer(in, state, version);
  const Particles& p = state.particles;
  const std::size_t n = p.id.size();
  if (p.position.size() != n || p.velocity.size() != n || p.angular_velocity.size() != n ||
      p.force.size() != n || p.torque.size() != n || p.radius.size() != n || p.mass.size() != n ||
      in.remaining() != 0) {
    throw SerializationError("state buffer is corrupt: inconsistent array sizes");
  }
  if (!state.list_reference_position.empty() && state.list_reference_position.size() != n) {
    throw SerializationError("state buffer is corrupt: reference positions of another size");
  }
  std::vector<bool> seen(n, false);
  for (const std::int32_t id : p.id) {
    if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)]) {
      throw SerializationError("state buffer is corrupt: particle ids are not 0..N-1");
    }
    seen[static_cast<std::size_t>(id)] = true;
  }
  const auto base_count = static_cast<std::int64_t>(state.base_position.size());
  for (const Contact& c : state.contacts) {
    const bool valid_partner = c.partner >= 0
                                   ? static_cast<std::size_t>(c.partner) < n
                                   : -1 - static_cast<std::int64_t>(c.partner) < base_count;
    if (c.id < 0 || static_cast<std::size_t>(c.id) >= n || !valid_partner) {
      throw SerializationError("state buffer is corrupt: a contact names a missing particle");
    }
  }
  return state;
}

}  // namespace chuteflow::dem
