# The layers of the build, lowest first, and the check that arrows point one way: a library may link
# libraries of its own layer or below, never above. The top-level README draws them.
#   base       plain types and plumbing, no maths, no middleware
#   runtime    the networks (snn_runtime)
#   libraries  what runs without DDS: training, the simulator and the bridges' backends, the flight stack
#              (expert, commander, dataset, SNN controllers, in-process loop), the flight stages (record,
#              step tests), the firmware generator
#   dds        the topic types, the component framework and every component
#   pipeline   the paper's method as stages over files (the demo, the robustness table, the report)
set(SNNPILOT_LAYERS base runtime libraries dds pipeline)
set(SNNPILOT_LAYER_base snnpilot_common snnpilot_plain_msgs snnpilot_types snnpilot_protocol)
set(SNNPILOT_LAYER_runtime snnpilot_snn_runtime)
set(SNNPILOT_LAYER_libraries snnpilot_trainer snnpilot_sim snnpilot_replay snnpilot_serial snnpilot_expert
    snnpilot_commander snnpilot_recorder snnpilot_flight snnpilot_snn_control snnpilot_flights snnpilot_deploy_teensy)
set(SNNPILOT_LAYER_dds snnpilot_msgs snnpilot_framework snnpilot_snn_component)
set(SNNPILOT_LAYER_pipeline snnpilot_pipeline)

# snnpilot_check_layers(): run after every module is added. Fails the configure step naming the library,
# its layer, the library it links and that one's layer; and names a project library that has no layer.
function(snnpilot_check_layers)
  get_property(components GLOBAL PROPERTY SNNPILOT_COMPONENT_LIBS)
  foreach(c IN LISTS components)
    if(NOT c IN_LIST SNNPILOT_LAYER_pipeline)
      list(APPEND SNNPILOT_LAYER_dds ${c})
    endif()
  endforeach()
  set(rank 0)
  foreach(layer IN LISTS SNNPILOT_LAYERS)
    foreach(t IN LISTS SNNPILOT_LAYER_${layer})
      if(NOT TARGET ${t})
        message(FATAL_ERROR "cmake/SnnpilotLayers.cmake: layer `${layer}` names `${t}`, which is not a target")
      endif()
      set(rank_of_${t} ${rank})
      set(layer_of_${t} ${layer})
    endforeach()
    math(EXPR rank "${rank} + 1")
  endforeach()
  get_property(libs GLOBAL PROPERTY SNNPILOT_LIBS)
  foreach(t IN LISTS libs components)
    if(NOT DEFINED rank_of_${t})
      message(FATAL_ERROR "${t} has no layer: add it to one of the lists in cmake/SnnpilotLayers.cmake")
    endif()
  endforeach()
  foreach(layer IN LISTS SNNPILOT_LAYERS)
    foreach(t IN LISTS SNNPILOT_LAYER_${layer})
      set(deps)
      foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
        get_target_property(d ${t} ${prop})
        if(d)
          list(APPEND deps ${d})
        endif()
      endforeach()
      foreach(d IN LISTS deps)
        if(NOT TARGET ${d})
          continue()
        endif()
        get_target_property(real ${d} ALIASED_TARGET)
        if(real)
          set(d ${real})
        endif()
        if(DEFINED rank_of_${d} AND rank_of_${d} GREATER rank_of_${t})
          message(FATAL_ERROR "${t} (layer ${layer_of_${t}}) links ${d} (layer ${layer_of_${d}}): a layer may "
                              "use only its own and the ones below (cmake/SnnpilotLayers.cmake). Move what "
                              "${t} needs down, or move ${t} up.")
        endif()
      endforeach()
    endforeach()
  endforeach()
endfunction()
