// Shared helpers of the wavelet tests: small synthetic targets and model construction.
#pragma once

#include <catch2/catch.hpp>

#include <functional>
#include <memory>
#include <string>

#include "image/spherical_image.h"
#include "model/registry.h"
#include "target/target.h"

namespace sphc::wavelet_test {

inline SphericalImage synthetic_equirect(int width, int channels, const std::function<void(const Vec3&, float*)>& f) {
  SphericalImage image = SphericalImage::equirect(width, width / 2, channels);
  image.fill(f);
  return image;
}

inline std::unique_ptr<Model> make_model(const std::string& spec, int channels, size_t budget,
                                         Precision precision = Precision::kF32) {
  ModelContext context;
  context.channels = channels;
  context.budget = budget;
  context.precision = precision;
  auto model = Registry::instance().create(spec, context);
  INFO(spec << ": " << (model.ok() ? "" : model.status().message()));
  REQUIRE(model.ok());
  return std::move(model.value());
}

inline std::unique_ptr<Model> fit_model(const std::string& spec, const Target& target, size_t budget,
                                        Precision precision = Precision::kF32) {
  auto model = make_model(spec, target.channels(), budget, precision);
  const Status s = model->fit(target, FitOptions{}, nullptr);
  INFO(s.message());
  REQUIRE(s.ok());
  return model;
}

}  // namespace sphc::wavelet_test
