#include "mixture/mixture.h"

#include <cmath>

#include "core/sphere.h"

namespace sphc::mixture {

Lobe lobe_from_axes(const Vec3& c_in, const Vec3& t_in, double u1, double u2) {
  const Vec3 c = normalize(c_in);
  const Spherical sc = to_spherical(c);
  Lobe lobe;
  lobe.theta = sc.theta;
  lobe.phi = sc.theta < 1e-12 || sc.theta > kPi - 1e-12 ? 0.0 : sc.phi;
  lobe.u1 = u1;
  lobe.u2 = u2;
  const auto f0 = lobe_frame(lobe.theta, lobe.phi, 0.0);
  const Vec3 t0(f0.t[0], f0.t[1], f0.t[2]), b0(f0.b[0], f0.b[1], f0.b[2]);
  const Vec3 t = t_in - c * dot(t_in, c);
  // t = cos psi t0 - sin psi b0.
  lobe.psi = length(t) > 0 ? std::atan2(-dot(t, b0), dot(t, t0)) : 0.0;
  return lobe;
}

Vec3 lobe_centre(const Lobe& lobe) { return from_spherical(lobe.theta, lobe.phi); }

void Mixture::set_lobes(std::vector<Lobe> lobes) {
  if (lobes.size() != lobes_.size()) amplitudes_.assign(lobes.size() * channels_, 0.0);
  lobes_ = std::move(lobes);
  prepared_.resize(lobes_.size());
  for (size_t i = 0; i < lobes_.size(); ++i) {
    const Lobe& l = lobes_[i];
    prepared_[i].frame = lobe_frame(l.theta, l.phi, l.psi);
    prepared_[i].shape = shape_from_u(kernel_, l.u1, l.u2);
  }
}

double Mixture::eval_kernel(size_t i, const Vec3& d) const {
  double x, y, z, s2;
  to_local(prepared_[i].frame, d, &x, &y, &z, &s2);
  return eval_g(kernel_, x, y, z, s2, prepared_[i].shape);
}

void Mixture::eval_kernels(const Vec3& d, double* out) const {
  for (size_t i = 0; i < lobes_.size(); ++i) out[i] = eval_kernel(i, d);
}

void Mixture::eval(const Vec3& d, double* out) const {
  for (int c = 0; c < channels_; ++c) out[c] = offset_[c];
  for (size_t i = 0; i < lobes_.size(); ++i) {
    const double g = eval_kernel(i, d);
    if (g == 0.0) continue;
    const double* a = &amplitudes_[i * channels_];
    for (int c = 0; c < channels_; ++c) out[c] += a[c] * g;
  }
}

void Mixture::eval(const Vec3& d, float* out) const {
  double tmp[16];
  std::vector<double> big;
  double* v = tmp;
  if (channels_ > 16) {
    big.resize(channels_);
    v = big.data();
  }
  eval(d, v);
  for (int c = 0; c < channels_; ++c) out[c] = static_cast<float>(v[c]);
}

}  // namespace sphc::mixture
