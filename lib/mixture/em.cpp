#include "mixture/em.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "core/parallel.h"
#include "mixture/seeding.h"

namespace sphc::mixture {
namespace {

double log_density(KernelType k, const PreparedLobe& p, double offset, const Vec3& d) {
  Local l;
  to_local(p.frame, d, &l.x, &l.y, &l.z, &l.s2);
  return log_d_with_offset(k, l, p.shape, offset);
}

// Solves coth(l) - 1/l = r (the exact vMF maximum-likelihood equation in 3D) by Newton from
// Banerjee et al.'s approximation l = r (3 - r^2) / (1 - r^2).
double vmf_concentration(double r) {
  r = std::clamp(r, 1e-12, 1 - 1e-15);
  double l = r * (3 - r * r) / (1 - r * r);
  for (int it = 0; it < 30; ++it) {
    if (l > 1e8) break;  // A(l) = 1 - 1/l to double precision
    const double coth = 1 / std::tanh(l);
    const double a = l < 1e-4 ? l / 3 : coth - 1 / l;
    const double da = l < 1e-4 ? 1.0 / 3 : 1 - coth * coth + 1 / (l * l);
    const double next = l - (a - r) / da;
    const double bounded = next > 0 ? next : 0.5 * l;
    if (std::abs(bounded - l) <= 1e-12 * l) {
      l = bounded;
      break;
    }
    l = bounded;
  }
  return l > 1e8 ? 1 / (1 - r) : l;
}

// Gaussian A: d/dl of the log-likelihood is 1/l - 1/(e^l - 1) - r with r = E[sin^2]: its root
// (the survey's printed (1 - 8 r^3) / r is garbled, see docs/errata.md). The left side falls
// from 1/2 (l -> 0) to 0; solved by bisection on u = log l.
double gauss_u(double r, double lo, double hi) {
  auto g = [](double u) {
    const double l = std::exp(u);
    return l < 1e-6 ? 0.5 - l / 12 : 1 / l - 1 / std::expm1(l);
  };
  if (!(r < g(lo))) return lo;
  if (!(r > g(hi))) return hi;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (g(mid) > r) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

constexpr double kMinZ = 1e-9;

// Responsibilities below e^-40 of the largest term are dropped (set to zero, their density
// not evaluated): e^-40 = 4e-18 is below half an ulp of the log-sum-exp's sum (>= 1), and
// the M-step skips zero weights. This is the sparse EM of survey Sec. 5.5.5 (Neal and
// Hinton) with a threshold at rounding level, so the fit is that of the dense EM.
constexpr double kNegligibleLog = 40;

// Kent maximum likelihood for a given frame: Kent is an exponential family, so the likelihood
// is stationary where the model moments match the data, d log c / d kappa = E[z] = r and
// d log c / d beta = E[y^2 - x^2] = q. Newton from Kent's moment estimates, derivatives of
// log c by central differences of the quadrature (kernels.cpp).
Lobe kent_maximum_likelihood(const Lobe& start, double r, double q, double max_u1) {
  auto [kappa, beta] = survey_params(KernelType::kKent, start.u1, start.u2);
  auto grad = [](double k, double b, double* gk, double* gb) {
    const double hk = 1e-4 * k, hb = 1e-4 * std::max(k, 1.0);
    *gk = (kent_log_normalizer(k + hk, b) - kent_log_normalizer(k - hk, b)) / (2 * hk);
    *gb = (kent_log_normalizer(k, b + hb) - kent_log_normalizer(k, b - hb)) / (2 * hb);
  };
  const double kappa_max = std::exp(max_u1);
  for (int it = 0; it < 20 && kappa < kappa_max; ++it) {
    double gk, gb;
    grad(kappa, beta, &gk, &gb);
    const double fk = gk - r, fb = gb - q;
    if (std::abs(fk) < 1e-10 && std::abs(fb) < 1e-10) break;
    const double hk = 1e-3 * kappa, hb = 1e-3 * std::max(kappa, 1.0);
    double a1, a2, b1, b2;
    grad(kappa + hk, beta, &a1, &a2);
    grad(kappa, beta + hb, &b1, &b2);
    const double j11 = (a1 - gk) / hk, j21 = (a2 - gb) / hk, j12 = (b1 - gk) / hb, j22 = (b2 - gb) / hb;
    const double det = j11 * j22 - j12 * j21;
    if (!(std::abs(det) > 0)) break;
    double dk = (j22 * fk - j12 * fb) / det, db = (-j21 * fk + j11 * fb) / det;
    // Damped: kappa stays positive, beta inside [0, kappa / 2).
    for (int h = 0; h < 30; ++h) {
      const double nk = kappa - dk, nb = beta - db;
      if (nk > 0 && nb >= 0 && nb < 0.5 * nk * (1 - 1e-9)) break;
      dk *= 0.5, db *= 0.5;
    }
    kappa = std::max(kappa - dk, 1e-6);
    beta = std::clamp(beta - db, 0.0, 0.5 * kappa * (1 - 1e-9));
  }
  Lobe out = start;
  out.u1 = std::log(kappa);
  const double ratio = std::clamp(2 * beta / kappa, 1e-9, 1 - 1e-9);
  out.u2 = std::log(ratio / (1 - ratio));
  return out;
}

}  // namespace

Lobe m_step_lobe(KernelType kernel, std::span<const Vec3> directions, std::span<const double> weights, double max_u1,
                 bool* degenerate) {
  *degenerate = false;
  // The samples of positive weight, in order (the sparse E-step leaves most weights zero;
  // branch-free compaction, the sums below run over these only).
  std::vector<uint32_t> support(directions.size());
  size_t count = 0;
  for (size_t i = 0; i < directions.size(); ++i) {
    support[count] = static_cast<uint32_t>(i);
    count += weights[i] > 0;
  }
  support.resize(count);
  double n = 0;
  Vec3 mu;
  double s[6] = {0, 0, 0, 0, 0, 0};  // xx xy xz yy yz zz
  for (const uint32_t i : support) {
    const double w = weights[i];
    const Vec3& d = directions[i];
    n += w;
    mu += d * w;
    s[0] += w * d.x * d.x, s[1] += w * d.x * d.y, s[2] += w * d.x * d.z;
    s[3] += w * d.y * d.y, s[4] += w * d.y * d.z, s[5] += w * d.z * d.z;
  }
  const double mu_len = length(mu);
  if (!(n > 0) || !(mu_len > 1e-12 * n)) {
    *degenerate = true;
    return {};
  }
  const Vec3 c = mu / mu_len;
  const double r_bar = std::min(mu_len / n, 1.0);
  // Tangent-plane scatter (the eigenvectors of S_i other than ~c, Sec. 5.5.3).
  const double m9[9] = {s[0] / n, s[1] / n, s[2] / n, s[1] / n, s[3] / n, s[4] / n, s[2] / n, s[4] / n, s[5] / n};
  const TangentSpread spread = tangent_spread(c, m9);
  const Vec3 major = spread.major;
  const double v_major = spread.v_major, v_minor = spread.v_minor;

  // The frame the estimates are taken in: t along the major axis (Kent: along the minor).
  const Vec3 t = kernel == KernelType::kKent ? cross(c, major) : major;
  const Vec3 b = cross(c, t);
  // Weighted sums in that frame over the kernel's support.
  auto sum = [&](auto&& term) {
    double acc = 0, mass = 0;
    for (const uint32_t i : support) {
      const double w = weights[i];
      const Vec3& d = directions[i];
      const double z = dot(d, c);
      if (is_clamped(kernel) && z < kMinZ) continue;
      const double x = dot(d, t), y = dot(d, b);
      acc += w * term(x, y, std::max(z, kMinZ), x * x + y * y);
      mass += w;
    }
    return std::pair<double, double>(acc, mass);
  };
  double u1 = 0, u2 = 0;
  const double lo = min_u(kernel);
  switch (kernel) {
    case KernelType::kCos: {  // lambda = -n / sum log cos - 1 (Sec. 5.5.2)
      const auto [l, m] = sum([](double, double, double, double s2) { return 0.5 * std::log1p(-std::min(s2, 1.0 - 1e-18)); });
      u1 = l < 0 ? std::log(std::max(-m / l - 1, 1e-300)) : kMaxU;
      break;
    }
    case KernelType::kBeckmann: {  // lambda^2 = sum tan^2 / n
      const auto [t2, m] = sum([](double, double, double z, double s2) { return s2 / (z * z); });
      u1 = t2 > 0 ? -0.5 * std::log(t2 / m) : kMaxU;
      break;
    }
    case KernelType::kVmf:
      u1 = std::log(vmf_concentration(r_bar));
      break;
    case KernelType::kGauss: {
      const auto [s2sum, m] = sum([](double, double, double, double s2) { return s2; });
      u1 = m > 0 ? gauss_u(s2sum / m, lo, std::max(lo, max_u1)) : kMaxU;
      break;
    }
    case KernelType::kAbelPoisson:  // E[z] = lambda exactly (Legendre series of the kernel)
      u1 = -std::log1p(-std::clamp(r_bar, 1e-12, 1 - 1e-15));
      break;
    case KernelType::kGgx: {
      // d/dlambda log-likelihood = 0: lambda^2 = n / (2 sum z^2 / (lambda^2 z^2 + s2)); fixed point
      // started from the spread.
      double l2 = std::max(0.5 * (v_major + v_minor), 1e-12);
      for (int it = 0; it < 12; ++it) {
        const auto [q, m] = sum([&](double, double, double z, double s2) { return z * z / (l2 * z * z + s2); });
        if (q > 0) l2 = m / (2 * q);
      }
      u1 = -0.5 * std::log(std::min(l2, 1.0));
      break;
    }
    case KernelType::kCosAniso: {  // alpha = -n / (2 sum cos^2 phi log cos) - 1 (Sec. 5.5.3)
      auto term = [](bool along_x) {
        return [along_x](double x, double y, double, double s2) {
          const double w = s2 > 0 ? (along_x ? x * x : y * y) / s2 : 0.5;
          return w * 0.5 * std::log1p(-std::min(s2, 1.0 - 1e-18));
        };
      };
      const auto [lx, m] = sum(term(true));
      const auto [ly, m2] = sum(term(false));
      u1 = lx < 0 ? std::log(std::max(-m / (2 * lx) - 1, 1e-300)) : kMaxU;
      u2 = ly < 0 ? std::log(std::max(-m2 / (2 * ly) - 1, 1e-300)) : kMaxU;
      break;
    }
    case KernelType::kBeckmannAniso: {  // alpha = n / (2 sum cos^2 phi tan^2)
      const auto [tx, m] = sum([](double x, double, double z, double) { return x * x / (z * z); });
      const auto [ty, m2] = sum([](double, double y, double z, double) { return y * y / (z * z); });
      u1 = tx > 0 ? std::log(m / (2 * tx)) : kMaxU;
      u2 = ty > 0 ? std::log(m2 / (2 * ty)) : kMaxU;
      break;
    }
    case KernelType::kGgxAniso: {
      // d/dalpha: 1/(2 alpha) = 2 E[x^2 / (z^2 + alpha x^2 + beta y^2)]; fixed point.
      double a = 1 / std::max(2 * v_major, 1e-300), bb = 1 / std::max(2 * v_minor, 1e-300);
      a = std::min(a, std::exp(kMaxU)), bb = std::min(bb, std::exp(kMaxU));
      for (int it = 0; it < 12; ++it) {
        const auto [qx, m] = sum([&](double x, double y, double z, double) { return x * x / (z * z + a * x * x + bb * y * y); });
        const auto [qy, m2] = sum([&](double x, double y, double z, double) { return y * y / (z * z + a * x * x + bb * y * y); });
        if (qx > 0) a = m / (4 * qx);
        if (qy > 0) bb = m2 / (4 * qy);
      }
      u1 = std::log(a);
      u2 = std::log(bb);
      break;
    }
    case KernelType::kKent: {  // Kent's moment estimates (seeding.cpp), refined to the ML solution
      const Lobe start = lobe_from_spread(kernel, c, major, v_major, v_minor, r_bar, max_u1);
      if (start.u1 >= max_u1) return start;
      return kent_maximum_likelihood(start, r_bar, v_major - v_minor, max_u1);
    }
    case KernelType::kAsg: {
      // The likelihood's stationary point matches the second moments: E_model[x^2] = E_data[x^2].
      const auto [ex, m] = sum([](double x, double, double, double) { return x * x; });
      const auto [ey, m2] = sum([](double, double y, double, double) { return y * y; });
      if (!(m > 0) || !(ex > 0) || !(ey > 0)) {
        u1 = u2 = max_u1;
        break;
      }
      const double dx = ex / m, dy = ey / m2;
      double a = 1 / (2 * dx), bb = 1 / (2 * dy);
      for (int it = 0; it < 30; ++it) {
        double mx, my;
        asg_moments(a, bb, &mx, &my);
        a = std::clamp(a * mx / dx, std::exp(kMinU), std::exp(kMaxU));
        bb = std::clamp(bb * my / dy, std::exp(kMinU), std::exp(kMaxU));
      }
      u1 = std::log(a);
      u2 = std::log(bb);
      break;
    }
  }
  if (!std::isfinite(u1) || !std::isfinite(u2)) {
    *degenerate = true;
    return {};
  }
  const double hi = std::max(lo, max_u1);
  u1 = std::clamp(u1, lo, hi);
  if (is_anisotropic(kernel)) u2 = std::clamp(u2, lo, hi);
  return lobe_from_axes(c, t, u1, u2);
}

EmResult run_em(KernelType kernel, std::vector<Lobe>& lobes, const FitSamples& samples, const std::vector<double>& mass,
                const EmOptions& options) {
  EmResult result;
  const size_t n = lobes.size(), count = samples.size();
  const double total = std::accumulate(mass.begin(), mass.end(), 0.0);
  if (n == 0 || count == 0 || !(total > 0)) return result;
  const double max_u1 = max_sharpness(kernel, samples.spacing());
  const int max_reseeds = static_cast<int>(4 * n);
  // The constant offset of the model (mixture.h) as a uniform component of the EM mixture:
  // without it the lobes must also spend themselves on the background of a sky.
  const bool background = options.background;
  const double log_uniform = -std::log(samples.domain == Domain::kHemisphere ? kTwoPi : kFourPi);
  double background_weight = background ? 1.0 / (n + 1) : 0.0;
  std::vector<double> weight(n, background ? 1.0 / (n + 1) : 1.0 / n);
  std::vector<double> resp(n * count);  // lobe-major: resp[i * count + s] = m_s h_si
  std::vector<double> residual(count);
  std::vector<PreparedLobe> prepared(n);
  std::vector<double> offsets(n);
  double previous = -INFINITY;
  const size_t chunk = 1024;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    for (size_t i = 0; i < n; ++i) {
      prepared[i].frame = lobe_frame(lobes[i].theta, lobes[i].phi, lobes[i].psi);
      prepared[i].shape = shape_from_u(kernel, lobes[i].u1, lobes[i].u2);
      offsets[i] = log_d_offset(kernel, lobes[i].u1, lobes[i].u2) + std::log(std::max(weight[i], 1e-300));
    }
    const double log_background = background_weight > 0 ? std::log(background_weight) + log_uniform : -INFINITY;
    struct Step {
      double ll = 0, background_mass = 0;
    };
    // E-step.
    const Step step = parallel_reduce(
        count, chunk, options.threads, Step{},
        [&](size_t begin, size_t end) {
          Step part;
          double& ll = part.ll;
          std::vector<double> lp(n), bound(n);
          std::vector<size_t> candidate(n);
          for (size_t s = begin; s < end; ++s) {
            const Vec3& d = samples.directions[s];
            if (!(mass[s] > 0)) {
              for (size_t i = 0; i < n; ++i) resp[i * count + s] = 0;
              residual[s] = -INFINITY;
              continue;
            }
            // Sparse E-step: the exact density only where the cheap bound can matter. The lobe
            // of the largest bound comes first: its density is a lower bound of the largest
            // term, and lobes whose bound is kNegligibleLog below it are skipped.
            double largest = -INFINITY;
            for (size_t i = 0; i < n; ++i) {
              const FrameT<double>& f = prepared[i].frame;
              const double z = f.c[0] * d.x + f.c[1] * d.y + f.c[2] * d.z;
              bound[i] = offsets[i] + log_d_bound(kernel, z, prepared[i].shape);
              largest = std::max(largest, bound[i]);
            }
            const size_t first = static_cast<size_t>(std::find(bound.begin(), bound.end(), largest) - bound.begin());
            double best = log_background;
            if (first < n) best = std::max(best, log_density(kernel, prepared[first], offsets[first], d));
            // Branch-free compaction of the candidates (the skip pattern is unpredictable).
            size_t candidates = 0;
            const double cut = best - kNegligibleLog;
            for (size_t i = 0; i < n; ++i) {
              lp[i] = -INFINITY;
              candidate[candidates] = i;
              candidates += !(bound[i] < cut);
            }
            for (size_t k = 0; k < candidates; ++k) {
              const size_t i = candidate[k];
              lp[i] = log_density(kernel, prepared[i], offsets[i], d);
              best = std::max(best, lp[i]);
            }
            const double density = mass[s] / (total * samples.solid_angle[s]);
            if (!(best > -INFINITY)) {  // no lobe reaches this sample: all its mass is residual
              for (size_t i = 0; i < n; ++i) resp[i * count + s] = 0;
              residual[s] = density;
              ll += mass[s] * -745.0;
              continue;
            }
            // lp becomes exp(lp - best), zero where negligible; h_si = lp[i] / sum.
            const double background_term = std::exp(log_background - best);
            double sum = background_term;
            for (size_t i = 0; i < n; ++i) {
              lp[i] = lp[i] >= best - kNegligibleLog ? std::exp(lp[i] - best) : 0.0;
              sum += lp[i];
            }
            const double lse = best + std::log(sum);
            const double scale = mass[s] / sum;
            part.background_mass += scale * background_term;
            for (size_t i = 0; i < n; ++i) resp[i * count + s] = scale * lp[i];
            residual[s] = density - std::exp(lse);
            ll += mass[s] * lse;
          }
          return part;
        },
        [](Step a, Step b) {
          a.ll += b.ll;
          a.background_mass += b.background_mass;
          return a;
        });
    const double log_likelihood = step.ll / total;
    result.log_likelihood = log_likelihood;
    result.iterations = iter + 1;
    // M-step, one lobe per task.
    std::vector<char> degenerate(n, 0);
    std::vector<double> lobe_mass(n, 0);
    parallel_chunks(n, 1, options.threads, [&](size_t i, size_t, size_t) {
      const std::span<const double> w(resp.data() + i * count, count);
      lobe_mass[i] = std::accumulate(w.begin(), w.end(), 0.0);
      bool bad = !(lobe_mass[i] > 1e-9 * total);
      Lobe next;
      if (!bad) next = m_step_lobe(kernel, samples.directions, w, max_u1, &bad);
      if (!bad && samples.domain == Domain::kHemisphere && std::cos(next.theta) < 0) bad = true;
      degenerate[i] = bad;
      if (!bad) lobes[i] = next;
    });
    double kept = 0;
    for (size_t i = 0; i < n; ++i) kept += degenerate[i] ? 0 : lobe_mass[i];
    int reseeds = 0;
    for (size_t i = 0; i < n; ++i) reseeds += degenerate[i];
    const double all = kept + (background ? step.background_mass : 0.0);
    for (size_t i = 0; i < n; ++i) weight[i] = all > 0 ? lobe_mass[i] / all : 1.0 / n;
    if (background) background_weight = all > 0 ? step.background_mass / all : 0.0;
    if (reseeds > 0 && result.reseeded + reseeds <= max_reseeds) {
      // Largest residuals first, ties by index: deterministic.
      std::vector<size_t> order(count);
      std::iota(order.begin(), order.end(), 0);
      const size_t take = std::min<size_t>(count, static_cast<size_t>(reseeds));
      std::partial_sort(order.begin(), order.begin() + take, order.end(), [&](size_t a, size_t b) {
        return residual[a] > residual[b] || (residual[a] == residual[b] && a < b);
      });
      size_t next_sample = 0;
      const double spread = 16 * samples.spacing() * samples.spacing();
      for (size_t i = 0; i < n && next_sample < take; ++i) {
        if (!degenerate[i]) continue;
        const Vec3 c = samples.directions[order[next_sample++]];
        const Frame f = Frame::around(c);
        lobes[i] = lobe_from_spread(kernel, c, f.t, spread, spread, 1 - spread, max_u1);
        weight[i] = 1.0 / n;
      }
      result.reseeded += reseeds;
      previous = -INFINITY;
      continue;
    }
    if (std::abs(log_likelihood - previous) <= options.tolerance * (1 + std::abs(log_likelihood))) {
      result.converged = true;
      break;
    }
    previous = log_likelihood;
  }
  return result;
}

}  // namespace sphc::mixture
