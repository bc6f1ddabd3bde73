#include "pipeline/report/accuracy_points.h"

#include "pipeline/report/errors.h"

#include <nlohmann/json.hpp>

#include <fstream>

namespace chuteflow::pipeline::report {
namespace {

double number_or_missing(const nlohmann::json& row, const char* key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_number() ? it->get<double>() : kMissing;
}

}  // namespace

std::vector<AccuracyPoint> read_accuracy_points(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ReportIoError(path.string() + ": cannot open the accuracy points");
  nlohmann::json rows;
  try {
    rows = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ReportIoError(path.string() + ": not JSON: " + e.what());
  }
  if (!rows.is_array()) throw ReportIoError(path.string() + ": must be a JSON array of points");
  std::vector<AccuracyPoint> points;
  for (const auto& row : rows) {
    if (!row.is_object() || !row.contains("quantity") || !row.at("quantity").is_string()) {
      throw ReportIoError(path.string() + ": every point needs a string \"quantity\"");
    }
    points.push_back({row.at("quantity").get<std::string>(), row.value("configuration", ""),
                      number_or_missing(row, "cost_s"), number_or_missing(row, "relative_error"),
                      number_or_missing(row, "z")});
  }
  return points;
}

}  // namespace chuteflow::pipeline::report
