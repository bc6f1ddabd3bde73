// Reads one JSON object field by field, checking types and bounds, and rejects keys it was not
// asked about. Every error names the field by its full path (e.g. `studies[0].vary.step`).
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace chuteflow::pipeline {

class JsonFields {
 public:
  /// Throws WorkflowError unless `object` is a JSON object; `path` names it in messages.
  JsonFields(const nlohmann::json& object, std::string path);
  JsonFields(nlohmann::json&&, std::string) = delete;  // it keeps a reference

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
  /// A number within [min, max].
  double number(std::string_view key, double fallback, double min, double max);
  std::vector<std::string> strings(std::string_view key, std::vector<std::string> fallback);
  /// An object (empty when absent).
  nlohmann::json object(std::string_view key);

  /// Throws WorkflowError naming the first key never asked about.
  void reject_unknown() const;

 private:
  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
};

/// Throws WorkflowError "<path> = <value>: <requirement>" (the value shown short).
[[noreturn]] void throw_field_error(std::string_view path, const nlohmann::json& value,
                                    std::string_view requirement);

/// A value as a message quotes it: its JSON text, cut at 120 characters.
std::string shown(const nlohmann::json& value);

/// Deeper nesting than any chuteflow document has; refused while parsing, before anything
/// recursive (a copy, a dump, the destructor) could exhaust the stack.
inline constexpr int kMaxJsonDepth = 64;

/// Parses a JSON document strictly: at most kMaxJsonDepth levels, no key twice in one object (the
/// last would silently win), no number beyond a double. Throws WorkflowError naming `source`
/// and, where it applies, the field ("w.json: studies: duplicate key ...").
nlohmann::json parse_json_text(std::string_view text, const std::string& source);
/// parse_json_text of a file's contents; `what` ("request", or empty) and the file name the
/// source. A folder, a missing or unreadable file are refused the same way.
nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& what);

}  // namespace chuteflow::pipeline
