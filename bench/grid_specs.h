// The grid models the grid benchmarks run: every grid model of the sphere; hemi covers the
// sphere with two maps, in all six combinations. The order is the benchmarks' model index.
#pragma once

#include <string>
#include <vector>

inline const std::vector<std::string>& sphere_grid_specs() {
  static const std::vector<std::string> s = {
      "polar", "polar-ea", "cube",
      "hemi:proj=plain,square=none", "hemi:proj=plain,square=concentric", "hemi:proj=plain,square=elliptic",
      "hemi:proj=lambert,square=none", "hemi:proj=lambert,square=concentric", "hemi:proj=lambert,square=elliptic",
      "octa", "tetra", "icosa", "healpix", "isocube"};
  return s;
}
