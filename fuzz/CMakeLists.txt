# Fuzz targets: every fuzz/*_fuzzer.cpp defines LLVMFuzzerTestOneInput. Without SPHC_LIBFUZZER
# they link a plain main (replay.cpp) that runs the inputs given on the command line or the
# files of a corpus folder, so the targets build and run in ordinary CI.
file(GLOB SPHC_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp)
foreach(source ${SPHC_FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  if(SPHC_LIBFUZZER)
    add_executable(${name} ${source})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/replay.cpp)
  endif()
  target_link_libraries(${name} PRIVATE sphc::lib sphc_warnings)
endforeach()

# For coverage-guided runs the library must be instrumented too, e.g.
#   CC=clang CXX=clang++ cmake -B build-fuzz -DSPHC_LIBFUZZER=ON -DSPHC_SANITIZE=ON \
#     -DSPHC_BUILD_TESTS=OFF -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link
#   build-fuzz/fuzz/blob_decode_fuzzer -max_total_time=180 -max_len=4096 <a copy of fuzz/corpus>

# Replaying the seed corpus (golden blobs and damaged variants) is a ctest test, so every
# ordinary build checks that the decoder refuses or round-trips each of them without a crash.
if(SPHC_BUILD_TESTS AND TARGET blob_decode_fuzzer)
  if(SPHC_LIBFUZZER)
    add_test(NAME fuzz.blob_decode.corpus COMMAND blob_decode_fuzzer -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  else()
    add_test(NAME fuzz.blob_decode.corpus COMMAND blob_decode_fuzzer ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
  endif()
endif()
