# The trainer component: `sample` → append-only dataset on disk → background training → `weights`.
snnpilot_add_component(NAME snnpilot_trainer_component SOURCES trainer_component.cpp LIBS snnpilot::trainer)
