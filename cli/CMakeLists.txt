file(GLOB SPHC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sphc ${SPHC_CLI_SOURCES})
target_link_libraries(sphc PRIVATE sphc::lib CLI11::CLI11 spdlog::spdlog sphc_warnings)
