# The blob format and its codec. Depends on the core only (see SPEC.md).
file(GLOB SPHC_FORMAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sphc_format STATIC ${SPHC_FORMAT_SOURCES})
add_library(sphc::format ALIAS sphc_format)
target_include_directories(sphc_format PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sphc_format PUBLIC sphc::core PRIVATE sphc_warnings)
