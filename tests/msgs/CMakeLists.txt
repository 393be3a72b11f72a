snnpilot_add_gtest(NAME msgs_tests SOURCES msgs_test.cpp idlgen_test.cpp LIBS snnpilot::framework)
target_compile_definitions(msgs_tests PRIVATE SNNPILOT_IDLGEN="$<TARGET_FILE:snnpilot_idlgen>")
add_dependencies(msgs_tests snnpilot_idlgen)
