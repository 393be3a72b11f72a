snnpilot_add_gtest(NAME serial_tests SOURCES serial_test.cpp LIBS snnpilot_bridge_serial snnpilot::serial util
                   TIMEOUT 180)
target_include_directories(serial_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
