# bridge_serial: the UART link to the deck (bridge_crazyflie/serial) as a DDS component.
snnpilot_add_component(NAME snnpilot_bridge_serial SOURCES bridge_serial.cpp LIBS snnpilot::serial)
snnpilot_param_schema(TARGET snnpilot_bridge_serial SCHEMA params.xml
                      HEADER snnpilot/bridge_serial/bridge_serial_params.hpp)
