# System tests: real `snnpilot` processes talking over Fast DDS.
snnpilot_add_gtest(NAME system_tests
                   SOURCES multiprocess_test.cpp security_test.cpp two_hosts_test.cpp air_ground_test.cpp
                   LIBS snnpilot::framework snnpilot::snn_runtime
                   TIMEOUT 180)
target_include_directories(system_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
add_dependencies(system_tests snnpilot)

# The online loop end to end (a first-round network trained in the test, the default air and ground
# pipelines, the step test before and after): about a minute each.
snnpilot_add_gtest(NAME online_loop_tests SOURCES online_loop_test.cpp
                   LIBS snnpilot::framework snnpilot::snn_runtime
                   TIMEOUT 300)
target_include_directories(online_loop_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
add_dependencies(online_loop_tests snnpilot)

# The bad-input suite: about 140 bad inputs against the release binary, each a real process.
snnpilot_add_gtest(NAME bad_input_tests SOURCES bad_input_test.cpp LIBS snnpilot::snn_runtime TIMEOUT 300)
target_compile_definitions(bad_input_tests PRIVATE SNNPILOT_CLI="$<TARGET_FILE:snnpilot>")
add_dependencies(bad_input_tests snnpilot)
