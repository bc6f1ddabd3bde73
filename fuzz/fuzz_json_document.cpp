// libFuzzer target: the strict JSON reader every workflow, stage request and config file goes
// through (core/config_reader.h parse_document: depth limit, duplicate keys, number overflow),
// followed by what a reader does with the document (a copy, a field-by-field walk, a message
// quoting a value). Any bytes either parse or throw core::InputError.
#include "core/config_reader.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const nlohmann::json document = chuteflow::core::parse_document(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    const nlohmann::json copy = document;
    chuteflow::core::show(copy);
    if (copy.is_object()) {
      chuteflow::core::ConfigReader fields(copy, "");
      for (const auto& [key, value] : copy.items()) {
        if (value.is_object()) fields.object(key);
      }
      fields.reject_unknown();
    }
  } catch (const chuteflow::core::InputError&) {
  }
  return 0;
}
