# The runtime-assurance switch, the held shadow expert and the ground link over real Fast DDS (components in one process), and the
# one rate-error definition they share with the in-process SimLoop.
snnpilot_add_gtest(NAME assurance_tests SOURCES assurance_test.cpp
                   LIBS snnpilot_assurance_component snnpilot_ground_link_component snnpilot_expert_component
                        snnpilot::expert
                   TIMEOUT 120)
target_include_directories(assurance_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/framework)
