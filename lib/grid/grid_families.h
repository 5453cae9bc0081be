// The grid families (survey Sec. 3). One function per mapping; register_grid_models adds them all.
#pragma once

#include <cstdint>

#include "core/vec3.h"
#include "model/registry.h"

namespace sphc {

ModelFamily polar_family();             // polar      Sec. 3.1   polar.cpp
ModelFamily polar_equal_area_family();  // polar-ea   Sec. 3.1   polar.cpp
ModelFamily cube_family();              // cube       Sec. 3.2   cube.cpp
ModelFamily hemi_family();              // hemi       Sec. 3.3   hemi.cpp
ModelFamily octa_family();              // octa       Sec. 3.4   octa.cpp
ModelFamily tetra_family();             // tetra      Sec. 3.5   triangle_map.cpp
ModelFamily icosa_family();             // icosa      Sec. 3.5   triangle_map.cpp
ModelFamily healpix_family();           // healpix    Sec. 3.6   healpix.cpp
ModelFamily isocube_family();           // isocube    Sec. 3.7   isocube.cpp

// HEALPix standard geometry (healpix.cpp), exposed for tests: the RING index of pixel (ix, iy)
// of base face `face` (0..11, healpix_cxx numbering), and the centre of RING pixel `pix`.
uint32_t healpix_xyf_to_ring(int nside, int ix, int iy, int face);
Vec3 healpix_ring_centre(int nside, uint64_t pix);

// The Isocube remapping (isocube.cpp): a unit direction to a point on the cube [-1, 1]^3
// (to be looked up in a cube map), and back.
Vec3 isocube_to_cube(const Vec3& d);
Vec3 isocube_from_cube(const Vec3& c);

}  // namespace sphc
