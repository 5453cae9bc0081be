file(GLOB SPHC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sphc ${SPHC_CLI_SOURCES})
target_link_libraries(sphc PRIVATE sphc::lib CLI11::CLI11 spdlog::spdlog sphc_warnings)
# An installed sphc finds its OpenImageIO module at ../lib/sphc/ from the executable
# (lib/image/oiio_module.h), whatever the platform's usual library folder.
install(TARGETS sphc RUNTIME DESTINATION bin)
install(TARGETS sphc_oiio LIBRARY DESTINATION lib/sphc)
