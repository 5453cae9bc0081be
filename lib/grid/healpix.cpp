// HEALPix (survey Sec. 3.6; Gorski et al. 2005): 12 equal-area base faces of nside x nside
// pixels. Face coordinates and the ring numbering follow the HEALPix standard (the formulas of
// healpix_cxx: loc2pix, xyf2loc, xyf2ring, pix2loc), not Listing 6, which numbers the faces
// one quarter turn off and has further slips (docs/errata.md).
//
// Storage: the 12 nside^2 pixel values in HEALPix RING order (pixel 0 at the north pole, rings
// of increasing theta, phi increasing within a ring); any nside >= 1 (ring order does not need
// the power of two nested order does).
// Reconstruction: bilinear between pixel centres in face coordinates (x, y) = (ix, iy) / nside,
// continued across face borders and corners by TexelAtlas (neighbour pixel at the same position
// along the border; at the 8 corners where three faces meet the missing diagonal is shared).
#include <algorithm>
#include <cmath>

#include "grid/chart_atlas.h"
#include "grid/grid_families.h"
#include "grid/grid_model.h"
#include "model/registry.h"

namespace sphc {
namespace {

constexpr int kMaxNside = 2048;
constexpr int kJrll[12] = {2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4};  // face's ring of its south corner / nside
constexpr int kJpll[12] = {1, 3, 5, 7, 0, 2, 4, 6, 1, 3, 5, 7};  // face's phi of that corner / (pi/4)

class HealpixMapping final : public ChartMapping {
 public:
  int chart_count() const override { return 12; }

  // healpix_cxx loc2pix with the integer truncations kept as fractions (nside = 1 units).
  ChartPoint locate(const Vec3& d) const override {
    const double z = std::clamp(d.z, -1.0, 1.0), za = std::abs(z);
    double tt = std::atan2(d.y, d.x) / (kPi / 2);
    tt = tt < 0 ? tt + 4 : tt;
    if (tt >= 4) tt = 0;
    ChartPoint p;
    if (za <= 2.0 / 3.0) {
      const double jp = 0.5 + tt - 0.75 * z;  // ascending edge line
      const double jm = 0.5 + tt + 0.75 * z;  // descending edge line
      const int ifp = static_cast<int>(std::floor(jp)), ifm = static_cast<int>(std::floor(jm));
      const int face = ifp == ifm ? (ifp | 4) : (ifp < ifm ? ifp : ifm + 8);
      p = {face, jm - ifm, 1 - (jp - ifp)};
    } else {
      const int ntt = std::min(3, static_cast<int>(tt));
      const double tp = tt - ntt;
      // sqrt(3 (1 - |z|)) from the planar radius: accurate at the poles.
      const double planar2 = d.x * d.x + d.y * d.y;
      const double tmp = std::sqrt(3 * planar2 / (1 + za));
      const double jp = tp * tmp, jm = (1 - tp) * tmp;
      p = z > 0 ? ChartPoint{ntt, 1 - jm, 1 - jp} : ChartPoint{ntt + 8, jp, jm};
    }
    p.x = std::clamp(p.x, 0.0, 1.0);
    p.y = std::clamp(p.y, 0.0, 1.0);
    return p;
  }

  // healpix_cxx xyf2loc.
  Vec3 position(int face, double x, double y) const override {
    const double jr = kJrll[face] - x - y;
    double nr, z, sin_theta;
    if (jr < 1) {
      nr = jr;
      const double t = nr * nr / 3;
      z = 1 - t;
      sin_theta = std::sqrt(t * (2 - t));
    } else if (jr > 3) {
      nr = 4 - jr;
      const double t = nr * nr / 3;
      z = t - 1;
      sin_theta = std::sqrt(t * (2 - t));
    } else {
      nr = 1;
      z = (2 - jr) * 2 / 3;
      sin_theta = std::sqrt((1 - z) * (1 + z));
    }
    double tmp = kJpll[face] * nr + x - y;
    if (tmp < 0) tmp += 8;
    if (tmp >= 8) tmp -= 8;
    const double phi = nr < 1e-15 ? 0 : (kPi / 4) * tmp / nr;
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), z};
  }
};

}  // namespace

// healpix_cxx xyf2ring: the RING index of pixel (ix, iy) of `face`.
uint32_t healpix_xyf_to_ring(int nside, int ix, int iy, int face) {
  const int64_t n = nside, nl4 = 4 * n, npix = 12 * n * n, ncap = 2 * n * (n - 1);
  const int64_t jr = kJrll[face] * n - ix - iy - 1;
  int64_t nr, n_before;
  bool shifted;
  if (jr < n) {
    shifted = true;
    nr = jr;
    n_before = 2 * jr * (jr - 1);
  } else if (jr < 3 * n) {
    shifted = ((jr - n) & 1) == 0;
    nr = n;
    n_before = ncap + (jr - n) * nl4;
  } else {
    shifted = true;
    nr = 4 * n - jr;
    n_before = npix - 2 * nr * (nr + 1);
  }
  const int64_t kshift = shifted ? 0 : 1;
  int64_t jp = (kJpll[face] * nr + ix - iy + 1 + kshift) / 2;
  if (jp > nl4) jp -= nl4;
  else if (jp < 1) jp += nl4;
  return static_cast<uint32_t>(n_before + jp - 1);
}

