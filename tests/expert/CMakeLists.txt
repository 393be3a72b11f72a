snnpilot_add_gtest(NAME expert_tests SOURCES pid_test.cpp sensfusion6_test.cpp expert_test.cpp fallback_test.cpp LIBS snnpilot::expert TIMEOUT 60)
