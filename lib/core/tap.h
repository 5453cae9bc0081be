// One term of an interpolation: value index and weight. Grid reconstructions are sums of taps.
#pragma once

#include <cstdint>

namespace sphc {

struct Tap {
  uint32_t index = 0;
  double weight = 0;
};

// The most taps any grid interpolation produces (bilinear: 4, barycentric: 3).
inline constexpr int kMaxTaps = 8;

// A point of an interpolation in local form: the patch (a region interpolated by one list of
// values, named by the interpolation: e.g. a chart and the lower texel of a bilinear square)
// and the local coordinates (fx, fy) in it, in which the weights are bilinear (or affine).
struct LocalPoint {
  struct Patch {
    int chart = 0, i = 0, j = 0;
    bool operator==(const Patch&) const = default;
  };
  Patch patch;
  double fx = 0, fy = 0;
};

// A point of an interpolation that blends two local forms (e.g. two charts across a band
// where both contribute): the taps of `first` weighted `blend`, then those of `second` weighted
// 1 - blend. `piece` names, with the two patches, a region in which the blend and both points'
// local coordinates are smooth functions of the direction (the interpolation names it, e.g. the
// side of a seam at which one chart is clamped).
struct BlendedLocalPoint {
  LocalPoint first, second;
  double blend = 1;
  int piece = 0;
};

}  // namespace sphc
