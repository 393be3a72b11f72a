snnpilot_add_gtest(NAME flight_tests SOURCES closed_loop_test.cpp metrics_test.cpp LIBS snnpilot::flight TIMEOUT 60)
