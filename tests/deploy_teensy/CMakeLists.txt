# deploy_teensy: the generated firmware against snn_runtime (host build with g++), the Cortex-M7 cross-build
# and the qemu instruction count. The ARM tools are required (scripts/install-deps installs them): a test
# whose tool is missing fails with the fix, it does not skip.
find_program(SNNPILOT_ARM_GCC arm-none-eabi-gcc)
find_program(SNNPILOT_QEMU_ARM qemu-system-arm)
snnpilot_add_gtest(NAME deploy_teensy_tests SOURCES deploy_teensy_test.cpp
                   LIBS snnpilot::deploy_teensy snnpilot::protocol snnpilot::flight snnpilot::recorder ${CMAKE_DL_LIBS} TIMEOUT 120)
target_compile_definitions(deploy_teensy_tests PRIVATE SNNPILOT_HOST_CXX="${CMAKE_CXX_COMPILER}")
# The CLI test runs the real `snnpilot` binary.
add_dependencies(deploy_teensy_tests snnpilot)
target_compile_definitions(deploy_teensy_tests PRIVATE SNNPILOT_CLI="$<TARGET_FILE:snnpilot>")
