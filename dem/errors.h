// The engine's typed errors. Libraries throw; only executables turn these into exit codes.
#pragma once

#include "core/errors.h"

#include <stdexcept>

namespace chuteflow::dem {

/// A config value out of range, a missing or unknown field. The message names the field path and
/// the bound, e.g. "scene.contact.restitution = 1.3: must satisfy 0 < e_n <= 1".
/// The one bad-input type of core/errors.h, which the config reader throws.
using ConfigError = core::InputError;

/// The integration became unstable (NaN, an overlap above the limit, runaway kinetic energy). The
/// message names the likely cause and a remedy; the state is not returned.
class UnstableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The bed did not come to rest within the allowed time.
class SettleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A state buffer that is truncated, corrupt (checksum), of another format or of a newer version.
class SerializationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace chuteflow::dem
