# The trainer component: `sample` → append-only dataset on disk → background training → `weights`.
# The closed-loop check of a candidate flies the in-process simulator's step test (snnpilot::flights, pipeline/flights).
snnpilot_add_component(NAME snnpilot_trainer_component SOURCES trainer_component.cpp
                       LIBS snnpilot::trainer snnpilot::flights snnpilot::snn_control)
target_compile_definitions(snnpilot_trainer_component PRIVATE SNNPILOT_SOURCE_DIR="${SNNPILOT_SOURCE_DIR}")
snnpilot_param_schema(TARGET snnpilot_trainer_component SCHEMA params.xml
                      HEADER snnpilot/trainer/trainer_component_params.hpp)
