# The recorder as a plain library: training samples to CSV (Crazyflie log names), and readers for
# such files (ours and real logs). No DDS (the component is components/recorder).
add_library(snnpilot_recorder STATIC src/csv.cpp src/dataset.cpp)
add_library(snnpilot::recorder ALIAS snnpilot_recorder)
target_include_directories(snnpilot_recorder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_recorder PUBLIC snnpilot::types snnpilot::common)
snnpilot_expose(snnpilot_recorder)
