# Benchmarks (bench/README.md): the step benchmark on Google Benchmark, and the tool that
# builds the same packings for the LAMMPS comparison (compare_lammps.sh). `make bench` runs
# them through run.sh; build in Release.
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

# The packings shared by both: the deposited strip (made once, kept in this directory) tiled
# to N disks.
add_library(mdem_bench_packing STATIC packing.cpp)
target_link_libraries(mdem_bench_packing PUBLIC mdem_run mdem_scenario mdem_io mdem_core
                      PRIVATE mdem_warnings)
target_include_directories(mdem_bench_packing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mdem_bench_packing PRIVATE MDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                      MDEM_BENCH_DIR="${CMAKE_CURRENT_BINARY_DIR}")
target_include_directories(mdem_bench_packing PRIVATE ${CMAKE_BINARY_DIR}/generated)

add_executable(mdem_step_benchmark step_benchmark.cpp)
target_link_libraries(mdem_step_benchmark PRIVATE mdem_bench_packing benchmark::benchmark
                      mdem_warnings)

add_executable(mdem_bench_case export_lammps.cpp frame_stall.cpp time_steps.cpp)
target_link_libraries(mdem_bench_case PRIVATE mdem_bench_packing CLI11::CLI11 nlohmann_json::nlohmann_json
                      Threads::Threads mdem_warnings)
target_include_directories(mdem_bench_case PRIVATE ${CMAKE_BINARY_DIR}/generated)

if(MDEM_BUILD_TESTS)
  add_test(NAME bench.case_options
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/case_test.sh $<TARGET_FILE:mdem_bench_case>
                   ${PROJECT_SOURCE_DIR})
endif()

# The C++ half of the comparison with the Python module (python_ratio.sh).
add_executable(mdem_bench_python_step python_step.cpp)
target_link_libraries(mdem_bench_python_step PRIVATE mdem_run mdem_warnings)
target_include_directories(mdem_bench_python_step PRIVATE ${CMAKE_BINARY_DIR}/generated)
