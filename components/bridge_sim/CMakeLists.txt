# bridge_sim: the simulated Crazyflie (bridge_crazyflie/sim) as a DDS component, lockstep or realtime.
snnpilot_add_component(NAME snnpilot_bridge_sim SOURCES bridge_sim.cpp LIBS snnpilot::sim snnpilot::commander)
snnpilot_param_schema(TARGET snnpilot_bridge_sim SCHEMA params.xml HEADER snnpilot/bridge_sim/bridge_sim_params.hpp)
