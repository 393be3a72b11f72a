# bridge_replay: logs become topics (over real Fast DDS, one process), the open-loop run and the delay
# analysis, and `snnpilot replay` on a recorded flight with a fresh merged network.
snnpilot_add_gtest(NAME replay_tests SOURCES replay_test.cpp
                   LIBS snnpilot_bridge_replay snnpilot::replay snnpilot::recorder TIMEOUT 120)
target_include_directories(replay_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
add_dependencies(replay_tests snnpilot)
target_compile_definitions(replay_tests PRIVATE SNNPILOT_CLI="$<TARGET_FILE:snnpilot>")
