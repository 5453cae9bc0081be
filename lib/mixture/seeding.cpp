#include "mixture/seeding.h"

#include <algorithm>
#include <cmath>

#include "core/point_sets.h"

namespace sphc::mixture {

uint64_t Rng::next() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

KernelType isotropic_counterpart(KernelType kernel, double* u_scale) {
  *u_scale = 1.0;
  switch (kernel) {
    case KernelType::kCosAniso:
      return KernelType::kCos;
    case KernelType::kBeckmannAniso:  // alpha = 1 / roughness^2 = e^(2 u_beckmann)
      *u_scale = 2.0;
      return KernelType::kBeckmann;
    case KernelType::kGgxAniso:
      *u_scale = 2.0;
      return KernelType::kGgx;
    case KernelType::kKent:
      return KernelType::kVmf;
    case KernelType::kAsg:
      return KernelType::kGauss;
    default:
      return kernel;
  }
}

double max_sharpness(KernelType kernel, double spacing) {
  double scale;
  const KernelType iso = isotropic_counterpart(kernel, &scale);
  return std::min(kMaxU, scale * u_for_mean_one_minus_z(iso, spacing * spacing / 16.0));
}

TangentSpread tangent_spread(const Vec3& c, const double m[9]) {
  const Frame f = Frame::around(c);
  auto quad = [&](const Vec3& a, const Vec3& b) {
    return a.x * (m[0] * b.x + m[1] * b.y + m[2] * b.z) + a.y * (m[3] * b.x + m[4] * b.y + m[5] * b.z) +
           a.z * (m[6] * b.x + m[7] * b.y + m[8] * b.z);
  };
  const double sxx = quad(f.t, f.t), syy = quad(f.b, f.b), sxy = quad(f.t, f.b);
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double mid = 0.5 * (sxx + syy), rad = std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
  return {f.t * std::cos(angle) + f.b * std::sin(angle), mid + rad, std::max(mid - rad, 0.0)};
}

namespace {
double clamp_u(KernelType k, double u, double max_u1) {
  if (!std::isfinite(u)) return max_u1;
  return std::clamp(u, min_u(k), std::max(min_u(k), max_u1));
}
}  // namespace

Lobe lobe_from_spread(KernelType kernel, const Vec3& c, const Vec3& major, double v_major, double v_minor,
                      double r_bar, double max_u1) {
  v_major = std::max(v_major, 1e-300);
  v_minor = std::clamp(v_minor, 1e-300, v_major);
  double u1 = 0, u2 = 0;
  Vec3 t = major;
  switch (kernel) {
    case KernelType::kCosAniso:  // G ~ exp(-(alpha x^2 + beta y^2) / 2): var = 1 / alpha
      u1 = -std::log(v_major);
      u2 = -std::log(v_minor);
      break;
    case KernelType::kBeckmannAniso:  // G ~ exp(-alpha x^2 - beta y^2): var = 1 / (2 alpha)
    case KernelType::kGgxAniso:
    case KernelType::kAsg:
      u1 = -std::log(2 * v_major);
      u2 = -std::log(2 * v_minor);
      break;
    case KernelType::kKent: {
      // Kent (1982) moment estimates: kappa = 1/(2-2r-q) + 1/(2-2r+q), beta = (1/(2-2r-q) - 1/(2-2r+q)) / 2
      // with q the difference of the tangent-plane eigenvalues; b is Kent's major axis.
      const double q = v_major - v_minor;
      const double lo = std::max(2 - 2 * r_bar - q, 1e-12), hi = std::max(2 - 2 * r_bar + q, 1e-12);
      const double kappa = 1 / lo + 1 / hi, beta = 0.5 * (1 / lo - 1 / hi);
      u1 = std::log(kappa);
      const double ratio = std::clamp(2 * beta / kappa, 1e-9, 1 - 1e-9);
      u2 = std::log(ratio / (1 - ratio));
      t = cross(c, major);  // Kent's beta (y^2 - x^2) puts the major axis on b
      break;
    }
    default:  // isotropic: small angles have 1 - z = s2 / 2, E[s2] = v_major + v_minor
      u1 = u_for_mean_one_minus_z(kernel, 0.5 * (v_major + v_minor));
      break;
  }
  u1 = clamp_u(kernel, u1, max_u1);
  if (is_anisotropic(kernel) && kernel != KernelType::kKent) u2 = clamp_u(kernel, u2, max_u1);
  if (kernel == KernelType::kKent) u2 = std::clamp(u2, -20.0, 20.0);
  return lobe_from_axes(c, t, u1, u2);
}

std::vector<Lobe> random_lobes(KernelType kernel, int n, const FitSamples& samples, uint64_t seed,
                               const std::vector<double>* mass) {
  Rng rng(seed);
  const bool hemisphere = samples.domain == Domain::kHemisphere;
  std::vector<double> cdf;
  double total = 0;
  if (mass != nullptr) {
    cdf.resize(samples.size());
    for (size_t s = 0; s < samples.size(); ++s) cdf[s] = (total += (*mass)[s]);
  }
  const bool by_mass = total > 0 && samples.size() > 0;
  const double area = (hemisphere ? kTwoPi : kFourPi) / std::max(n, 1);
  const double max_u1 = max_sharpness(kernel, samples.spacing());
  std::vector<Lobe> lobes;
  for (int i = 0; i < n; ++i) {
    Vec3 c;
    if (by_mass) {
      const double r = rng.uniform() * total;
      const auto it = std::upper_bound(cdf.begin(), cdf.end(), r);
      c = samples.directions[std::min(samples.size() - 1, static_cast<size_t>(it - cdf.begin()))];
    } else {  // uniform on the domain (Archimedes: z uniform in [-1, 1], or [0, 1])
      const double z = hemisphere ? rng.uniform() : 2 * rng.uniform() - 1;
      const double phi = kTwoPi * rng.uniform();
      const double r = std::sqrt(std::max(0.0, 1 - z * z));
      c = Vec3(r * std::cos(phi), r * std::sin(phi), z);
    }
    const Frame f = Frame::around(c);
    const double angle = kTwoPi * rng.uniform();
    const Vec3 major = f.t * std::cos(angle) + f.b * std::sin(angle);
    // Spread (tangent variance per axis) around area / (2 pi), times 2^[-1, 1].
    const double v = area / kTwoPi * std::exp2(2 * rng.uniform() - 1);
    const double aspect = is_anisotropic(kernel) ? std::exp2(-2 * rng.uniform()) : 1.0;
    lobes.push_back(lobe_from_spread(kernel, c, major, v, v * aspect, 1 - v, max_u1));
  }
  return lobes;
}

std::vector<Lobe> fixed_center_lobes(KernelType kernel, int n, Centers centers, Domain domain) {
  const std::vector<Vec3> points = centers == Centers::kGolden ? golden_ratio_points(n, domain) : hammersley_points(n, domain);
  // Mean nearest-neighbour angle (O(n^2), n is at most a few thousand).
  double omega = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    double best = kPi;
    for (size_t j = 0; j < points.size(); ++j) {
      if (j != i) best = std::min(best, angle_between(points[i], points[j]));
    }
    omega += best;
  }
  omega = points.size() > 1 ? omega / static_cast<double>(points.size()) : kPi;
  // Solve G(cos(omega / 2), u) = overlap by bisection; G at a fixed angle falls with u.
  const double half = 0.5 * omega;
  const double x = std::sin(half), z = std::cos(half);
  // Kent's beta -> 0 (logistic(-20)) makes it the isotropic vMF.
  auto second = [&](double u) { return kernel == KernelType::kKent ? -20.0 : u; };
  auto g_at = [&](double u) { return eval_g(kernel, x, 0.0, z, x * x, shape_from_u(kernel, u, second(u))); };
  double lo = min_u(kernel), hi = kMaxU;
  double u = lo;
  if (g_at(lo) > kSrbfOverlap) {
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (g_at(mid) > kSrbfOverlap) lo = mid;
      else hi = mid;
    }
    u = 0.5 * (lo + hi);
  }
  std::vector<Lobe> lobes;
  for (const Vec3& p : points) {
    const Frame f = Frame::around(p);
    lobes.push_back(lobe_from_axes(p, f.t, u, second(u)));
  }
  return lobes;
}

}  // namespace sphc::mixture
