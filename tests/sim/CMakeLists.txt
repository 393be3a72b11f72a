snnpilot_add_gtest(NAME sim_tests SOURCES mixer_test.cpp lpf2p_test.cpp simulator_test.cpp disturbances_test.cpp
                   randomize_test.cpp LIBS snnpilot::sim TIMEOUT 60)
