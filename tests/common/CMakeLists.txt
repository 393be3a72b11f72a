snnpilot_add_gtest(NAME common_tests SOURCES params_test.cpp LIBS snnpilot::common)
