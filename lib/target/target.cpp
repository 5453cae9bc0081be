#include "target/target.h"

namespace sphc {

Target::Target(const SphericalImage& image, Domain domain) : image_(&image), domain_(domain) {
  const size_t n = image.pixel_count();
  directions_.reserve(domain == Domain::kSphere ? n : n / 2 + n / 8);
  for (size_t p = 0; p < n; ++p) {
    const Vec3 d = image.pixel_direction(p);
    if (!in_domain(domain, d)) continue;
    directions_.push_back(d);
    solid_angles_.push_back(image.pixel_solid_angle(p));
    pixel_index_.push_back(p);
    total_solid_angle_ += solid_angles_.back();
  }
}

}  // namespace sphc
