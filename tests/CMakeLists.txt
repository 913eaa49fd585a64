find_package(GTest REQUIRED)
include(GoogleTest)

# One function adds a GoogleTest executable from the sources of one folder.
function(mdem_add_gtest name)
  file(GLOB sources CONFIGURE_DEPENDS ${ARGN})
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE mdem_run mdem_scenario mdem_render mdem_io mdem_analysis mdem_core
                        GTest::gtest_main mdem_warnings)
  target_compile_definitions(${name} PRIVATE MDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

mdem_add_gtest(mdem_unit_tests unit/*.cpp)
mdem_add_gtest(mdem_physics_tests physics/*.cpp)
mdem_add_gtest(mdem_regression_tests regression/*.cpp)
# The library test compares the run directory it writes with the program's.
target_compile_definitions(mdem_regression_tests PRIVATE MDEM_BINARY="$<TARGET_FILE:mdem>")
add_dependencies(mdem_regression_tests mdem)
add_subdirectory(cli)
if(MDEM_WITH_MPI)
  add_subdirectory(mpi)
endif()

# The same thread-count tests when the runtime gives fewer threads than asked for (two at
# most): the ranges of work are then shared among the threads there are, never skipped.
# (The AVX2 comparison is left out of the first: it is about the vector paths, not the threads.)
add_test(NAME Determinism.UnderAThreadLimitOfTwo
         COMMAND mdem_regression_tests --gtest_filter=Determinism.ResultsAreBitIdentical*)
add_test(NAME PairSearch.UnderAThreadLimitOfTwo
         COMMAND mdem_unit_tests --gtest_filter=PairSearch.*:Incidence.*:NeighbourList.*)
add_test(NAME LostDisks.UnderAThreadLimitOfTwo
         COMMAND mdem_physics_tests --gtest_filter=Floor.DisksPastTheEndOfTheFloor*)
set_tests_properties(Determinism.UnderAThreadLimitOfTwo PairSearch.UnderAThreadLimitOfTwo
                     LostDisks.UnderAThreadLimitOfTwo PROPERTIES ENVIRONMENT OMP_THREAD_LIMIT=2)

# The limit-equilibrium tool (tools/lem.py) and its benchmarks, with Python's standard library.
add_test(NAME tools.lem COMMAND python3 ${CMAKE_SOURCE_DIR}/tests/tools/lem_test.py)

# The installed library from another project: cmake --install, find_package(mdem), a program.
add_test(NAME library.find_package_consumer
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 "${CMAKE_CXX_FLAGS}")
