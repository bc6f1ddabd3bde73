// libFuzzer target: the flow stage's checkpoint reader (pipeline/stages/flow_checkpoint.h). Any
// bytes either decode or throw dem::SerializationError; anything else (a crash, another
// exception, a sanitizer report) is a finding.
#include "pipeline/stages/flow_checkpoint.h"

#include "dem/errors.h"

#include <cstddef>
#include <cstdint>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    chuteflow::pipeline::decode_checkpoint(std::as_bytes(std::span(data, size)));
  } catch (const chuteflow::dem::SerializationError&) {
  }
  return 0;
}