// healpix_cxx pix2loc (RING): the centre of pixel `pix`.
Vec3 healpix_ring_centre(int nside, uint64_t pix) {
  const int64_t n = nside, npix = 12 * n * n, ncap = 2 * n * (n - 1);
  const int64_t p = static_cast<int64_t>(pix);
  double z, phi, sin_theta;
  auto cap = [&](int64_t iring, int64_t iphi, bool north) {
    const double t = static_cast<double>(iring * iring) / (3.0 * n * n);  // 1 - |z|
    z = north ? 1 - t : t - 1;
    sin_theta = std::sqrt(t * (2 - t));
    phi = (iphi - 0.5) * (kPi / 2) / iring;
  };
  if (p < ncap) {
    const int64_t iring = (1 + static_cast<int64_t>(std::sqrt(1.0 + 2.0 * p) + 1e-9)) / 2;
    cap(iring, p + 1 - 2 * iring * (iring - 1), true);
  } else if (p < npix - ncap) {
    const int64_t ip = p - ncap, nl4 = 4 * n;
    const int64_t iring = ip / nl4 + n, iphi = ip % nl4 + 1;
    const double fodd = ((iring + n) & 1) ? 1.0 : 0.5;
    z = static_cast<double>(2 * n - iring) * 2.0 / (3.0 * n);
    sin_theta = std::sqrt((1 - z) * (1 + z));
    phi = (iphi - fodd) * kPi / (2.0 * n);
  } else {
    const int64_t ip = npix - p;
    const int64_t iring = (1 + static_cast<int64_t>(std::sqrt(2.0 * ip - 1) + 1e-9)) / 2;
    cap(iring, 4 * iring + 1 - (ip - 2 * iring * (iring - 1)), false);
  }
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), z};
}

namespace {

class HealpixModel final : public GridModel {
 public:
  HealpixModel(ModelContext context, GridFit fit, int nside)
      : GridModel(context, fit), nside_(nside), atlas_(mapping_, nside, nside, ChartBorder::kSeamless) {}

  ModelKind kind() const override { return ModelKind::kHealpix; }
  std::string spec() const override { return "healpix:nside=" + std::to_string(nside_) + ",fit=" + fit_name(); }
  size_t support_count() const override { return atlas_.texel_count(); }
  int taps(const Vec3& d, Tap* out) const override { return local_taps(atlas_.local_point(mapping_.locate(d)), out); }
  bool local_point(const Vec3& d, LocalPoint* p) const override {
    *p = atlas_.local_point(mapping_.locate(d));
    return true;
  }
  const ChartGrid* chart_grid() const override { return &grid_; }
  // The atlas's taps, renumbered from face order to RING order.
  int local_taps(const LocalPoint& p, Tap* out) const override {
    const int count = atlas_.local_taps(p, out);
    const size_t per_face = static_cast<size_t>(nside_) * nside_;
    for (int k = 0; k < count; ++k) {
      const uint32_t t = out[k].index;
      const int face = static_cast<int>(t / per_face);
      out[k].index = healpix_xyf_to_ring(nside_, static_cast<int>(t % nside_),
                                         static_cast<int>(t % per_face / nside_), face);
    }
    return count;
  }
  uint32_t cell(const Vec3& d) const override {
    const ChartPoint p = mapping_.locate(d);
    int i, j;
    return atlas_.largest_tap_at(p, &i, &j) ? healpix_xyf_to_ring(nside_, i, j, p.chart) : GridModel::cell(d);
  }
  Vec3 support_direction(size_t index) const override { return healpix_ring_centre(nside_, index); }
  void write_config(format::ByteWriter& w) const override { w.varint(static_cast<uint64_t>(nside_)); }
  nlohmann::json describe() const override {
    auto j = GridModel::describe();
    j["nside"] = nside_;
    j["ordering"] = "ring";
    const AreaDeviation a = limit_area_deviation(mapping_, kFourPi, 128);
    j["area_deviation"] = {a.min, a.max};
    j["area_deviation_resolution"] = "cells of a 128^2 grid (4^2-point quadrature each) per face";
    return j;
  }

 private:
  int nside_;
  HealpixMapping mapping_;
  TexelAtlas atlas_;
  AtlasChartGrid grid_{atlas_};
};

}  // namespace

ModelFamily healpix_family() {
  ModelFamily f;
  f.name = "healpix";
  f.kind = ModelKind::kHealpix;
  f.summary = "HEALPix, 12 nside^2 equal-area pixels in RING order, seamless bilinear interpolation";
  f.section = "3.6";
  f.params = {{"nside", "pixels per face side (default: the largest that fits the budget)", "", {}},
              grid_fit_param()};
  f.domains = {Domain::kSphere};
  f.create = [](ModelParams& params, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const auto nside = params.get_int("nside", 1, kMaxNside);
    const GridFit fit = read_grid_fit(params);
    if (nside) return std::unique_ptr<Model>(std::make_unique<HealpixModel>(context, fit, static_cast<int>(*nside)));
    if (params.has("nside")) return Status::Invalid("healpix: bad nside");
    if (context.budget == 0) return Status::Invalid("healpix: give a byte budget (-b) or nside=N");
    return largest_within_budget("healpix", 1, kMaxNside, context.budget,
                                 [&](int n) { return std::make_unique<HealpixModel>(context, fit, n); });
  };
  f.decode = [](format::ByteReader& config, const ModelContext& context) -> Result<std::unique_ptr<Model>> {
    const uint64_t nside = config.varint();
    if (!config.ok()) return config.status();
    if (nside < 1 || nside > kMaxNside) {
      return Status::Corrupt("healpix: nside " + std::to_string(nside) + " out of range [1, " +
                             std::to_string(kMaxNside) + "]");
    }
    return std::unique_ptr<Model>(std::make_unique<HealpixModel>(context, GridFit::kArea, static_cast<int>(nside)));
  };
  return f;
}

}  // namespace sphc
