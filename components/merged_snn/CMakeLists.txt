snnpilot_add_component(NAME snnpilot_merged_snn SOURCES merged_snn.cpp LIBS snnpilot::snn_component)
