// Mixture reduction (survey Sec. 5.6): the target is sampled at 20 n Golden-ratio directions,
// each sample becomes a 3D Gaussian of weight f * area, and pairs are merged (moment
// preserving, the merged mean re-projected onto the sphere) until n remain.
//   Runnalls  global greedy: always the pair of least cost
//             B(i,j) = 1/2 (w_ij log|S_ij| - w_i log|S_i| - w_j log|S_j|) (Runnalls 2007).
//             Pair costs are cached as each component's cheapest partner; a merge
//             recomputes only the rows it touched: O(s^2) cost evaluations instead of the
//             naive O(s^3) (same merges as a global search, ties by index).
//   West      the component of least w_i / trace(S_i) (a priority queue) is merged with its
//             cheapest partner under the same cost (the survey found this pairing with the KL
//             cost as good and faster): O(s^2). Down to kWestEndgame n components only; the
//             last merges are Runnalls' (West's forced merges of the lightest component eat
//             isolated lobes, see reduction.cpp and docs/mixture.md).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "mixture/mixture.h"
#include "mixture/samples.h"
#include "target/target.h"

namespace sphc::mixture {

struct Gaussian3 {
  double weight = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
};

enum class ReductionMethod { kRunnalls, kWest };
inline constexpr int kWestEndgame = 6;

// The survey's step 1: one component per Golden-ratio sample of the target's luminance
// (negative values carry no weight; massless samples are dropped).
std::vector<Gaussian3> reduction_components(const Target& target, int count);
std::vector<Gaussian3> reduce_mixture(std::vector<Gaussian3> components, int n, ReductionMethod method);
// Runnalls' cost of merging a and b.
double merge_cost(const Gaussian3& a, const Gaussian3& b);
Gaussian3 merge(const Gaussian3& a, const Gaussian3& b);
// Step 3: lobes of `kernel` whose spreads match the reduced Gaussians.
std::vector<Lobe> lobes_from_gaussians(KernelType kernel, const std::vector<Gaussian3>& components, double max_u1);

}  // namespace sphc::mixture
