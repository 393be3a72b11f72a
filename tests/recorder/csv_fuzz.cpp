// libFuzzer: any bytes as a CSV file through the generic reader, the time check and the flight-log reader.
// Bad input may only end in snnpilot::Error; ASan/UBSan catch any read past a buffer, a crash or a leak.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/recorder/csv.hpp"
#include "snnpilot/recorder/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = snnpilot::test::fuzz_input_file(data, size, ".csv");
  try {
    const auto csv = snnpilot::recorder::read_numeric_csv(path);
    snnpilot::recorder::check_timestamps(csv);
  } catch (const snnpilot::Error&) {
  }
  try {
    snnpilot::recorder::read_flight_csv(path);
  } catch (const snnpilot::Error&) {
  }
  return 0;
}
