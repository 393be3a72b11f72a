// libFuzzer: any bytes as an XML file through xml::load and read_params (the simulator, randomisation and
// recipe files all go this way). Bad input may only end in snnpilot::Error.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/xml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/snnpilot_xml_fuzz_" + std::to_string(::getpid()) + ".xml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const auto doc = snnpilot::xml::load(path, "");
    snnpilot::xml::read_params(doc, doc.root());
  } catch (const snnpilot::Error&) {
  }
  return 0;
}
