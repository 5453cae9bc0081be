// Initial lobes for the fitters: lobe shapes from spreads (used by the reduction, by EM's
// re-seeding and by random initialization), sharpness bounds, and the seeded PRNG.
#pragma once

#include <cstdint>
#include <vector>

#include "mixture/mixture.h"
#include "mixture/samples.h"

namespace sphc::mixture {

// splitmix64: a fixed, portable generator (std:: distributions differ between libraries,
// which would break "same seed, same bytes").
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
  uint64_t next();
  double uniform();  // [0, 1)

 private:
  uint64_t state_;
};

// A lobe with centre c whose tangent-plane spread (second moments of the tangent components
// of the lobe's mass) is v_major along `major` and v_minor across it; r_bar is the mean
// resultant length |E[d]| (used by Kent's moment estimates). u is clamped to [min_u, max_u].
Lobe lobe_from_spread(KernelType kernel, const Vec3& c, const Vec3& major, double v_major, double v_minor,
                      double r_bar, double max_u1);
// The principal axes of a symmetric 3x3 second-moment matrix m (row-major) restricted to
// the tangent plane of c: the major axis and the variances along and across it.
struct TangentSpread {
  Vec3 major;
  double v_major = 0, v_minor = 0;
};
TangentSpread tangent_spread(const Vec3& c, const double m[9]);

// The largest sharpness a fit may reach on samples `spacing` radians apart: a lobe whose
// mean (1 - cos) is below spacing^2 / 16 collapses onto a single sample (survey Sec. 6.2's
// degenerate components).
double max_sharpness(KernelType kernel, double spacing);
// The isotropic counterpart of a kernel (cos-aniso -> cos, kent -> vmf, ...) and the factor
// that maps its u to the anisotropic kernel's u.
KernelType isotropic_counterpart(KernelType kernel, double* u_scale);

// n random lobes. Centres uniform on the samples' domain (mass == nullptr: the survey's
// random initialization of the robustness study, Fig. 21, used for Ceres), or drawn in
// proportion to `mass` (EM; uniform when there is no mass). Random frame angle, widths
// log-uniform between 1/2 and 2 times the area per lobe (tangent variance area / (2 pi) per
// axis). Deterministic in seed.
std::vector<Lobe> random_lobes(KernelType kernel, int n, const FitSamples& samples, uint64_t seed,
                               const std::vector<double>* mass = nullptr);

// Fixed-centre geometry (survey Sec. 5.3): centres from a point set and one width for all,
// chosen so that G(cos(omega / 2)) = overlap, omega the mean nearest-neighbour angle.
enum class Centers : uint8_t { kGolden = 0, kHammersley = 1 };
inline constexpr double kSrbfOverlap = 0.25;  // the survey's a in [1/5, 1/3]
std::vector<Lobe> fixed_center_lobes(KernelType kernel, int n, Centers centers, Domain domain);

}  // namespace sphc::mixture
