# The component framework: lifecycle, typed pub/sub over the generated types, QoS profiles, registry,
# the pipeline container.
add_library(snnpilot_framework STATIC src/component.cpp src/container.cpp src/executor.cpp src/log.cpp
                                      src/participant.cpp src/qos.cpp src/registry.cpp
                                      src/security.cpp src/status_monitor.cpp)
add_library(snnpilot::framework ALIAS snnpilot_framework)
target_include_directories(snnpilot_framework PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_framework PUBLIC snnpilot::msgs snnpilot::common snnpilot::types fastrtps fastcdr
                                                 Threads::Threads)
target_compile_definitions(snnpilot_framework PRIVATE SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}")
snnpilot_expose(snnpilot_framework)

# Hello components: the smallest pipeline (pipelines/hello.xml), and a test fixture for the framework.
snnpilot_add_component(NAME snnpilot_hello SOURCES src/hello.cpp)
snnpilot_param_schema(TARGET snnpilot_hello SCHEMA hello_talker_params.xml
                      HEADER snnpilot/framework/hello_talker_params.hpp)
snnpilot_param_schema(TARGET snnpilot_hello SCHEMA hello_listener_params.xml
                      HEADER snnpilot/framework/hello_listener_params.hpp)
