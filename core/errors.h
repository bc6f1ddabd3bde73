// chuteflow's error ladder, shared by every library. Two kinds of error reach a main:
//   * bad input: something in a config, a command line, a request or a catalog reference that
//     the user must change. Every such error type carries the BadInput mark; its message names
//     the field path and the bound ("scene.contact.friction = -1: must satisfy mu >= 0").
//   * internal failure: everything else (an I/O error, a broken invariant: InternalError).
// Libraries throw; only the mains turn errors into messages and exit codes, through the one
// table in pipeline/exit_codes.h (docs/architecture.md lists the codes).
#pragma once

#include <stdexcept>

namespace chuteflow::core {

/// The mark of bad input. Mixed into error types that keep another base for their library's
/// own catches (db::QueryRefusedError is a db::CatalogError); test for it with is_bad_input.
class BadInput {
 public:
  virtual ~BadInput() = default;
};

/// Bad input, thrown by the config reader and by every library's validation: dem::ConfigError,
/// fit::FitInputError and pipeline::InputError name this type.
class InputError : public std::invalid_argument, public BadInput {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A broken invariant inside chuteflow: a bug, never the user's input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

inline bool is_bad_input(const std::exception& error) {
  return dynamic_cast<const BadInput*>(&error) != nullptr;
}

}  // namespace chuteflow::core
