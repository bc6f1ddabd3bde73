// Exceptions thrown by the report library. Only mains turn them into exit codes.
#pragma once

#include "core/errors.h"

#include <stdexcept>
#include <string>

namespace chuteflow::pipeline::report {

/// A report option outside its bounds; the message names the field and the bound.
class ReportConfigError : public core::InputError {
 public:
  using core::InputError::InputError;
};

/// gnuplot could not be started or failed on a script; the message holds the tail of its log.
class GnuplotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be written, or a VTK file read back does not have the expected layout.
class ReportIoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace chuteflow::pipeline::report
