// libFuzzer: any bytes as a .snnw blob through validate_blob(), which never throws and never reads out of
// bounds; ASan/UBSan catch any read past a buffer or undefined behaviour, libFuzzer any crash or leak.
#include <cstddef>
#include <cstdint>
#include <span>

#include "snnpilot/snn/blob.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto r = snnpilot::snn::validate_blob(std::span<const std::uint8_t>(data, size));
  if (r.ok() && !r.params) __builtin_trap();  // a valid blob always gives its parameters
  return 0;
}
