# Unit tests: one GoogleTest executable, each TEST a ctest case.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cc)
add_executable(elastosph_unit_tests ${UNIT_SOURCES})
target_compile_options(elastosph_unit_tests PRIVATE ${ELASTOSPH_FLAGS})
# zlib decodes the VTU snapshots in the output tests (vtu_test_tools.h).
find_package(ZLIB REQUIRED)
target_link_libraries(elastosph_unit_tests elastosph_lib GTest::gtest_main
  ZLIB::ZLIB)
target_compile_definitions(elastosph_unit_tests PRIVATE
  ELASTOSPH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  ELASTOSPH_BINARY="$<TARGET_FILE:elastosph>")
add_dependencies(elastosph_unit_tests elastosph)
# Lamb3D.LambProgramPrintsTheTraces runs the analytic program.
if(TARGET elastosph-lamb)
  add_dependencies(elastosph_unit_tests elastosph-lamb)
  target_compile_definitions(elastosph_unit_tests PRIVATE
    ELASTOSPH_LAMB_BINARY="$<TARGET_FILE:elastosph-lamb>")
endif()
deal_ii_setup_target(elastosph_unit_tests)
gtest_discover_tests(elastosph_unit_tests
  DISCOVERY_TIMEOUT 60
  # Names without the parameters' bytes (they hold pointers, which change
  # from build to build and break ctest --rerun-failed).
  NO_PRETTY_VALUES
  # A hang (an MPI deadlock, a run that never ends) fails its test instead
  # of stalling CI; the longest test (StabilitySlow*) takes about 6 min.
  PROPERTIES LABELS "unit" TIMEOUT 1200
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})

# Command-line and regression tests: the real program on real scene files.
add_subdirectory(regression)

if(ELASTOSPH_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  endif()
endif()
