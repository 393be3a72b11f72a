# snn_control: the library without DDS, and the *_snn components over real Fast DDS in one process
# (plus `snnpilot weights push` and `snnpilot fly` as real processes).
snnpilot_add_gtest(NAME snn_control_tests SOURCES snn_control_test.cpp LIBS snnpilot::snn_control TIMEOUT 60)
get_property(component_libs GLOBAL PROPERTY SNNPILOT_COMPONENT_LIBS)
snnpilot_add_gtest(NAME snn_components_tests SOURCES snn_components_test.cpp
                   LIBS snnpilot_estimator_snn snnpilot_controller_snn snnpilot_merged_snn TIMEOUT 120)
target_include_directories(snn_components_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework
                                                        ${CMAKE_SOURCE_DIR}/tests/system)
add_dependencies(snn_components_tests snnpilot)
