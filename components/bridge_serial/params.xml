<?xml version="1.0"?>
<!-- The bridge_serial component's parameters: paramgen (common/gen) makes SerialBridgeParams and its
     declaration table from this file. -->
<params struct="SerialBridgeParams" namespace="snnpilot::serial" binding="serial_binding"
        doc="What the bridge_serial component is configured with: the UART, the role and the link's limits.">
  <include header="snnpilot/protocol/deck_uart.h"/>
  <enumtype name="Role" values="deck|crazyflie" doc="Which end of the UART link the host plays."/>
  <string name="device" member="device" required="true" doc="serial device, e.g. /dev/ttyUSB0 (or a pty for tests)"/>
  <int name="baud" member="baud" default_constant="SNN_DECK_BAUD" unit="baud" min="9600" max="3000000" doc="UART rate (the deck uses 460800)"/>
  <enum name="role" member="role" type="Role" names="kRoleNames" default="deck" doc="which end the host plays"/>
  <int name="reply_timeout_us" member="reply_timeout_us" type="std::int64_t" default="1500" unit="us" min="100" max="100000" doc="how long a step waits for its torque (deck) or the deck's reply (crazyflie)"/>
  <int name="silent_timeout_ms" member="silent_timeout_ms" type="std::int64_t" default="200" unit="ms" min="10" max="60000" doc="no valid frame for this long: the peer is silent"/>
  <double name="max_gyro_dps" member="max_gyro_dps" default="2000" unit="deg/s" min="1" max="1e5" doc="a decoded gyro beyond this is refused as out of range"/>
  <double name="max_acc_g" member="max_acc_g" default="16" unit="g" min="0.1" max="1e3" doc="a decoded accelerometer beyond this is refused"/>
</params>
