# The component framework first, then the components: each wraps a library of a lower layer for DDS.
foreach(dir IN ITEMS framework snn_component expert commander recorder estimator_snn controller_snn merged_snn
                 assurance ground_link bridge_sim bridge_replay bridge_serial trainer)
  add_subdirectory(${dir})
endforeach()
