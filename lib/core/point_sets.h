// Deterministic point sets on the sphere (survey Sec. 5.3, Eq. 20): Golden-ratio and Hammersley.
// Both map a 2D point set (xi, zeta) in [0,1)^2 to the sphere by the area-preserving
// theta = acos(1 - 2 xi), phi = 2 pi zeta, so uniform 2D sets give uniform directions.
#pragma once

#include <vector>

#include "core/sphere.h"

namespace sphc {

// Eq. 20 with xi_i = (i + 1/2) / n instead of the survey's i / n: the survey's form puts point 0
// exactly on the north pole and leaves the south pole a gap of one row (see docs/errata.md).
std::vector<Vec3> golden_ratio_points(int n);

// Hammersley: xi_i = (i + 1/2) / n, zeta_i = the base-2 radical inverse of i.
std::vector<Vec3> hammersley_points(int n);

// The same sets restricted to the domain: on the hemisphere xi spans only z in [0, 1].
std::vector<Vec3> golden_ratio_points(int n, Domain domain);
std::vector<Vec3> hammersley_points(int n, Domain domain);

double radical_inverse_base2(unsigned i);

}  // namespace sphc
