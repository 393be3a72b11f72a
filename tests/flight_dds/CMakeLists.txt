# The closed loop over Fast DDS: bridge_sim, commander, expert, recorder components in one process.
snnpilot_add_gtest(NAME flight_dds_tests SOURCES lockstep_test.cpp
                   LIBS snnpilot_bridge_sim snnpilot_commander_component snnpilot_expert_component
                        snnpilot_recorder_component snnpilot_flight snnpilot::sim snnpilot::expert snnpilot::commander
                        snnpilot::recorder
                   TIMEOUT 120)
target_include_directories(flight_dds_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
