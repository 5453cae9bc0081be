// The bundled sample maps the tests read (samples/, with their licences), loaded once.
#pragma once

#include <catch2/catch.hpp>

#include <string>

#include "image/io.h"

namespace sphc::testing {

inline std::string sample_path(const std::string& relative) { return std::string(SPHC_SOURCE_DIR) + "/samples/" + relative; }

// samples/equirect-pmndrs-apartment/apartment.exr, a small HDR equirect.
inline const SphericalImage& apartment_sample() {
  static const SphericalImage image = [] {
    auto read = read_spherical_image(sample_path("equirect-pmndrs-apartment/apartment.exr"), {});
    REQUIRE(read.ok());
    return std::move(read->image);
  }();
  return image;
}

}  // namespace sphc::testing
