# snn_control: the library without DDS, and the *_snn components over real Fast DDS in one process
# (plus `snnpilot weights push` and `snnpilot fly` as real processes).
snnpilot_add_gtest(NAME snn_control_tests SOURCES snn_control_test.cpp alloc_test.cpp LIBS snnpilot::snn_control TIMEOUT 60)
snnpilot_add_gtest(NAME snn_components_tests SOURCES snn_components_test.cpp snn_loop_test.cpp
                   LIBS snnpilot_estimator_snn snnpilot_controller_snn snnpilot_merged_snn snnpilot_bridge_sim
                        snnpilot_commander_component snnpilot_expert_component snnpilot_assurance_component
                        snnpilot_flight snnpilot::sim snnpilot::commander TIMEOUT 120)
target_include_directories(snn_components_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework
                                                        ${CMAKE_SOURCE_DIR}/tests/system)
add_dependencies(snn_components_tests snnpilot)
