#include "pipeline/sample/sample_result.h"

#include "pipeline/sample/errors.h"
#include "pipeline/sample/json_numbers.h"

#include <algorithm>
#include <array>
#include <initializer_list>
#include <string>
#include <string_view>
#include <variant>

namespace chuteflow::pipeline::sample {
namespace {

using nlohmann::json;

const json& member(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw DataError(std::string("sample result: missing key ") + key);
  return *it;
}

/// A stored result with a key this build does not write is damaged or foreign data.
void reject_unknown_members(const json& j, std::initializer_list<std::string_view> known,
                            std::string_view what) {
  if (!j.is_object()) throw DataError(std::string(what) + ": not a JSON object");
  for (const auto& [key, value] : j.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw DataError(std::string(what) + ": unknown key " + key);
    }
  }
}

// One JSON key of a field group and the member of S it maps. Doubles and vectors of doubles
// are written with nulls for NaN (json_numbers.h); the other types as they are.
template <class S>
struct Field {
  const char* key;
  std::variant<double S::*, Estimate S::*, std::size_t S::*, bool S::*, std::vector<double> S::*>
      member;
};

json value_to_json(double value) {
  return number_or_null(value);
}
json value_to_json(const std::vector<double>& values) {
  return numbers_or_nulls(values);
}
template <class T>
json value_to_json(const T& value) {
  return value;
}

void value_from_json(const json& j, const char* key, double& value) {
  value = number_from(j, key);
}
void value_from_json(const json& j, const char* key, std::vector<double>& values) {
  values = numbers_from(j, key);
}
template <class T>
void value_from_json(const json& j, const char* key, T& value) {
  value = member(j, key).get<T>();
}

template <class S, std::size_t N>
void write_fields(json& out, const S& s, const std::array<Field<S>, N>& fields) {
  for (const Field<S>& field : fields) {
    std::visit([&](auto pointer) { out[field.key] = value_to_json(s.*pointer); }, field.member);
  }
}

template <class S, std::size_t N>
void read_fields(const json& j, S& s, const std::array<Field<S>, N>& fields) {
  for (const Field<S>& field : fields) {
    std::visit([&](auto pointer) { value_from_json(j, field.key, s.*pointer); }, field.member);
  }
}

// The field groups of the document, one table each (the "verdict" enum and the optional
// spectra are handled beside them).
constexpr std::array<Field<SampleResult>, 6> kTopFields{{
    {"theta_rad", &SampleResult::theta_rad},
    {"rheology_valid", &SampleResult::rheology_valid},
    {"free_surface_height", &SampleResult::free_surface_height},
    {"engine_surface_height", &SampleResult::engine_surface_height},
    {"slip_velocity", &SampleResult::slip_velocity},
    {"h_bulk", &SampleResult::h_bulk},
}};
constexpr std::array<Field<SampleResult>, 6> kWindowFields{{
    {"start", &SampleResult::window_start},
    {"end", &SampleResult::window_end},
    {"frame_count", &SampleResult::frame_count},
    {"autocorrelation_time_frames", &SampleResult::autocorrelation_time_frames},
    {"block_length_frames", &SampleResult::block_length_frames},
    {"block_count", &SampleResult::block_count},
}};
constexpr std::array<Field<SteadyState>, 7> kSteadyFields{{
    {"onset_time", &SteadyState::onset_time},
    {"t95", &SteadyState::t95},
    {"steady_kinetic_energy", &SteadyState::steady_kinetic_energy},
    {"growth_rate", &SteadyState::growth_rate},
    {"relative_growth_rate", &SteadyState::relative_growth_rate},
    {"tail_start_time", &SteadyState::tail_start_time},
    {"end_time", &SteadyState::end_time},
}};
constexpr std::array<Field<BulkRegion>, 7> kBulkFields{{
    {"found", &BulkRegion::found},
    {"y_lo", &BulkRegion::y_lo},
    {"y_hi", &BulkRegion::y_hi},
    {"first_bin", &BulkRegion::first_bin},
    {"last_bin", &BulkRegion::last_bin},
    {"plateau_phi", &BulkRegion::plateau_phi},
    {"free_surface_height", &BulkRegion::free_surface_height},
}};
constexpr std::array<Field<BulkAverages>, 7> kAverageFields{{
    {"inertial_number", &BulkAverages::inertial_number},
    {"phi", &BulkAverages::phi},
    {"friction", &BulkAverages::friction},
    {"n1_over_p", &BulkAverages::n1_over_p},
    {"n2_over_p", &BulkAverages::n2_over_p},
    {"pressure", &BulkAverages::pressure},
    {"shear_rate", &BulkAverages::shear_rate},
}};
constexpr std::array<Field<SampledSeries>, 2> kSeriesFields{{
    {"time", &SampledSeries::time},
    {"value", &SampledSeries::value},
}};
constexpr std::array<Field<MomentumBalance>, 6> kBalanceFields{{
    {"weight_normal", &MomentumBalance::weight_normal},
    {"weight_shear", &MomentumBalance::weight_shear},
    {"relative_error_normal", &MomentumBalance::relative_error_normal},
    {"relative_error_shear", &MomentumBalance::relative_error_shear},
    {"tolerance", &MomentumBalance::tolerance},
    {"passed", &MomentumBalance::passed},
}};
constexpr std::array<Field<Spectrum>, 5> kSpectrumFields{{
    {"frequency", &Spectrum::frequency},
    {"amplitude", &Spectrum::amplitude},
    {"resolution", &Spectrum::resolution},
    {"duration", &Spectrum::duration},
    {"sample_count", &Spectrum::sample_count},
}};
constexpr std::array<Field<SpectralPeak>, 7> kPeakFields{{
    {"dominant", &SpectralPeak::dominant},
    {"frequency", &SpectralPeak::frequency},
    {"amplitude", &SpectralPeak::amplitude},
    {"local_ratio", &SpectralPeak::local_ratio},
    {"local_threshold", &SpectralPeak::local_threshold},
    {"global_ratio", &SpectralPeak::global_ratio},
    {"global_threshold", &SpectralPeak::global_threshold},
}};

template <class S, std::size_t N>
json group_to_json(const S& s, const std::array<Field<S>, N>& fields) {
  json out = json::object();
  write_fields(out, s, fields);
  return out;
}

template <class S, std::size_t N>
S group_from_json(const json& j, const std::array<Field<S>, N>& fields) {
  S s;
  read_fields(j, s, fields);
  return s;
}

json columns_to_json(const ProfileColumns& columns) {
  json out = json::object();
  ProfileColumns::for_each(columns, [&out](std::string_view name, const std::vector<double>& c) {
    out[std::string(name)] = numbers_or_nulls(c);
  });
  return out;
}

ProfileColumns columns_from_json(const json& j) {
  ProfileColumns columns;
  ProfileColumns::for_each(
      columns, [&j](std::string_view name, std::vector<double>& c) { c = numbers_from(j, name); });
  return columns;
}

json spectrum_to_json(const std::optional<Spectrum>& s) {
  if (!s) return nullptr;
  json out = group_to_json(*s, kSpectrumFields);
  out["peak"] = group_to_json(s->peak, kPeakFields);
  return out;
}

std::optional<Spectrum> spectrum_from_json(const json& j) {
  if (j.is_null()) return std::nullopt;
  Spectrum s = group_from_json(j, kSpectrumFields);
  s.peak = group_from_json(member(j, "peak"), kPeakFields);
  return s;
}

}  // namespace

