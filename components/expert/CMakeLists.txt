# expert: the Crazyflie flight stack (flight/expert) as a DDS component.
snnpilot_add_component(NAME snnpilot_expert_component SOURCES expert_component.cpp LIBS snnpilot::expert)
snnpilot_param_schema(TARGET snnpilot_expert_component SCHEMA params.xml
                      HEADER snnpilot/expert/expert_component_params.hpp)
