#include "pipeline/stages/flow_checkpoint.h"

#include "pipeline/sample/profile_codec.h"

#include "dem/errors.h"
#include "dem/serialization.h"

#include <nlohmann/json.hpp>

#include <cstring>
#include <string>

namespace chuteflow::pipeline {
namespace {

constexpr const char* kFormat = "chuteflow-flow-checkpoint-1";

std::vector<std::uint8_t> as_bytes(std::span<const std::byte> bytes) {
  std::vector<std::uint8_t> out(bytes.size());
  if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

/// Nesting deeper than any checkpoint has (its document is two levels deep): refused before the
/// recursive CBOR reader would exhaust the stack on a damaged or hostile file.
constexpr int kMaxDepth = 16;

/// A SAX pass that only checks the nesting depth; stops at the first level past kMaxDepth.
class DepthCheck : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return enter(); }
  bool key(string_t&) override { return true; }
  bool end_object() override { return leave(); }
  bool start_array(std::size_t) override { return enter(); }
  bool end_array() override { return leave(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }
  bool too_deep() const { return depth_ > kMaxDepth; }

 private:
  bool enter() { return ++depth_ <= kMaxDepth; }
  bool leave() {
    --depth_;
    return true;
  }
  int depth_ = 0;
};

nlohmann::json samples_to_json(const std::vector<dem::TimeSeriesSample>& samples) {
  nlohmann::json rows = nlohmann::json::array();
  for (const dem::TimeSeriesSample& s : samples) {
    rows.push_back({s.time, s.kinetic_energy_translational, s.kinetic_energy_rotational,
                    s.kinetic_energy, s.y_com, s.surface_height, s.particle_count, s.max_overlap});
  }
  return rows;
}

std::vector<dem::TimeSeriesSample> samples_from_json(const nlohmann::json& rows) {
  std::vector<dem::TimeSeriesSample> samples;
  for (const nlohmann::json& row : rows) {
    // at(), not []: a short row of a damaged checkpoint throws instead of reading past its end.
    dem::TimeSeriesSample s;
    s.time = row.at(0);
    s.kinetic_energy_translational = row.at(1);
    s.kinetic_energy_rotational = row.at(2);
    s.kinetic_energy = row.at(3);
    s.y_com = row.at(4);
    s.surface_height = row.at(5);
    s.particle_count = row.at(6);
    s.max_overlap = row.at(7);
    samples.push_back(s);
  }
  return samples;
}

}  // namespace

std::vector<std::byte> to_std_bytes(std::span<const std::uint8_t> bytes) {
  std::vector<std::byte> out(bytes.size());
  if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

// CBOR keeps doubles bit for bit and carries the binary state as it is.
std::vector<std::byte> encode_checkpoint(const dem::State& state, const FlowRecord& record) {
  const std::vector<std::byte> state_bytes = dem::serialize(state);
  nlohmann::json document = {
      {"format", kFormat},
      {"state", nlohmann::json::binary(as_bytes(state_bytes))},
      {"samples", samples_to_json(record.samples)},
      {"frames", nlohmann::json::binary(sample::encode_profile_frames(record.frames))}};
  return to_std_bytes(nlohmann::json::to_cbor(document));
}

std::pair<dem::State, FlowRecord> decode_checkpoint(std::span<const std::byte> bytes) {
  try {
    const std::vector<std::uint8_t> cbor = as_bytes(bytes);
    DepthCheck depth;
    if (!nlohmann::json::sax_parse(cbor, &depth, nlohmann::json::input_format_t::cbor) &&
        depth.too_deep()) {
      throw dem::SerializationError("checkpoint: nested deeper than " +
                                    std::to_string(kMaxDepth) + " levels");
    }
    const nlohmann::json document = nlohmann::json::from_cbor(cbor);
    if (!document.is_object() || document.value("format", "") != kFormat) {
      throw dem::SerializationError(std::string("checkpoint: not a ") + kFormat + " document");
    }
    FlowRecord record;
    record.samples = samples_from_json(document.at("samples"));
    record.frames = sample::decode_profile_frames(document.at("frames").get_binary());
    return {dem::deserialize(to_std_bytes(document.at("state").get_binary())), std::move(record)};
  } catch (const nlohmann::json::exception& error) {
    throw dem::SerializationError(std::string("checkpoint: malformed: ") + error.what());
  }
}

}  // namespace chuteflow::pipeline
