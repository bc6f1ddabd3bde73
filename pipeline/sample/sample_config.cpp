#include "pipeline/sample/sample_config.h"

#include "pipeline/sample/errors.h"
#include "pipeline/sample/json_numbers.h"

#include "core/config_reader.h"

#include <cmath>
#include <string>
#include <utility>

namespace chuteflow::pipeline::sample {
void SampleConfig::validate() const {
  steady.validate();
  bulk.validate();
  require_config(shear_rate_half_window >= 1, "sample.shear_rate_half_window",
                 static_cast<double>(shear_rate_half_window), "must be >= 1");
  require_config(std::isfinite(base_top), "sample.base_top", base_top, "must be finite");
  require_config(slip_layer_thickness > 0.0, "sample.slip_layer_thickness", slip_layer_thickness,
                 "must be > 0");
  require_config(std::isnan(settled_height) || settled_height > 0.0, "sample.settled_height",
                 settled_height, "must be > 0 (or null when unknown)");
  require_config(std::isnan(settled_phi) || (settled_phi > 0.0 && settled_phi < 1.0),
                 "sample.settled_phi", settled_phi,
                 "must satisfy 0 < phi < 1 (or null when unknown)");
  require_config(balance_tolerance > 0.0, "sample.balance_tolerance", balance_tolerance,
                 "must be > 0");
  require_config(spectrum_max_frequency > 0.0, "sample.spectrum_max_frequency",
                 spectrum_max_frequency, "must be > 0");
}

namespace {

template <class Rule>
using NumberFields = std::initializer_list<std::pair<const char*, double Rule::*>>;

const NumberFields<SteadyStateRule> kSteadyFields{
    {"tail_fraction", &SteadyStateRule::tail_fraction},
    {"relative_tolerance", &SteadyStateRule::relative_tolerance},
    {"significance", &SteadyStateRule::significance},
    {"arrest_fraction", &SteadyStateRule::arrest_fraction},
    {"arrest_floor", &SteadyStateRule::arrest_floor}};

const NumberFields<BulkRule> kBulkFields{{"margin", &BulkRule::margin},
                                         {"lower_fraction", &BulkRule::lower_fraction},
                                         {"upper_fraction", &BulkRule::upper_fraction},
                                         {"plateau_fraction", &BulkRule::plateau_fraction},
                                         {"surface_fraction", &BulkRule::surface_fraction}};

const NumberFields<SampleConfig> kTopFields{
    {"base_top", &SampleConfig::base_top},
    {"slip_layer_thickness", &SampleConfig::slip_layer_thickness},
    {"settled_height", &SampleConfig::settled_height},
    {"settled_phi", &SampleConfig::settled_phi},
    {"balance_tolerance", &SampleConfig::balance_tolerance},
    {"spectrum_max_frequency", &SampleConfig::spectrum_max_frequency}};

template <class Rule>
nlohmann::json write_fields(const Rule& rule, const NumberFields<Rule>& fields) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, member] : fields) j[key] = number_or_null(rule.*member);
  return j;
}

/// Reads the listed keys that are present (null: NaN, "not estimated").
template <class Rule>
void read_fields(core::ConfigReader& reader, const NumberFields<Rule>& fields, Rule& rule) {
  for (const auto& [key, member] : fields) rule.*member = reader.number_or_null(key, rule.*member);
}

}  // namespace

void to_json(nlohmann::json& j, const SampleConfig& c) {
  j = write_fields(c, kTopFields);
  j["steady"] = write_fields(c.steady, kSteadyFields);
  j["bulk"] = write_fields(c.bulk, kBulkFields);
  j["shear_rate_half_window"] = c.shear_rate_half_window;
}

void from_json(const nlohmann::json& j, SampleConfig& c) {
  core::ConfigReader sample(j, "sample");
  read_fields(sample, kTopFields, c);
  core::ConfigReader steady(sample.object("steady"), sample.field_path("steady"));
  read_fields(steady, kSteadyFields, c.steady);
  steady.reject_unknown();
  core::ConfigReader bulk(sample.object("bulk"), sample.field_path("bulk"));
  read_fields(bulk, kBulkFields, c.bulk);
  bulk.reject_unknown();
  c.shear_rate_half_window = static_cast<std::size_t>(
      sample.unsigned_integer("shear_rate_half_window", c.shear_rate_half_window));
  sample.reject_unknown();
  c.validate();
}

}  // namespace chuteflow::pipeline::sample
