// The one config reader: every config (scene, flow, sample, fit, predict, report, workflow,
// request) is read through it. A ConfigReader reads one JSON object field by field, checking
// types and bounds, and rejects the keys it was not asked about. Every error is a
// core::InputError naming the field by its full path, in one style:
//   "<path> = <value>: <requirement>"   a value that is there but wrong
//   "<path>: <problem>"                 a field that is missing, or unknown
// Documents are parsed strictly in one place, parse_document.
#pragma once

#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace chuteflow::core {

/// A name -> value table of an enumeration, in the order its names are listed in messages.
template <class Enum>
using Choices = std::span<const std::pair<std::string_view, Enum>>;

class ConfigReader {
 public:
  /// Throws InputError unless `object` is a JSON object; `path` names it in messages.
  ConfigReader(const nlohmann::json& object, std::string path);
  ConfigReader(nlohmann::json&&, std::string) = delete;  // it keeps a reference

  const std::string& path() const { return path_; }
  std::string field_path(std::string_view key) const;

  bool has(std::string_view key) const;
  /// The value of a key that must be present (any type).
  const nlohmann::json& required(std::string_view key);
  /// The value of a key, or nullptr when absent.
  const nlohmann::json* optional(std::string_view key);

  std::string string(std::string_view key, std::string fallback);
  std::string required_string(std::string_view key);
  bool boolean(std::string_view key, bool fallback);
  /// A number; with `fallback` nullopt the field is required.
  double number(std::string_view key, std::optional<double> fallback);
  /// A number within [min, max].
  double number(std::string_view key, double fallback, double min, double max);
  /// A number, or null for "unknown" (NaN).
  double number_or_null(std::string_view key, double fallback);
  /// An integer; with `fallback` nullopt the field is required.
  std::int64_t integer(std::string_view key, std::optional<std::int64_t> fallback);
  std::uint64_t unsigned_integer(std::string_view key, std::uint64_t fallback);
  std::vector<std::string> strings(std::string_view key, std::vector<std::string> fallback);
  /// An object (empty when absent); read it with a ConfigReader at field_path(key).
  const nlohmann::json& object(std::string_view key);

  /// One of the names of `choices`.
  template <class Enum>
  Enum choice(std::string_view key, Enum fallback, Choices<Enum> choices) {
    const nlohmann::json* value = optional(key);
    if (value == nullptr) return fallback;
    if (value->is_string()) {
      for (const auto& [name, item] : choices) {
        if (value->get<std::string>() == name) return item;
      }
    }
    fail_choice(key, *value, names_of(choices));
  }

  /// Throws InputError naming the first key never asked about.
  void reject_unknown() const;

 private:
  template <class Enum>
  static std::vector<std::string_view> names_of(Choices<Enum> choices) {
    std::vector<std::string_view> names;
    for (const auto& entry : choices) names.push_back(entry.first);
    return names;
  }
  [[noreturn]] void fail_choice(std::string_view key, const nlohmann::json& value,
                                const std::vector<std::string_view>& names) const;

  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
};

/// The name of an enumeration value in `choices` (the inverse of ConfigReader::choice).
template <class Enum>
std::string_view choice_name(Enum value, Choices<Enum> choices) {
  for (const auto& [name, item] : choices) {
    if (item == value) return name;
  }
  throw InternalError("an enumeration value without a name in its table");
}

/// "a[3]".
std::string index_path(std::string_view parent, std::size_t index);

/// Throws InputError "<path> = <value>: <requirement>" (the value shown short).
[[noreturn]] void fail_field(std::string_view path, const nlohmann::json& value,
                             std::string_view requirement);

/// A value as a message quotes it: its JSON text, cut at 120 characters.
std::string show(const nlohmann::json& value);

/// Deeper nesting than any chuteflow document has; refused while parsing, before anything
/// recursive (a copy, a dump, the destructor) could exhaust the stack.
inline constexpr int kMaxJsonDepth = 64;

/// Parses a JSON document strictly: at most kMaxJsonDepth levels, no key twice in one object (the
/// last would silently win), no number beyond a double. Throws InputError naming `source`
/// and, where it applies, the field ("w.json: studies: duplicate key ...").
nlohmann::json parse_document(std::string_view text, const std::string& source);
/// parse_document of a file's contents; `what` ("request", or empty) and the file name the
/// source. A folder, a missing or unreadable file are refused the same way.
nlohmann::json read_document(const std::filesystem::path& file, const std::string& what);

}  // namespace chuteflow::core
