// A lobe mixture (survey Eq. 18 with anisotropic lobes, Sec. 5.2): per channel
//   f_c(d) = offset_c + sum_i amplitude_ic G_i(d)
// with G the unit-peak kernel form (kernels.h). The constant offset is the survey's extra
// term of Sec. 5.4. A lobe's orientation is stored as the survey's Sec. 5.2.1 rotation:
// centre (theta, phi) in the z-up spherical coordinates of core/sphere.h and the frame angle
// psi of the tangent about the centre; isotropic kernels ignore psi.
#pragma once

#include <cstddef>
#include <vector>

#include "core/vec3.h"
#include "mixture/kernels.h"

namespace sphc::mixture {

struct Lobe {
  double theta = 0, phi = 0, psi = 0;  // radians
  double u1 = 0, u2 = 0;               // sharpness coordinates (kernels.h)
};

// Survey Sec. 5.2.1: rows of L are c, t, b, with
//   c  = (sin th cos ph, sin th sin ph, cos th), t0 = (-sin ph, cos ph, 0),
//   b0 = (cos th cos ph, cos th sin ph, -sin th), t = cos psi t0 - sin psi b0,
//   b  = sin psi t0 + cos psi b0.
// (t0, b0, c) is right-handed up to the sign of b: t0 x b0 = -c; the kernels are even in x
// and y, so the handedness does not matter.
template <class T>
struct FrameT {
  T c[3], t[3], b[3];
};

template <class T>
FrameT<T> lobe_frame(const T& theta, const T& phi, const T& psi) {
  using std::cos;
  using std::sin;
  const T st = sin(theta), ct = cos(theta), sp = sin(phi), cp = cos(phi), ss = sin(psi), cs = cos(psi);
  const T t0[3] = {-sp, cp, T(0)};
  const T b0[3] = {ct * cp, ct * sp, -st};
  FrameT<T> f;
  f.c[0] = st * cp;
  f.c[1] = st * sp;
  f.c[2] = ct;
  for (int i = 0; i < 3; ++i) {
    f.t[i] = cs * t0[i] - ss * b0[i];
    f.b[i] = ss * t0[i] + cs * b0[i];
  }
  return f;
}

// Local coordinates of the unit direction d in frame f. s2 = x^2 + y^2 directly: accurate
// near the centre.
template <class T>
void to_local(const FrameT<T>& f, const Vec3& d, T* x, T* y, T* z, T* s2) {
  *x = f.t[0] * d.x + f.t[1] * d.y + f.t[2] * d.z;
  *y = f.b[0] * d.x + f.b[1] * d.y + f.b[2] * d.z;
  *z = f.c[0] * d.x + f.c[1] * d.y + f.c[2] * d.z;
  *s2 = *x * *x + *y * *y;
}

// (theta, phi, psi) of the frame with centre c and tangent close to t (t is made
// orthogonal to c first). A centre at a pole has phi = 0.
Lobe lobe_from_axes(const Vec3& c, const Vec3& t, double u1, double u2);
Vec3 lobe_centre(const Lobe& lobe);

// A lobe ready for fast evaluation.
struct PreparedLobe {
  FrameT<double> frame;
  Shape<double> shape;
};

class Mixture {
 public:
  Mixture() = default;
  Mixture(KernelType kernel, int channels) : kernel_(kernel), channels_(channels), offset_(channels, 0.0) {}

  KernelType kernel() const { return kernel_; }
  int channels() const { return channels_; }
  size_t size() const { return lobes_.size(); }

  const std::vector<Lobe>& lobes() const { return lobes_; }
  // Replaces the geometry; amplitudes are reset to zero when the count changes.
  void set_lobes(std::vector<Lobe> lobes);
  double amplitude(size_t lobe, int c) const { return amplitudes_[lobe * channels_ + c]; }
  double& amplitude(size_t lobe, int c) { return amplitudes_[lobe * channels_ + c]; }
  std::vector<double>& amplitudes() { return amplitudes_; }
  const std::vector<double>& amplitudes() const { return amplitudes_; }
  std::vector<double>& offset() { return offset_; }
  const std::vector<double>& offset() const { return offset_; }

  // G_i(d) for every lobe (out has size() values).
  void eval_kernels(const Vec3& d, double* out) const;
  double eval_kernel(size_t lobe, const Vec3& d) const;
  // channels() values.
  void eval(const Vec3& d, double* out) const;
  void eval(const Vec3& d, float* out) const;

 private:
  KernelType kernel_ = KernelType::kVmf;
  int channels_ = 1;
  std::vector<Lobe> lobes_;
  std::vector<PreparedLobe> prepared_;
  std::vector<double> amplitudes_;
  std::vector<double> offset_;
};

}  // namespace sphc::mixture
