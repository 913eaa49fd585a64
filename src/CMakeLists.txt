# One library per layer; the link lines are the dependency direction:
# core <- scenario, io, analysis <- render <- run <- app.
file(GLOB MDEM_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(mdem_core STATIC ${MDEM_CORE_SOURCES})
target_include_directories(mdem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include
                                            ${CMAKE_BINARY_DIR}/generated)
find_package(OpenMP REQUIRED)
target_link_libraries(mdem_core PUBLIC OpenMP::OpenMP_CXX PRIVATE mdem_warnings)

# Fourier spectra of the site response (FFTW: Debian's libfftw3-dev ships no CMake config,
# so it is found through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
file(GLOB MDEM_ANALYSIS_SOURCES CONFIGURE_DEPENDS analysis/*.cpp)
add_library(mdem_analysis STATIC ${MDEM_ANALYSIS_SOURCES})
target_link_libraries(mdem_analysis PUBLIC mdem_core PRIVATE PkgConfig::FFTW3 mdem_warnings)

file(GLOB MDEM_IO_SOURCES CONFIGURE_DEPENDS io/*.cpp)
add_library(mdem_io STATIC ${MDEM_IO_SOURCES})
find_package(ZLIB REQUIRED) # the compressed VTK frames
target_link_libraries(mdem_io PUBLIC mdem_core PRIVATE ZLIB::ZLIB mdem_warnings)

# Pictures and animations of runs (cairo; ffmpeg at run time for videos).
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
file(GLOB MDEM_RENDER_SOURCES CONFIGURE_DEPENDS render/*.cpp)
add_library(mdem_render STATIC ${MDEM_RENDER_SOURCES})
target_link_libraries(mdem_render PUBLIC mdem_io mdem_analysis mdem_core PkgConfig::CAIRO
                      PRIVATE mdem_warnings)

file(GLOB MDEM_SCENARIO_SOURCES CONFIGURE_DEPENDS scenario/*.cpp)
add_library(mdem_scenario STATIC ${MDEM_SCENARIO_SOURCES})
target_link_libraries(mdem_scenario PUBLIC mdem_core mdem_io tomlplusplus::tomlplusplus
                      PRIVATE mdem_warnings)
target_include_directories(mdem_scenario PUBLIC ${CMAKE_BINARY_DIR}/generated)

# A world cut among processes (parallel/piece.hpp), on MPI when it is found (Debian's OpenMPI:
# libopenmpi-dev); without it the program runs as one process. MDEM_MPI=OFF builds without.
option(MDEM_MPI "Run across processes with MPI (mpirun) when MPI is found" ON)
if(MDEM_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
set(MDEM_PARALLEL_SOURCES parallel/piece.cpp parallel/grid.cpp)
if(MPI_CXX_FOUND)
  list(APPEND MDEM_PARALLEL_SOURCES parallel/mpi_transport.cpp)
else()
  list(APPEND MDEM_PARALLEL_SOURCES parallel/no_transport.cpp)
endif()
add_library(mdem_parallel STATIC ${MDEM_PARALLEL_SOURCES})
target_link_libraries(mdem_parallel PUBLIC mdem_core PRIVATE mdem_warnings)
if(MPI_CXX_FOUND)
  target_link_libraries(mdem_parallel PRIVATE MPI::MPI_CXX)
  target_compile_definitions(mdem_parallel PUBLIC MDEM_WITH_MPI=1)
endif()
set(MDEM_WITH_MPI ${MPI_CXX_FOUND} PARENT_SCOPE)

# The run: a scenario from its packing to its end, its checkpoints and its results directory.
# The run directory writes its frames on a thread of its own (run/frame_writer.hpp).
find_package(Threads REQUIRED)
file(GLOB MDEM_RUN_SOURCES CONFIGURE_DEPENDS run/*.cpp)
add_library(mdem_run STATIC ${MDEM_RUN_SOURCES})
target_link_libraries(mdem_run PUBLIC mdem_parallel mdem_scenario mdem_render mdem_io mdem_analysis mdem_core
                      PRIVATE nlohmann_json::nlohmann_json Threads::Threads mdem_warnings)

# The library as other projects use it (docs/api.md): one shared libmdem holding every layer,
# whose interface is the public headers of include/mdem (the standard library only), found
# with find_package(mdem) after `cmake --install`. The program and the tests link the layers
# above directly.
set(MDEM_LAYERS mdem_run mdem_parallel mdem_scenario mdem_render mdem_io mdem_analysis mdem_core)
add_library(mdem_shared SHARED library.cpp)
# Every object of every layer (a whole archive each), then the layers again for what they
# link in turn (OpenMP, cairo).
set(layer_archives)
foreach(layer ${MDEM_LAYERS})
  list(APPEND layer_archives $<TARGET_FILE:${layer}>)
endforeach()
target_link_libraries(mdem_shared PRIVATE -Wl,--whole-archive ${layer_archives} -Wl,--no-whole-archive
                      ${MDEM_LAYERS} mdem_warnings)
target_include_directories(mdem_shared PUBLIC
                           $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(mdem_shared INTERFACE cxx_std_20)
set_target_properties(mdem_shared PROPERTIES OUTPUT_NAME mdem EXPORT_NAME mdem
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
add_library(mdem::mdem ALIAS mdem_shared)
