// An orthonormal opponent colour transform for RGB parameters of quantized payloads:
//   y = (r + g + b) / sqrt 3,  u = (r - b) / sqrt 2,  v = (r - 2 g + b) / sqrt 6.
// Orthonormal, so a quantization error of e in (y, u, v) is an error of e in RGB: a quantizer
// tuned for RMSE needs no colour weights. The chroma channels of natural light are small
// (most of an environment map's energy is in y), which is what makes the transform pay.
#pragma once

namespace sphc {

inline constexpr double kInvSqrt2 = 0.70710678118654752440;
inline constexpr double kInvSqrt3 = 0.57735026918962576451;
inline constexpr double kInvSqrt6 = 0.40824829046386301637;

inline void rgb_to_opponent(double r, double g, double b, double* yuv) {
  yuv[0] = (r + g + b) * kInvSqrt3;
  yuv[1] = (r - b) * kInvSqrt2;
  yuv[2] = (r - 2 * g + b) * kInvSqrt6;
}

inline void opponent_to_rgb(double y, double u, double v, double* rgb) {
  rgb[0] = y * kInvSqrt3 + u * kInvSqrt2 + v * kInvSqrt6;
  rgb[1] = y * kInvSqrt3 - 2 * v * kInvSqrt6;
  rgb[2] = y * kInvSqrt3 - u * kInvSqrt2 + v * kInvSqrt6;
}

}  // namespace sphc
