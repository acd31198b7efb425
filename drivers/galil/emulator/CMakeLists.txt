# armguard-galil-sim: the emulated Galil controller with an arm behind it
# (drivers/galil/galil_emulator.h); its main() stays out of the driver
# library's glob.
add_executable(armguard-galil-sim main.cc)
# --scenario reads scenario files with the CLI's parser.
target_link_libraries(armguard-galil-sim PRIVATE armguard_drivers armguard_cli
                      Boost::program_options)
armguard_set_warnings(armguard-galil-sim)

# armguard-galil-loop: the driver's loop statistics over a run (emulator or
# a real controller).
add_executable(armguard-galil-loop loop_main.cc)
target_link_libraries(armguard-galil-loop PRIVATE armguard_drivers Boost::program_options)
armguard_set_warnings(armguard-galil-loop)

# galil_arm_driver_test, hardware_diagram_test, armguard_hardware_test and
# chain_hardware_cli_test run
# armguard-galil-sim as a child process (to kill it mid-run): build it with
# them. armguard_hardware_test also runs the armguard executable. The tests
# are declared after this directory, hence the deferred call.
function(armguard_galil_test_dependencies)
  foreach(test galil_arm_driver_test hardware_diagram_test armguard_hardware_test
               chain_hardware_cli_test galil_axes_test)
    if(TARGET ${test})
      add_dependencies(${test} armguard-galil-sim)
    endif()
  endforeach()
  if(TARGET armguard_hardware_test AND TARGET armguard)
    target_compile_definitions(armguard_hardware_test
      PRIVATE ARMGUARD_EXECUTABLE="$<TARGET_FILE:armguard>")
    add_dependencies(armguard_hardware_test armguard)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL armguard_galil_test_dependencies)
