# The core: geometry, point sets, status, parallel helpers. Depends on nothing but the standard library.
file(GLOB SPHC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sphc_core STATIC ${SPHC_CORE_SOURCES})
add_library(sphc::core ALIAS sphc_core)
target_include_directories(sphc_core PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(sphc_core PUBLIC Threads::Threads PRIVATE sphc_warnings)
