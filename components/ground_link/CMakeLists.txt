# ground_link: the air side's view of the ground station's setpoints (DDS component).
snnpilot_add_component(NAME snnpilot_ground_link_component SOURCES ground_link.cpp)
snnpilot_param_schema(TARGET snnpilot_ground_link_component SCHEMA params.xml
                      HEADER snnpilot/ground_link/ground_link_params.hpp)
