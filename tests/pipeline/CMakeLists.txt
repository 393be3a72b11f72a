snnpilot_add_gtest(NAME pipeline_tests SOURCES demo_test.cpp integrator_task_test.cpp randomize_record_test.cpp robustness_test.cpp bias_rejection_test.cpp priors_test.cpp LIBS snnpilot::pipeline TIMEOUT 120)
# The integrator-task command tests run the real `snnpilot` binary.
add_dependencies(pipeline_tests snnpilot)
target_compile_definitions(pipeline_tests PRIVATE SNNPILOT_CLI="$<TARGET_FILE:snnpilot>")
