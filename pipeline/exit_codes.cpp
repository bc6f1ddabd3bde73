#include "pipeline/exit_codes.h"

#include "pipeline/errors.h"

#include "core/errors.h"

#include <array>
#include <exception>

namespace chuteflow::pipeline {
namespace {

struct ExitRule {
  int code;
  std::string_view label;  // printed before the message
  bool (*matches)(const std::exception& error);
};

template <class Error>
bool is(const std::exception& error) {
  return dynamic_cast<const Error*>(&error) != nullptr;
}

bool any(const std::exception&) { return true; }

// First match wins: a blocked stage, then the bad input of every library, then everything else.
// Every library's bad input carries core::BadInput (core/errors.h).
constexpr std::array<ExitRule, 3> kExitRules = {{
    {kExitBlocked, "", is<BlockedError>},
    {kExitBadInput, "", core::is_bad_input},
    {kExitFailure, "failed: ", any},
}};

}  // namespace

int exit_code_of_current_exception(std::string_view program, std::ostream& err) {
  try {
    throw;
  } catch (const std::exception& error) {
    for (const ExitRule& rule : kExitRules) {
      if (!rule.matches(error)) continue;
      err << program << ": " << rule.label << error.what() << "\n";
      return rule.code;
    }
  } catch (...) {
    err << program << ": failed: an exception that is no std::exception\n";
  }
  return kExitFailure;
}

int exit_code_of_parse(int cli11_code) { return cli11_code == 0 ? kExitOk : kExitBadInput; }

}  // namespace chuteflow::pipeline
