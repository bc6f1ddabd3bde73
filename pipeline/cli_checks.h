// CLI11 checks of the stages' numeric options. CLI11's own Range lets NaN through (every
// comparison with NaN is false) and says nothing of infinity; these refuse both, so that a bad
// option is named by CLI11 ("--duration: ...") before any catalog is opened.
#pragma once

#include <CLI/CLI.hpp>

namespace chuteflow::pipeline {

/// A finite number x with lower < x < upper (an angle).
CLI::Validator finite_between(double lower, double upper);
/// A finite number x with lower < x <= upper (a duration, a height: 0 excluded).
CLI::Validator finite_above(double lower, double upper);
/// A finite number x with lower <= x <= upper.
CLI::Validator finite_within(double lower, double upper);

}  // namespace chuteflow::pipeline
