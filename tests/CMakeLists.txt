include(GoogleTest)
# Every tests/<folder>/*_test.cc is one GoogleTest executable.
get_property(layers GLOBAL PROPERTY ARMGUARD_LAYERS)
# Tests that run a servo loop against the Galil emulator in real time, or
# time the guard's planner thread against the wall clock.
set(realtime_tests chain_hardware_cli_test chain_hardware_test galil_axes_test hardware_diagram_test hardware_stops_test armguard_hardware_test galil_arm_driver_test
                   galil_emulator_test guard_planner_test chain_guard_planner_test servo_rate_test)
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir})
    file(GLOB tests CONFIGURE_DEPENDS ${dir}/*_test.cc)
    foreach(test_source ${tests})
      get_filename_component(test_name ${test_source} NAME_WE)
      set(realtime)
      if(test_name IN_LIST realtime_tests)
        set(realtime REALTIME)
      endif()
      armguard_add_test(${test_name} ${test_source} ${realtime} ${layers} PkgConfig::MPFR)
    endforeach()
  endif()
endforeach()

# Fuzz targets' replays (and, with ARMGUARD_FUZZ, the fuzzers themselves).
add_subdirectory(fuzz)

# Install into a temporary prefix and build a consumer project against it.
add_test(NAME install_consumer_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_SOURCE_DIR})
set_tests_properties(install_consumer_test PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
