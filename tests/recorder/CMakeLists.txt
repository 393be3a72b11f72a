snnpilot_add_gtest(NAME recorder_tests SOURCES recorder_test.cpp LIBS snnpilot::recorder TIMEOUT 60)
