# bridge_replay: a recorded Crazyflie log (bridge_crazyflie/replay) played onto the topics.
snnpilot_add_component(NAME snnpilot_bridge_replay SOURCES bridge_replay.cpp LIBS snnpilot::replay)
snnpilot_param_schema(TARGET snnpilot_bridge_replay SCHEMA params.xml
                      HEADER snnpilot/bridge_replay/bridge_replay_params.hpp)
