# System tests: real `snnpilot` processes talking over Fast DDS.
snnpilot_add_gtest(NAME system_tests
                   SOURCES multiprocess_test.cpp security_test.cpp two_hosts_test.cpp air_ground_test.cpp
                   LIBS snnpilot::framework snnpilot::snn_runtime
                   TIMEOUT 180)
target_include_directories(system_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
add_dependencies(system_tests snnpilot)
