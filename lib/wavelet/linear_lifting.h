// Index sets of the lifted linear (vertex) wavelet, survey Sec. 3.8, Eq. 7a-c and Listing 8.
//
// A node's three deltas sit on its edge midpoints M_i (M_i opposite vertex V_i). Lifting
// updates the value at M_i with the four level-(l+2) deltas on the child edges that end in
// M_i inside the node's triangle: lambda~_Mi = lambda_Mi + 1/4 sum delta (analysis, Eq. 7),
// undone by subtracting in synthesis (Listing 8). Each entry is {child, child's delta index};
// the centre child's three edges coincide with the corner children's inner edges, so the
// survey reads only children 0..2. tests/wavelet checks these sets against the geometry and
// that the weight 1/4 preserves the cell integral when the children are dropped.
#pragma once

#include <array>

namespace sphc {

struct LiftTerm {
  int child, edge;
};

inline constexpr std::array<std::array<LiftTerm, 4>, 3> kLiftIncidence = {{
    {{{2, 0}, {2, 2}, {1, 1}, {1, 0}}},  // Eq. 7a: M0
    {{{0, 1}, {0, 0}, {2, 2}, {2, 1}}},  // Eq. 7b: M1
    {{{1, 2}, {1, 1}, {0, 0}, {0, 2}}},  // Eq. 7c: M2
}};
inline constexpr double kLiftWeight = 0.25;

}  // namespace sphc
