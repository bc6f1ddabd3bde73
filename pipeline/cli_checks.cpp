#include "pipeline/cli_checks.h"

#include <cmath>
#include <sstream>
#include <string>

namespace chuteflow::pipeline {
namespace {

CLI::Validator finite_check(double lower, double upper, bool lower_included, bool upper_included) {
  std::ostringstream bound;
  bound << lower << (lower_included ? " <= x " : " < x ") << (upper_included ? "<= " : "< ")
        << upper;
  const std::string requirement = "must be a finite number with " + bound.str();
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double value = 0.0;
        std::size_t used = 0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          return text + ": not a number";
        }
        const bool above = lower_included ? value >= lower : value > lower;
        const bool below = upper_included ? value <= upper : value < upper;
        if (used != text.size() || !std::isfinite(value) || !above || !below) {
          return text + ": " + requirement;
        }
        return "";
      },
      "FINITE");
}

}  // namespace

CLI::Validator finite_between(double lower, double upper) {
  return finite_check(lower, upper, false, false);
}

CLI::Validator finite_above(double lower, double upper) {
  return finite_check(lower, upper, false, true);
}

CLI::Validator finite_within(double lower, double upper) {
  return finite_check(lower, upper, true, true);
}

}  // namespace chuteflow::pipeline
