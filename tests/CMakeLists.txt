# One test binary; tests mirror lib/ (tests/<folder>/test_*.cpp) and are registered with ctest
# one Catch2 test case at a time (so test names must not contain ";", which CMake reads as a list
# separator). Tests that need ../shared/data skip themselves when it is absent.
find_package(Catch2 REQUIRED)
include(Catch)
file(GLOB_RECURSE SPHC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sphc_tests ${SPHC_TEST_SOURCES})
target_include_directories(sphc_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sphc_tests PRIVATE sphc::lib Catch2::Catch2 OpenImageIO::OpenImageIO sphc_warnings)
# Imath's half is the reference for core/half.h (tests/core/test_half.cpp); OpenEXR writes the
# EXR variants the backends are compared on (tests/image/test_io_backends.cpp).
target_link_libraries(sphc_tests PRIVATE Imath::Imath OpenEXR::OpenEXR)
target_compile_definitions(sphc_tests PRIVATE
  SPHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPHC_BINARY="$<TARGET_FILE:sphc>"
  SPHC_CMAKE_COMMAND="${CMAKE_COMMAND}"
  SPHC_BUILD_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(sphc_tests sphc)
catch_discover_tests(sphc_tests WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
