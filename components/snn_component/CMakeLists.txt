# snn_component: SnnComponent, the DDS body that estimator_snn, controller_snn and merged_snn share
# around flight/snn_control's stages (topics, hot swap, status).
add_library(snnpilot_snn_component STATIC snn_component.cpp)
add_library(snnpilot::snn_component ALIAS snnpilot_snn_component)
target_include_directories(snnpilot_snn_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_snn_component PUBLIC snnpilot::framework snnpilot::snn_control)
snnpilot_param_schema(TARGET snnpilot_snn_component SCHEMA params.xml
                      HEADER snnpilot/snn_control/snn_component_params.hpp)
