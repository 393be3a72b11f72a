# flight: the in-process closed loop (SimLoop: simulator + commander + any Controller, shadow expert,
# fallback, disturbances), the step-test metrics, and small writers for figures (SVG plots, JSON).
add_library(snnpilot_flight STATIC src/sim_loop.cpp src/metrics.cpp src/svg_plot.cpp src/json.cpp)
add_library(snnpilot::flight ALIAS snnpilot_flight)
target_include_directories(snnpilot_flight PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_flight PUBLIC snnpilot::sim snnpilot::expert snnpilot::commander snnpilot::common
                      nlohmann_json::nlohmann_json)
snnpilot_expose(snnpilot_flight)
