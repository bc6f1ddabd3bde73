// The exit codes of every chuteflow executable (the stage executables and `chuteflow`), and the
// one table from error type to exit code that their mains share. docs/architecture.md lists the
// codes and what the runner and the executors make of them.
#pragma once

#include <ostream>
#include <string_view>

namespace chuteflow::pipeline {

inline constexpr int kExitOk = 0;        // done, or up to date
inline constexpr int kExitFailure = 1;   // an internal failure; the execution is marked failed
inline constexpr int kExitBadInput = 2;  // bad input of any library; nothing written
inline constexpr int kExitBlocked = 3;   // an input ended without the result needed (BlockedError)
inline constexpr int kExitUnstable = 4;  // the result is `unstable`, recorded with its cause

/// For the exception in flight (call it inside a `catch (...)` block): writes
/// "<program>: <message>" to `err` and returns the exit code its type maps to.
int exit_code_of_current_exception(std::string_view program, std::ostream& err);

/// A CLI11 parse result: 0 for --help, kExitBadInput for a bad command line.
int exit_code_of_parse(int cli11_code);

}  // namespace chuteflow::pipeline
