# Runs cut among processes by mpirun against the same runs on one (mpi_test.sh): built with
# MPI only (a build without it runs as one process, and has nothing of this to test).
add_executable(mdem_state_hash state_hash.cpp)
target_link_libraries(mdem_state_hash PRIVATE mdem_io mdem_core mdem_warnings)
target_include_directories(mdem_state_hash PRIVATE ${CMAKE_SOURCE_DIR}/tests)
foreach(case golden stabilise resume bad_input rank_killed)
  add_test(NAME mpi.${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh $<TARGET_FILE:mdem>
                   $<TARGET_FILE:mdem_state_hash> ${CMAKE_SOURCE_DIR} ${case})
  # Four ranks on the machine's cores: each case takes them all.
  set_tests_properties(mpi.${case} PROPERTIES RUN_SERIAL TRUE)
endforeach()
