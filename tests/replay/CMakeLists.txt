# bridge_replay: logs become topics (over real Fast DDS, one process), the open-loop run and the delay
# analysis, and `snnpilot replay` on a recorded flight with a fresh merged network.
# Like snnpilot_add_gtest, plus RUN_SERIAL: with another DDS test process starting beside it, in-process
# discovery sometimes lost the first samples (or a whole as-fast-as-possible run); these tests take ~2 s.
add_executable(replay_tests replay_test.cpp)
target_link_libraries(replay_tests PRIVATE snnpilot_bridge_replay snnpilot::replay snnpilot::recorder GTest::gtest GTest::gmock
                                           GTest::gtest_main nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(replay_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
add_dependencies(replay_tests snnpilot)
target_compile_definitions(replay_tests PRIVATE SNNPILOT_CLI="$<TARGET_FILE:snnpilot>"
                                               SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}"
                                               SNNPILOT_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(replay_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
