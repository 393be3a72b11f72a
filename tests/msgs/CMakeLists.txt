snnpilot_add_gtest(NAME msgs_tests SOURCES msgs_test.cpp LIBS snnpilot::framework)
