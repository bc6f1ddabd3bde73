// The fit library's typed errors. The library throws; only executables turn them into exit codes.
#pragma once

#include "core/errors.h"

#include <stdexcept>

namespace chuteflow::fit {

/// Bad input: a field outside its bound, an empty data set, a malformed JSON document.
/// The message names the field and the bound.
/// The one bad-input type of core/errors.h, which the config reader throws.
using FitInputError = core::InputError;

/// A law name that is not in the registry; the message lists the known names.
class UnknownLawError : public FitInputError {
 public:
  using FitInputError::FitInputError;
};

/// A prediction was asked from a fit whose needed parameters the data did not determine.
class UnidentifiableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace chuteflow::fit
