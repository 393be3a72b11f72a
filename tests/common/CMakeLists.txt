snnpilot_add_gtest(NAME common_tests SOURCES file_test.cpp params_test.cpp LIBS snnpilot::common)
