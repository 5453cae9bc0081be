// Helpers shared by the grid tests: every registered grid model variant, and small inputs.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/sphere.h"
#include "grid/grid_model.h"
#include "image/spherical_image.h"
#include "model/registry.h"
#include "target/target.h"

namespace sphc::grid_test {

struct Variant {
  std::string spec;  // without size keys
  Domain domain;
};

// Every grid family of the registry (a family whose models are GridModels) in every domain it
// allows; hemi in all six proj x square combinations.
inline std::vector<Variant> all_grid_variants() {
  std::vector<Variant> out;
  for (const auto& family : Registry::instance().families()) {
    for (Domain domain : family.domains) {
      ModelContext context;
      context.domain = domain;
      context.channels = 1;
      context.budget = 4096;
      auto probe = Registry::instance().create(family.name, context);
      if (!probe.ok() || dynamic_cast<GridModel*>(probe.value().get()) == nullptr) continue;
      if (family.name == "hemi") {
        for (const char* proj : {"plain", "lambert"}) {
          for (const char* square : {"none", "concentric", "elliptic"}) {
            out.push_back({std::string("hemi:proj=") + proj + ",square=" + square, domain});
          }
        }
      } else {
        out.push_back({family.name, domain});
      }
    }
  }
  return out;
}

inline std::unique_ptr<GridModel> make_grid(const Variant& v, size_t budget, int channels = 1,
                                            Precision precision = Precision::kF32) {
  ModelContext context;
  context.domain = v.domain;
  context.channels = channels;
  context.budget = budget;
  context.precision = precision;
  auto model = Registry::instance().create(v.spec, context);
  if (!model.ok()) return nullptr;
  return std::unique_ptr<GridModel>(dynamic_cast<GridModel*>(model.value().release()));
}

inline Vec3 random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return normalize(Vec3(g(rng), g(rng), g(rng)));
}

// A cube image filled with f(direction, out).
template <class F>
SphericalImage cube_image(int size, int channels, F&& f) {
  SphericalImage image = SphericalImage::cube(size, channels);
  image.fill(f);
  return image;
}

// Calls visit(model, target) for every sphere grid variant at 300 and 1024 bytes on a 6 x 256^2
// cube and a 768 x 384 equirect input filled by f(direction, out) (one channel): budgets at
// which these inputs are tiled (grid/input_tiles.h).
template <class F, class Visit>
void for_each_model_on_tiled_inputs(F&& f, Visit&& visit) {
  SphericalImage cube = SphericalImage::cube(256, 1), equirect = SphericalImage::equirect(768, 384, 1);
  cube.fill(f);
  equirect.fill(f);
  for (const SphericalImage* image : {&cube, &equirect}) {
    const Target target(*image, Domain::kSphere);
    for (const auto& v : all_grid_variants()) {
      if (v.domain != Domain::kSphere) continue;
      for (size_t budget : {300u, 1024u}) {
        auto model = make_grid(v, budget);
        if (model) visit(*model, target);
      }
    }
  }
}

}  // namespace sphc::grid_test
