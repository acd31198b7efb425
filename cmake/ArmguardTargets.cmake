include(GNUInstallDirs)

# armguard_add_library(NAME SOURCES... [DEPS ...] [PRIVATE_DEPS ...])
# One shared library per layer; include paths are "armguard/...". A layer
# armguard_<layer> is exported (and aliased in the build) as armguard::<layer>.
function(armguard_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  string(REPLACE "armguard_" "" export_name ${name})
  add_library(${name} SHARED ${ARG_SOURCES})
  add_library(armguard::${export_name} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${export_name}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  armguard_set_warnings(${name})
  # No one replaces a library's functions at load time (LD_PRELOAD), so GCC
  # may call and inline them directly inside the library instead of through
  # the PLT (clang assumes so already): the framework's small functions
  # (EvalInput, EvalOutput, the port accessors) run once per derivative.
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
  install(TARGETS ${name} EXPORT armguardTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

function(armguard_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra
    # No constant folding that depends on the rounding mode (docs/platform.md
    # item 4: the interval policy does not rely on it; this keeps it so).
    -frounding-math
    # GCC 12 reports a false -Wrestrict inside libstdc++ for
    # `"literal" + std::string` (GCC bug 105329); the code is correct.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
endfunction()

# armguard_add_test(NAME SOURCE [REALTIME] DEPS...): a GoogleTest executable
# under ctest. REALTIME tests pace threads to the wall clock (the Galil loop
# and its emulator, the guard's planner thread): ctest runs them alone
# (RUN_SERIAL), because on a 2-core machine the rest of the suite stalls
# their threads for milliseconds and a stalled servo loop holds its torque.
# Their label is `realtime` (the others': their executable's name), which
# scripts/run-suite runs on its own.
function(armguard_add_test name source)
  cmake_parse_arguments(ARG "REALTIME" "" "" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_UNPARSED_ARGUMENTS} GTest::gmock GTest::gtest
                                        GTest::gtest_main)
  armguard_set_warnings(${name})
  # Where the sources are (not __FILE__: ccache's base_dir makes it relative).
  target_compile_definitions(${name} PRIVATE ARMGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The label: the executable's name, or `realtime` (one label only:
  # gtest_discover_tests cannot pass a list-valued property).
  set(serial FALSE)
  set(label ${name})
  if(ARG_REALTIME)
    set(serial TRUE)
    set(label realtime)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS ${label} RUN_SERIAL ${serial} DISCOVERY_TIMEOUT 60)
endfunction()

# armguard_add_layer(NAME DIRS dir... [DEPS ...] [PRIVATE_DEPS ...]): a layer's
# library from every .cc file in its folders (folders are the architecture,
# so adding a file to one is all it takes). A layer with no sources yet is an
# interface library.
function(armguard_add_layer name)
  cmake_parse_arguments(ARG "" "" "DIRS;DEPS;PRIVATE_DEPS" ${ARGN})
  set(sources)
  foreach(dir ${ARG_DIRS})
    file(GLOB dir_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc)
    list(APPEND sources ${dir_sources})
  endforeach()
  if(sources)
    armguard_add_library(${name} SOURCES ${sources} DEPS ${ARG_DEPS}
      PRIVATE_DEPS ${ARG_PRIVATE_DEPS})
  else()
    string(REPLACE "armguard_" "" export_name ${name})
    add_library(${name} INTERFACE)
    add_library(armguard::${export_name} ALIAS ${name})
    set_target_properties(${name} PROPERTIES EXPORT_NAME ${export_name})
    install(TARGETS ${name} EXPORT armguardTargets)
    target_include_directories(${name} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include> $<INSTALL_INTERFACE:include>)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
  set_property(GLOBAL APPEND PROPERTY ARMGUARD_LAYERS ${name})
endfunction()
