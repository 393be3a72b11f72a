# pipeline: the paper's method as stages over files (train, merge, prune, the robustness table, the report)
# and `snnpilot demo`'s orchestration. No DDS: the flight stages (flights/), the trainer, snn_runtime.
add_subdirectory(flights)

add_library(snnpilot_pipeline STATIC src/learn.cpp src/demo.cpp src/demo_parts.cpp
            src/demo_figures.cpp src/demo_checks.cpp src/demo_report.cpp src/integrator_task.cpp
                                     src/robustness.cpp)
add_library(snnpilot::pipeline ALIAS snnpilot_pipeline)
target_include_directories(snnpilot_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_pipeline PUBLIC snnpilot::flights snnpilot::flight snnpilot::snn_control snnpilot::trainer
                                               snnpilot::replay snnpilot::recorder snnpilot::commander
                                               snnpilot::sim snnpilot::expert snnpilot::deploy_teensy
                                               snnpilot::snn_runtime snnpilot::common)
target_compile_definitions(snnpilot_pipeline PRIVATE SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}")
snnpilot_expose(snnpilot_pipeline)
