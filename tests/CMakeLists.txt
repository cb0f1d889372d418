find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: link everything but MPI (src/comm and the program), run without mpirun.
# The tests mirror src/ (tests/common/set/tracer_test.cpp tests src/common/set/tracer.cpp);
# tests/support holds the random scenes, rays and fixtures they share.
file(GLOB_RECURSE SET_UNIT_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/dist/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/host/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pu/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/au/*.cpp)
add_executable(unit_tests ${SET_UNIT_TEST_SOURCES})
target_include_directories(unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(unit_tests PRIVATE set_node GTest::gtest_main)
target_compile_definitions(unit_tests PRIVATE
  SET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SET_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(unit_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# Bit-identical image comparison for the CLI tests (next to set_mpi in the build folder).
add_executable(exr_equal ${CMAKE_CURRENT_SOURCE_DIR}/tools/exr_equal.cpp)
target_link_libraries(exr_equal PRIVATE set_common)
set_target_properties(exr_equal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# End-to-end tests of the program (command line, exit codes, outputs).
file(GLOB SET_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${SET_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli_${name} COMMAND bash ${script} $<TARGET_FILE:set_mpi> ${CMAKE_SOURCE_DIR}
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(cli_${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
