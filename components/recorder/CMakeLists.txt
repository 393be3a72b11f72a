# recorder: training samples to the dataset's CSV files (flight/recorder) as a DDS component.
snnpilot_add_component(NAME snnpilot_recorder_component SOURCES recorder_component.cpp LIBS snnpilot::recorder)
