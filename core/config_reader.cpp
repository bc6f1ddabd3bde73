#include "core/config_reader.h"

#include "core/errors.h"

#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

namespace chuteflow::core {

namespace {

std::string type_name(const nlohmann::json& value) { return value.type_name(); }

}  // namespace

void fail_field(std::string_view path, const nlohmann::json& value,
                       std::string_view requirement) {
  std::ostringstream message;
  message << path << " = " << show(value) << ": " << requirement;
  throw InputError(message.str());
}

std::string show(const nlohmann::json& value) {
  constexpr std::size_t kLimit = 120;
  std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > kLimit) {
    text = text.substr(0, kLimit) + "... (" + std::to_string(text.size()) + " characters)";
  }
  return text;
}

namespace {

/// Where the parser is, for messages: "studies[0].vary", and the keys of the open objects.
class ParsePosition {
 public:
  bool on_event(int depth, nlohmann::json::parse_event_t event, const nlohmann::json& parsed,
                const std::string& source) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (depth >= kMaxJsonDepth) {
          throw InputError(source + ": " + path_or_top() + ": nested deeper than " +
                              std::to_string(kMaxJsonDepth) + " levels");
        }
        frames_.push_back({event == Event::array_start, 0, {}, {}});
        break;
      case Event::key: {
        Frame& frame = frames_.back();
        frame.key = parsed.get<std::string>();
        if (!frame.keys.insert(frame.key).second) {
          throw InputError(source + ": " + path_or_top() +
                              ": duplicate key (a JSON object names each key once)");
        }
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        element_done();
        break;
      case Event::value:
        element_done();
        break;
    }
    return true;
  }

  /// The path of the value being read: "scene.contact.friction", "studies[0]"; "(top level)".
  std::string path_or_top() const {
    std::string path;
    for (const Frame& frame : frames_) {
      if (frame.array) {
        path += "[" + std::to_string(frame.index) + "]";
      } else if (!frame.key.empty()) {
        path += (path.empty() ? "" : ".") + frame.key;
      }
    }
    return path.empty() ? "(top level)" : path;
  }

 private:
  struct Frame {
    bool array = false;
    std::size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  void element_done() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
  std::vector<Frame> frames_;
};

}  // namespace

nlohmann::json parse_document(std::string_view text, const std::string& source) {
  ParsePosition position;
  try {
    return nlohmann::json::parse(
        text, [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
          return position.on_event(depth, event, parsed, source);
        });
  } catch (const nlohmann::json::parse_error& error) {
    throw InputError(source + ": not valid JSON: " + error.what());
  } catch (const nlohmann::json::out_of_range& error) {
    // The lexer's number overflow (406): a literal beyond a double's range, such as 1e999.
    throw InputError(source + ": " + position.path_or_top() +
                        ": a number beyond the range of a double (about 1.8e308)");
  }
}

nlohmann::json read_document(const std::filesystem::path& file, const std::string& what) {
  const std::string source = what.empty() ? file.string() : what + " " + file.string();
  std::error_code error;
  if (std::filesystem::is_directory(file, error)) {
    throw InputError(source + ": is a folder, not a JSON file");
  }
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw InputError(source + ": cannot open");
  std::ostringstream text;
  text << stream.rdbuf();
  if (stream.bad()) throw InputError(source + ": cannot read");
  return parse_document(text.str(), source);
}

ConfigReader::ConfigReader(const nlohmann::json& object, std::string path)
    : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) {
    fail_field(path_, object_, "must be an object, not " + type_name(object_));
  }
}

std::string ConfigReader::field_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool ConfigReader::has(std::string_view key) const { return object_.contains(key); }

const nlohmann::json& ConfigReader::required(std::string_view key) {
  known_.emplace(key);
  if (!object_.contains(key)) {
    throw InputError(field_path(key) + ": required field is missing");
  }
  return object_.at(std::string(key));
}

