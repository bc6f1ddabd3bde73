// The pipeline's typed errors. Libraries throw; only the executables' mains turn them into
// messages and exit codes.
#pragma once

#include "core/errors.h"

#include <stdexcept>
#include <string>

namespace chuteflow::pipeline {

/// Bad input from the user: a workflow file, a command-line value, a missing catalog entry.
/// The message names what was wrong and where. The one bad-input type of core/errors.h.
using InputError = core::InputError;

/// A stage whose input ended without the result it needs (e.g. a flow on an unstable settle):
/// not an error of the user's, a recorded outcome upstream. Nothing is written.
class BlockedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An executor that could not start, track or cancel a job (fork failed, sbatch refused, ...).
class ExecutorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace chuteflow::pipeline
