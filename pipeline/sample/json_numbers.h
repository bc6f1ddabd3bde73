// JSON has no NaN: undefined numbers (an empty bin's velocity, an error bar that could not be
// estimated) are written as null and read back as NaN.
#pragma once

#include "pipeline/sample/statistics.h"

#include <nlohmann/json.hpp>

#include <string_view>
#include <vector>

namespace chuteflow::pipeline::sample {

nlohmann::json number_or_null(double value);
nlohmann::json numbers_or_nulls(const std::vector<double>& values);
/// A number, or NaN for null; throws DataError naming `key` for anything else.
double number_from(const nlohmann::json& object, std::string_view key);
std::vector<double> numbers_from(const nlohmann::json& object, std::string_view key);

void to_json(nlohmann::json& j, const Estimate& estimate);
void from_json(const nlohmann::json& j, Estimate& estimate);

}  // namespace chuteflow::pipeline::sample
