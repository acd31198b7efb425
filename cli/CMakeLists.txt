# The `armguard` command (issue 5): a library with everything testable
# (scenario files, outputs, campaigns, subcommands) and a thin executable.
find_package(nlohmann_json 3 REQUIRED CONFIG)

# Every cli/*.cc but the executable's main. Scenario files: scenario_parser.cc
# (the document), scenario_reader.cc (YAML keys, duplicates, places),
# scenario_tables.cc (each regular section's fields), scenario_sections.cc and
# scenario_hardware_section.cc (reading the sections), scenario_checks.cc and
# scenario_hardware_checks.cc (the rules on the resolved scenario),
# scenario_writer.cc (ScenarioToYaml).
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/armguard_main.cc)
armguard_add_library(armguard_cli SOURCES ${cli_sources}
  DEPS armguard_diagrams armguard_safety armguard_multibody armguard_systems
       nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS yaml-cpp Boost::program_options)
set_source_files_properties(version.cc PROPERTIES
  COMPILE_DEFINITIONS ARMGUARD_VERSION="${PROJECT_VERSION}")
# Tests link every layer library (tests/CMakeLists.txt).
set_property(GLOBAL APPEND PROPERTY ARMGUARD_LAYERS armguard_cli)

add_executable(armguard armguard_main.cc)
target_link_libraries(armguard PRIVATE armguard_cli)
armguard_set_warnings(armguard)
# The README names build/bin/armguard.
set_target_properties(armguard PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Installed, the command finds its libraries next to it (bin/../lib); the
# library finds the layer libraries it links beside itself.
include(GNUInstallDirs)
set_target_properties(armguard PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set_target_properties(armguard_cli PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS armguard)

# tests/cli/armguard_{command,runs,run_folder}_test and campaign_{shards,scripts}_test run the built executable: it gets its path
# and a build dependency on it once the tests folder has defined the target.
function(armguard_cli_wire_tests)
  foreach(test armguard_command_test armguard_runs_test armguard_run_folder_test
               campaign_shards_test campaign_scripts_test chain_simulate_test
               chain_campaign_test chain_hardware_cli_test)
    if(TARGET ${test})
      target_compile_definitions(${test} PRIVATE ARMGUARD_EXECUTABLE="$<TARGET_FILE:armguard>")
      add_dependencies(${test} armguard)
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL armguard_cli_wire_tests)
