snnpilot_add_gtest(NAME commander_tests SOURCES commander_test.cpp LIBS snnpilot::commander TIMEOUT 60)
