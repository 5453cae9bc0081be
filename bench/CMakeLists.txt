# Benchmarks: every bench/*.cpp is one Google Benchmark executable (bench_<name>).
find_package(benchmark REQUIRED)
file(GLOB SPHC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${SPHC_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sphc::lib benchmark::benchmark sphc_warnings)
  target_compile_definitions(${name} PRIVATE SPHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
