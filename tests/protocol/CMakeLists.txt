# The header must stay plain C99 (a Crazyflie app is C): compile a C file that uses all of it.
add_library(protocol_c99_check OBJECT c99_check.c)
set_target_properties(protocol_c99_check PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(protocol_c99_check PRIVATE -Wpedantic -Werror)
target_link_libraries(protocol_c99_check PRIVATE snnpilot::protocol)

snnpilot_add_gtest(NAME protocol_tests SOURCES protocol_test.cpp $<TARGET_OBJECTS:protocol_c99_check>
                   LIBS snnpilot::protocol TIMEOUT 120)

# libFuzzer target (cmake/SnnpilotHelpers.cmake snnpilot_add_fuzz). A short run is a test.
snnpilot_add_fuzz(NAME protocol.fuzz
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/protocol_fuzz.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/bridge_crazyflie/protocol/include
  ARGS -runs=200000 -max_len=512 -seed=1)
