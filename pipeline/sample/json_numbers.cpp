#include "pipeline/sample/json_numbers.h"

#include "pipeline/sample/errors.h"

#include <cmath>
#include <string>

namespace chuteflow::pipeline::sample {
namespace {

double as_number(const nlohmann::json& value, std::string_view key) {
  if (value.is_null()) return kNaN;
  if (!value.is_number()) {
    throw DataError(std::string(key) + " = " + value.dump() + ": must be a number or null");
  }
  return value.get<double>();
}

}  // namespace

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json numbers_or_nulls(const std::vector<double>& values) {
  nlohmann::json array = nlohmann::json::array();
  for (double v : values) array.push_back(number_or_null(v));
  return array;
}

double number_from(const nlohmann::json& object, std::string_view key) {
  const auto it = object.find(key);
  if (it == object.end()) throw DataError(std::string(key) + ": missing");
  return as_number(*it, key);
}

std::vector<double> numbers_from(const nlohmann::json& object, std::string_view key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_array()) {
    throw DataError(std::string(key) + ": missing or not an array");
  }
  std::vector<double> values;
  values.reserve(it->size());
  for (const auto& v : *it) values.push_back(as_number(v, key));
  return values;
}

void to_json(nlohmann::json& j, const Estimate& estimate) {
  j = {{"value", number_or_null(estimate.value)}, {"error", number_or_null(estimate.error)}};
}

void from_json(const nlohmann::json& j, Estimate& estimate) {
  estimate.value = number_from(j, "value");
  estimate.error = number_from(j, "error");
}

}  // namespace chuteflow::pipeline::sample
