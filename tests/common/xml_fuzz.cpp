// libFuzzer: any bytes as an XML file through xml::load and read_params (the simulator, randomisation and
// recipe files all go this way). Bad input may only end in snnpilot::Error.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/common/xml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = snnpilot::test::fuzz_input_file(data, size, ".xml");
  try {
    const auto doc = snnpilot::xml::load(path, "");
    snnpilot::xml::read_params(doc, doc.root());
  } catch (const snnpilot::Error&) {
  }
  return 0;
}
