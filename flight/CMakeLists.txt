# The flight stack without DDS: the expert, the commander, the recorder's dataset files, the SNN
# controllers and the in-process closed loop. The components in components/ wrap them for DDS.
foreach(dir IN ITEMS expert commander recorder snn_control loop)
  add_subdirectory(${dir})
endforeach()