const nlohmann::json* ConfigReader::optional(std::string_view key) {
  known_.emplace(key);
  auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

std::string ConfigReader::string(std::string_view key, std::string fallback) {
  const nlohmann::json* value = optional(key);
  if (value == nullptr) return fallback;
  if (!value->is_string()) fail_field(field_path(key), *value, "must be a string");
  return value->get<std::string>();
}

std::string ConfigReader::required_string(std::string_view key) {
  const nlohmann::json& value = required(key);
  if (!value.is_string() || value.get<std::string>().empty()) {
    fail_field(field_path(key), value, "must be a non-empty string");
  }
  return value.get<std::string>();
}

bool ConfigReader::boolean(std::string_view key, bool fallback) {
  const nlohmann::json* value = optional(key);
  if (value == nullptr) return fallback;
  if (!value->is_boolean()) fail_field(field_path(key), *value, "must be true or false");
  return value->get<bool>();
}

double ConfigReader::number(std::string_view key, double fallback, double min, double max) {
  const nlohmann::json* value = optional(key);
  if (value == nullptr) return fallback;
  const double number = this->number(key, std::nullopt);
  if (number < min || number > max) {
    std::ostringstream bound;
    bound << "must satisfy " << min << " <= " << key << " <= " << max;
    fail_field(field_path(key), *value, bound.str());
  }
  return number;
}

std::vector<std::string> ConfigReader::strings(std::string_view key,
                                             std::vector<std::string> fallback) {
  const nlohmann::json* value = optional(key);
  if (value == nullptr) return fallback;
  if (!value->is_array()) fail_field(field_path(key), *value, "must be a list of strings");
  std::vector<std::string> result;
  for (std::size_t i = 0; i < value->size(); ++i) {
    const nlohmann::json& item = (*value)[i];
    if (!item.is_string()) {
      fail_field(field_path(key) + "[" + std::to_string(i) + "]", item, "must be a string");
    }
    result.push_back(item.get<std::string>());
  }
  return result;
}

const nlohmann::json& ConfigReader::object(std::string_view key) {
  static const nlohmann::json kEmpty = nlohmann::json::object();
  const nlohmann::json* value = optional(key);
  if (value == nullptr) return kEmpty;
  if (!value->is_object()) fail_field(field_path(key), *value, "must be an object");
  return *value;
}

double ConfigReader::number(std::string_view key, std::optional<double> fallback) {
  const nlohmann::json* value = fallback ? optional(key) : &required(key);
  if (value == nullptr) return *fallback;
  if (!value->is_number()) fail_field(field_path(key), *value, "must be a number");
  return value->get<double>();
}

double ConfigReader::number_or_null(std::string_view key, double fallback) {
  const nlohmann::json* value = optional(key);
  if (value == nullptr) return fallback;
  if (value->is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!value->is_number()) fail_field(field_path(key), *value, "must be a number or null");
  return value->get<double>();
}

std::int64_t ConfigReader::integer(std::string_view key, std::optional<std::int64_t> fallback) {
  const nlohmann::json* value = fallback ? optional(key) : &required(key);
  if (value == nullptr) return *fallback;
  if (!value->is_number_integer() ||
      (value->is_number_unsigned() &&
       value->get<std::uint64_t>() >
           static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))) {
    fail_field(field_path(key), *value, "must be an integer");
  }
  return value->get<std::int64_t>();
}

std::uint64_t ConfigReader::unsigned_integer(std::string_view key, std::uint64_t fallback) {
  const nlohmann::json* value = optional(key);
  if (value == nullptr) return fallback;
  if (!value->is_number_unsigned()) {
    fail_field(field_path(key), *value, "must be a non-negative integer");
  }
  return value->get<std::uint64_t>();
}

void ConfigReader::fail_choice(std::string_view key, const nlohmann::json& value,
                               const std::vector<std::string_view>& names) const {
  std::string listed;
  for (std::string_view name : names) {
    if (!listed.empty()) listed += ", ";
    listed.append("\"").append(name).append("\"");
  }
  fail_field(field_path(key), value, "must be one of " + listed);
}

std::string index_path(std::string_view parent, std::size_t index) {
  return std::string(parent) + "[" + std::to_string(index) + "]";
}

void ConfigReader::reject_unknown() const {
  for (const auto& [key, value] : object_.items()) {
    if (!known_.contains(key)) {
      std::ostringstream known;
      const char* separator = "";
      for (const std::string& name : known_) {
        known << separator << name;
        separator = ", ";
      }
      throw InputError(field_path(key) + ": unknown key (known keys here: " + known.str() +
                          ")");
    }
  }
}

}  // namespace chuteflow::core
