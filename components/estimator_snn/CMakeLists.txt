snnpilot_add_component(NAME snnpilot_estimator_snn SOURCES estimator_snn.cpp LIBS snnpilot::snn_component)
