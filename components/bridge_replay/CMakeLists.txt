# bridge_replay: a recorded Crazyflie log (bridge_crazyflie/replay) played onto the topics.
snnpilot_add_component(NAME snnpilot_bridge_replay SOURCES bridge_replay.cpp LIBS snnpilot::replay)
