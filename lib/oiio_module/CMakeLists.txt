# The OpenImageIO module (sphc_oiio.h): a shared object sphc dlopen()s on the first non-EXR file,
# so that sphc itself links no OpenImageIO. Only its C interface is exported.
add_library(sphc_oiio MODULE sphc_oiio.cpp)
target_link_libraries(sphc_oiio PRIVATE OpenImageIO::OpenImageIO sphc_warnings)
set_target_properties(sphc_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
