#include "mixture/reduction.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

#include "core/point_sets.h"
#include "mixture/seeding.h"

namespace sphc::mixture {

std::vector<Gaussian3> reduction_components(const Target& target, int count) {
  const std::vector<Vec3> points = golden_ratio_points(count, target.domain());
  const double area = domain_solid_angle(target.domain()) / count;
  // Each sample stands for a cap of the area per sample: per-axis variance r^2 / 4 of a disc
  // of that area (r^2 = area / pi).
  const double variance = area / (4 * kPi);
  std::vector<float> value(target.channels());
  std::vector<Gaussian3> out;
  for (const Vec3& p : points) {
    target.lookup(p, value.data());
    const double l = luminance(value.data(), target.channels());
    if (!(std::isfinite(l) && l > 0)) continue;
    Gaussian3 g;
    g.weight = l * area;
    g.mean = Eigen::Vector3d(p.x, p.y, p.z);
    g.cov = Eigen::Matrix3d::Identity() * variance;
    out.push_back(g);
  }
  return out;
}

Gaussian3 merge(const Gaussian3& a, const Gaussian3& b) {
  Gaussian3 m;
  m.weight = a.weight + b.weight;
  const double fa = a.weight / m.weight, fb = b.weight / m.weight;
  const Eigen::Vector3d mean = fa * a.mean + fb * b.mean;
  // Re-projection onto the sphere (survey Sec. 5.6, step 2); the spread is taken about the
  // projected mean, so it includes the radial offset of the chord.
  const double len = mean.norm();
  m.mean = len > 1e-12 ? Eigen::Vector3d(mean / len) : a.mean;
  const Eigen::Vector3d da = a.mean - m.mean, db = b.mean - m.mean;
  m.cov = fa * (a.cov + da * da.transpose()) + fb * (b.cov + db * db.transpose());
  return m;
}

namespace {
double log_det(const Eigen::Matrix3d& m) { return std::log(std::max(m.determinant(), 1e-300)); }
}  // namespace

double merge_cost(const Gaussian3& a, const Gaussian3& b) {
  const Gaussian3 m = merge(a, b);
  return 0.5 * (m.weight * log_det(m.cov) - a.weight * log_det(a.cov) - b.weight * log_det(b.cov));
}

std::vector<Gaussian3> reduce_mixture(std::vector<Gaussian3> comps, int n, ReductionMethod method) {
  const size_t count = comps.size();
  if (count <= static_cast<size_t>(n)) return comps;
  std::vector<char> alive(count, 1);
  std::vector<unsigned> version(count, 0);
  std::vector<double> logdet(count);
  for (size_t i = 0; i < count; ++i) logdet[i] = log_det(comps[i].cov);
  // Cost from cached log-determinants (one 3x3 determinant per pair).
  auto cost = [&](size_t i, size_t j) {
    const Gaussian3 m = merge(comps[i], comps[j]);
    return 0.5 * (m.weight * log_det(m.cov) - comps[i].weight * logdet[i] - comps[j].weight * logdet[j]);
  };
  size_t remaining = count;
  auto apply_merge = [&](size_t i, size_t j) {
    comps[i] = merge(comps[i], comps[j]);
    logdet[i] = log_det(comps[i].cov);
    alive[j] = 0;
    ++version[i];
    ++version[j];
    --remaining;
  };
  if (method == ReductionMethod::kRunnalls) {
    // Each row i caches its cheapest partner j > i (ties: the smallest j); the global
    // choice is the cheapest row (ties: the smallest i), i.e. the least (cost, i, j). After
    // merging j into i, row i and every row whose partner was i or j are recomputed, and
    // the other rows only compare their new cost to i. O(s^2) cost evaluations overall.
    constexpr unsigned kNone = ~0u;
    std::vector<double> row_cost(count, INFINITY);
    std::vector<unsigned> row_partner(count, kNone);
    auto recompute_row = [&](size_t i) {
      row_cost[i] = INFINITY;
      row_partner[i] = kNone;
      for (size_t j = i + 1; j < count; ++j) {
        if (!alive[j]) continue;
        const double c = cost(i, j);
        if (c < row_cost[i]) row_cost[i] = c, row_partner[i] = unsigned(j);
      }
    };
    for (size_t i = 0; i < count; ++i) recompute_row(i);
    while (remaining > static_cast<size_t>(n)) {
      size_t i = count;
      for (size_t k = 0; k < count; ++k) {
        if (alive[k] && row_partner[k] != kNone && (i == count || row_cost[k] < row_cost[i])) i = k;
      }
      if (i == count) break;
      const size_t j = row_partner[i];
      apply_merge(i, j);
      recompute_row(i);
      for (size_t k = 0; k < j; ++k) {
        if (!alive[k] || k == i) continue;
        if (row_partner[k] == i || row_partner[k] == j) {
          recompute_row(k);
        } else if (k < i) {
          const double c = cost(k, i);
          if (c < row_cost[k] || (c == row_cost[k] && i < row_partner[k])) row_cost[k] = c, row_partner[k] = unsigned(i);
        }
      }
    }
  } else {
    struct Entry {
      double key;
      unsigned i, v;
      bool operator>(const Entry& o) const { return key > o.key || (key == o.key && i > o.i); }
    };
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    auto key = [&](size_t i) { return comps[i].weight / std::max(comps[i].cov.trace(), 1e-300); };
    for (size_t i = 0; i < count; ++i) queue.push({key(i), unsigned(i), 0});
    // West's greedy alone forces the lightest component into a merge even when it is an
    // isolated lobe, and the merged wide components (small w / trace) snowball: on five vMF
    // lobes it kept one component spanning the sphere (docs/mixture.md). It therefore runs
    // down to kWestEndgame n components and Runnalls' global search does the rest.
    const size_t west_until = std::max<size_t>(static_cast<size_t>(n), static_cast<size_t>(kWestEndgame) * n);
    while (remaining > west_until && !queue.empty()) {
      const Entry e = queue.top();
      queue.pop();
      if (!alive[e.i] || version[e.i] != e.v) continue;
      size_t best = count;
      double best_cost = INFINITY;
      for (size_t k = 0; k < count; ++k) {
        if (!alive[k] || k == e.i) continue;
        const double c = cost(e.i, k);
        if (c < best_cost) best_cost = c, best = k;
      }
      if (best == count) break;
      apply_merge(best, e.i);  // the partner absorbs i
      queue.push({key(best), unsigned(best), version[best]});
    }
  }
  std::vector<Gaussian3> out;
  for (size_t i = 0; i < count; ++i) {
    if (alive[i]) out.push_back(comps[i]);
  }
  if (method == ReductionMethod::kWest && out.size() > static_cast<size_t>(n)) {
    return reduce_mixture(std::move(out), n, ReductionMethod::kRunnalls);
  }
  return out;
}

std::vector<Lobe> lobes_from_gaussians(KernelType kernel, const std::vector<Gaussian3>& comps, double max_u1) {
  std::vector<Lobe> lobes;
  for (const Gaussian3& g : comps) {
    const Vec3 c = normalize(Vec3(g.mean.x(), g.mean.y(), g.mean.z()));
    double m[9];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) m[3 * r + k] = g.cov(r, k);
    }
    const TangentSpread ts = tangent_spread(c, m);
    lobes.push_back(lobe_from_spread(kernel, c, ts.major, ts.v_major, ts.v_minor, 1 - 0.5 * (ts.v_major + ts.v_minor), max_u1));
  }
  return lobes;
}

}  // namespace sphc::mixture
