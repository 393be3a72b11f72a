# Plain C++ mirrors of the IDL topic types (no DDS) and the Controller interface: what the simulator,
# the expert, the commander, the recorder and the SNN controllers exchange in-process.
add_library(snnpilot_types INTERFACE)
add_library(snnpilot::types ALIAS snnpilot_types)
target_include_directories(snnpilot_types INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(snnpilot_types INTERFACE cxx_std_20)
