# The header must stay plain C99 (a Crazyflie app is C): compile a C file that uses all of it.
add_library(protocol_c99_check OBJECT c99_check.c)
set_target_properties(protocol_c99_check PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(protocol_c99_check PRIVATE -Wpedantic -Werror)
target_link_libraries(protocol_c99_check PRIVATE snnpilot::protocol)

snnpilot_add_gtest(NAME protocol_tests SOURCES protocol_test.cpp $<TARGET_OBJECTS:protocol_c99_check>
                   LIBS snnpilot::protocol TIMEOUT 120)

# libFuzzer target, built with clang where clang's fuzzer runtime is installed. A short run is a test.
find_program(CLANGXX clang++)
if(CLANGXX)
  set(probe ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp)
  file(WRITE ${probe} "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
  execute_process(COMMAND ${CLANGXX} -fsanitize=fuzzer ${probe} -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
                  RESULT_VARIABLE fuzz_rc OUTPUT_QUIET ERROR_QUIET)
endif()
if(CLANGXX AND fuzz_rc EQUAL 0)
  set(fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/protocol_fuzz)
  add_custom_command(
    OUTPUT ${fuzz_bin}
    COMMAND ${CLANGXX} -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined
            -I${CMAKE_SOURCE_DIR}/bridge_crazyflie/protocol/include ${CMAKE_CURRENT_SOURCE_DIR}/protocol_fuzz.cpp
            -o ${fuzz_bin}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/protocol_fuzz.cpp
            ${CMAKE_SOURCE_DIR}/bridge_crazyflie/protocol/include/snnpilot/protocol/deck_uart.h
    COMMENT "libFuzzer target protocol_fuzz (clang)")
  add_custom_target(protocol_fuzz ALL DEPENDS ${fuzz_bin})
  add_test(NAME protocol.fuzz COMMAND ${fuzz_bin} -runs=200000 -max_len=512 -seed=1)
  set_tests_properties(protocol.fuzz PROPERTIES TIMEOUT 300 LABELS fuzz)
else()
  message(STATUS "clang++ with libFuzzer not found: the protocol fuzz target is not built")
endif()
