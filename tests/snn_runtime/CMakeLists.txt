# Unit tests of snn_runtime. Like snnpilot_add_gtest, but every ctest is named `snn_runtime.<Suite>.<Test>`
# so `ctest -R snn` selects exactly this module.
add_executable(snn_runtime_tests
  test_lif.cpp test_network.cpp test_merge.cpp test_blob.cpp test_prune.cpp test_hot_swap.cpp test_cli.cpp)
target_include_directories(snn_runtime_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
target_link_libraries(snn_runtime_tests PRIVATE snnpilot::snn_runtime GTest::gtest GTest::gtest_main Threads::Threads)
# The CLI tests run the real `snnpilot` binary.
add_dependencies(snn_runtime_tests snnpilot)
target_compile_definitions(snn_runtime_tests PRIVATE SNNPILOT_CLI="$<TARGET_FILE:snnpilot>"
                                                     SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}")
gtest_discover_tests(snn_runtime_tests TEST_PREFIX "snn_runtime." DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS snn_runtime)
