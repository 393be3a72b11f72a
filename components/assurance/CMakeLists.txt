# assurance: the runtime-assurance switch between the SNN's torque and the shadow expert's (DDS component).
snnpilot_add_component(NAME snnpilot_assurance_component SOURCES assurance.cpp LIBS snnpilot::expert)
snnpilot_param_schema(TARGET snnpilot_assurance_component SCHEMA params.xml
                      HEADER snnpilot/assurance/assurance_params.hpp)
