<?xml version="1.0"?>
<!-- A schema compiled into common_tests: every kind of declaration paramgen knows, used by paramgen_test.cpp. -->
<params struct="SampleParams" namespace="snnpilot::test" binding="sample_binding" doc="Parameters of the paramgen test.">
  <include header="snnpilot/common/error.hpp"/>
  <enumtype name="Role" values="deck|crazyflie" doc="which end of the link"/>
  <string name="device" member="device" required="true" doc="a device that must be given"/>
  <int name="retries" member="retries" default_constant="SNNPILOT_TEST_RETRIES" min="1" max="10" doc="a default from a constant"/>
  <enum name="role" member="role" type="Role" names="kRoleNames" default="crazyflie" doc="an enum of the schema"/>
  <double name="gain" member="gain" default="0.5" unit="1/s" min="0" max="2" doc="a plain number"/>
</params>
