# Component tests over real Fast DDS participants (shared memory + UDP on loopback), in one process.
get_property(component_libs GLOBAL PROPERTY SNNPILOT_COMPONENT_LIBS)
snnpilot_add_gtest(NAME framework_tests SOURCES framework_test.cpp container_test.cpp executor_test.cpp
                   inline_dispatch_test.cpp security_options_test.cpp status_monitor_test.cpp
                   LIBS snnpilot::framework snnpilot_hello TIMEOUT 120)