void to_json(json& j, const SampleResult& r) {
  j = {{"version", kSampleResultVersion}};
  write_fields(j, r, kTopFields);
  j["steady"] = group_to_json(r.steady, kSteadyFields);
  j["steady"]["verdict"] = std::string(to_string(r.steady.verdict));
  j["window"] = group_to_json(r, kWindowFields);
  j["profiles"] = columns_to_json(r.profiles);
  j["profile_errors"] = columns_to_json(r.profile_errors);
  j["bulk"] = group_to_json(r.bulk, kBulkFields);
  j["bulk_averages"] = group_to_json(r.bulk_averages, kAverageFields);
  j["h_bulk_series"] = group_to_json(r.h_bulk_series, kSeriesFields);
  j["balance"] = group_to_json(r.balance, kBalanceFields);
  j["spectra"] = {{"y_com", spectrum_to_json(r.spectra.y_com)},
                  {"h_bulk", spectrum_to_json(r.spectra.h_bulk)},
                  {"kinetic_energy", spectrum_to_json(r.spectra.kinetic_energy)}};
  j["warnings"] = r.warnings;
}

void from_json(const json& j, SampleResult& r) {
  reject_unknown_members(
      j,
      {"version", "theta_rad", "rheology_valid", "steady", "window", "profiles", "profile_errors",
       "bulk", "bulk_averages", "free_surface_height", "engine_surface_height", "slip_velocity",
       "h_bulk", "h_bulk_series", "balance", "spectra", "warnings"},
      "sample result");
  const int version = member(j, "version").get<int>();
  if (version != kSampleResultVersion) {
    throw DataError("sample result version = " + std::to_string(version) + ": this build reads " +
                    std::to_string(kSampleResultVersion));
  }
  r = SampleResult{};
  read_fields(j, r, kTopFields);
  const json& steady = member(j, "steady");
  r.steady = group_from_json(steady, kSteadyFields);
  r.steady.verdict = flow_verdict_from_string(member(steady, "verdict").get<std::string>());
  read_fields(member(j, "window"), r, kWindowFields);
  r.profiles = columns_from_json(member(j, "profiles"));
  r.profile_errors = columns_from_json(member(j, "profile_errors"));
  r.bulk = group_from_json(member(j, "bulk"), kBulkFields);
  r.bulk_averages = group_from_json(member(j, "bulk_averages"), kAverageFields);
  r.h_bulk_series = group_from_json(member(j, "h_bulk_series"), kSeriesFields);
  r.balance = group_from_json(member(j, "balance"), kBalanceFields);
  const json& spectra = member(j, "spectra");
  r.spectra.y_com = spectrum_from_json(member(spectra, "y_com"));
  r.spectra.h_bulk = spectrum_from_json(member(spectra, "h_bulk"));
  r.spectra.kinetic_energy = spectrum_from_json(member(spectra, "kinetic_energy"));
  r.warnings = member(j, "warnings").get<std::vector<std::string>>();
}

}  // namespace chuteflow::pipeline::sample
