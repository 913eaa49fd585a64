file(GLOB MDEM_APP_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(mdem ${MDEM_APP_SOURCES})
target_link_libraries(mdem PRIVATE mdem_run mdem_parallel mdem_scenario mdem_render mdem_io mdem_analysis mdem_core CLI11::CLI11 nlohmann_json::nlohmann_json
                      mdem_warnings)
target_include_directories(mdem PRIVATE ${CMAKE_BINARY_DIR}/generated)
