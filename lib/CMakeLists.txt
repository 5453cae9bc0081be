# The sphc library: every folder under lib/ except core/ and oiio_module/ (each its own target)
# is one part of it (image, target, metrics, model, and one folder per model family). Sources
# are globbed per folder.
file(GLOB SPHC_LIB_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
set(SPHC_LIB_SOURCES)
foreach(dir ${SPHC_LIB_DIRS})
  if(IS_DIRECTORY ${dir} AND NOT dir MATCHES "/(core|oiio_module)$")
    file(GLOB dir_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    list(APPEND SPHC_LIB_SOURCES ${dir_sources})
  endif()
endforeach()

add_library(sphc_lib STATIC ${SPHC_LIB_SOURCES})
add_library(sphc::lib ALIAS sphc_lib)
target_include_directories(sphc_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sphc_lib
  PUBLIC sphc::core sphc::format nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE sphc_warnings OpenEXR::OpenEXR OpenEXR::OpenEXRCore PkgConfig::libdeflate Ceres::ceres Threads::Threads ${CMAKE_DL_LIBS})
# Every format but EXR is read through the OpenImageIO module, dlopen()ed on first use
# (image/oiio_module.h); its build-tree path is the last place looked, so the CLI and the tests
# find it without installing.
target_compile_definitions(sphc_lib PRIVATE SPHC_OIIO_MODULE_BUILD_PATH="$<TARGET_FILE:sphc_oiio>")
add_dependencies(sphc_lib sphc_oiio)
