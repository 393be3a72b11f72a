# commander: setpoint profiles and disturbance injection (flight/commander) as a DDS component.
snnpilot_add_component(NAME snnpilot_commander_component SOURCES commander_component.cpp
                       LIBS snnpilot::commander snnpilot::sim)
snnpilot_param_schema(TARGET snnpilot_commander_component SCHEMA params.xml
                      HEADER snnpilot/commander/commander_component_params.hpp)
