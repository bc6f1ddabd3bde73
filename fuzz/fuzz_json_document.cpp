// libFuzzer target: the strict JSON reader every workflow, stage request and config file goes
// through (pipeline/json_fields.h parse_json_text: depth limit, duplicate keys, number
// overflow), followed by what a reader does with the document (a copy, a field-by-field walk,
// a message quoting a value). Any bytes either parse or throw WorkflowError.
#include "pipeline/errors.h"
#include "pipeline/json_fields.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using chuteflow::pipeline::WorkflowError;
  try {
    const nlohmann::json document = chuteflow::pipeline::parse_json_text(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    const nlohmann::json copy = document;
    chuteflow::pipeline::shown(copy);
    if (copy.is_object()) {
      chuteflow::pipeline::JsonFields fields(copy, "");
      for (const auto& [key, value] : copy.items()) {
        if (value.is_object()) fields.object(key);
      }
      fields.reject_unknown();
    }
  } catch (const WorkflowError&) {
  }
  return 0;
}
