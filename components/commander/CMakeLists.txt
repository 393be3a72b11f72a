# commander: setpoint profiles and disturbance injection (flight/commander) as a DDS component.
snnpilot_add_component(NAME snnpilot_commander_component SOURCES commander_component.cpp
                       LIBS snnpilot::commander snnpilot::sim)
