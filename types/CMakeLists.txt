# Plain types every library exchanges in-process, without DDS: the message structs generated from idl/
# (snnpilot::plain_msgs), the Controller interface and the seeded Rng.
add_library(snnpilot_types INTERFACE)
add_library(snnpilot::types ALIAS snnpilot_types)
target_include_directories(snnpilot_types INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(snnpilot_types INTERFACE snnpilot::plain_msgs)
target_compile_features(snnpilot_types INTERFACE cxx_std_20)
