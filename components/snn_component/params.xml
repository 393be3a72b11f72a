<?xml version="1.0"?>
<!-- What every *_snn component (estimator_snn, controller_snn, merged_snn) is configured with: paramgen
     (common/gen) makes SnnParams and its declaration table from this file. -->
<params struct="SnnParams" namespace="snnpilot::snn_control" binding="snn_binding"
        doc="What every *_snn component is configured with.">
  <include header="snnpilot/snn/network.hpp"/>
  <string name="model" member="model" required="true" doc="the .snnw weights flown from configure until a newer blob arrives on `weights`"/>
  <string name="public_key" member="public_key" default="" doc="Ed25519 public key file (snnpilot keygen): when set, every blob (the model file too) must be signed by it; empty: signatures are not checked"/>
  <enum name="step_mode" member="step_mode" type="snn::StepMode" names="snn::kStepModeNames" default="event" doc="inference path: event (spiking columns only) or dense"/>
  <bool name="inline_inputs" member="inline_inputs" default="true" doc="step on the thread that delivers imu/setpoint/attitude (saves a thread wake-up per message, ~10-80 us); false: queue them to the component's executor thread"/>
  <double name="imu_deadline_ms" member="imu_deadline_ms" default="50.0" unit="ms" min="0.0" max="10000.0" doc="an imu stream silent this long (after it started) is stale input; 0: no deadline"/>
  <double name="max_abs_gyro_dps" member="max_abs_gyro_dps" default="2100.0" unit="deg/s" min="1.0" max="1e5" doc="|gyro| above this is stale input (MPU-9250 full range 2000 deg/s + 5 %: saturation flies)"/>
  <double name="max_abs_acc_g" member="max_abs_acc_g" default="16.8" unit="g" min="0.1" max="1e4" doc="|acc| above this is stale input (MPU-9250 full range 16 g + 5 %)"/>
</params>
