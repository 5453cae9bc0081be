#include "mixture/samples.h"

#include <algorithm>
#include <cmath>

#include "image/cube_geometry.h"

namespace sphc::mixture {

double FitSamples::spacing() const {
  double total = 0;
  for (double a : solid_angle) total += a;
  return size() == 0 ? kPi : std::sqrt(total / static_cast<double>(size()));
}

namespace {

// The `peaks` samples of largest sum of squared channels, in increasing sample order (ties by
// index: deterministic).
std::vector<size_t> brightest_samples(const Target& target, size_t peaks) {
  const int ch = target.channels();
  auto energy = [&](size_t s) {
    double e = 0;
    for (int c = 0; c < ch; ++c) e += double(target.value(s)[c]) * target.value(s)[c];
    return e;
  };
  std::vector<std::pair<double, size_t>> all(target.size());
  for (size_t s = 0; s < target.size(); ++s) all[s] = {-energy(s), s};
  peaks = std::min(peaks, all.size());
  std::nth_element(all.begin(), all.begin() + peaks, all.end());
  std::vector<size_t> out;
  for (size_t k = 0; k < peaks; ++k) out.push_back(all[k].second);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

FitSamples aggregate_samples(const Target& target, int face, size_t peaks) {
  FitSamples out;
  out.channels = target.channels();
  out.domain = target.domain();
  const int ch = out.channels;
  const size_t cells = 6ull * face * face;
  if (target.size() <= cells) {
    out.directions = target.directions();
    out.solid_angle = target.solid_angles();
    out.pixels.assign(target.size(), 1.0);
    out.values.resize(target.size() * ch);
    for (size_t s = 0; s < target.size(); ++s) {
      for (int c = 0; c < ch; ++c) out.values[s * ch + c] = target.value(s)[c];
    }
    return out;
  }
  std::vector<Vec3> dir(cells);
  std::vector<double> area(cells, 0.0), count(cells, 0.0), value(cells * ch, 0.0);
  const std::vector<size_t> kept = brightest_samples(target, peaks);
  size_t next_kept = 0;
  for (size_t s = 0; s < target.size(); ++s) {
    if (next_kept < kept.size() && kept[next_kept] == s) {
      ++next_kept;
      continue;
    }
    const Vec3& d = target.direction(s);
    const CubeCoord cc = cube_coord(d);
    const int i = std::clamp(static_cast<int>(cc.u * face), 0, face - 1);
    const int j = std::clamp(static_cast<int>(cc.v * face), 0, face - 1);
    const size_t cell = (static_cast<size_t>(cc.face) * face + j) * face + i;
    const double w = target.solid_angle(s);
    dir[cell] += d * w;
    area[cell] += w;
    count[cell] += 1.0;
    const float* v = target.value(s);
    for (int c = 0; c < ch; ++c) value[cell * ch + c] += w * v[c];
  }
  for (size_t cell = 0; cell < cells; ++cell) {
    if (count[cell] == 0 || area[cell] <= 0) continue;
    out.directions.push_back(normalize(dir[cell]));
    out.solid_angle.push_back(area[cell]);
    out.pixels.push_back(count[cell]);
    for (int c = 0; c < ch; ++c) out.values.push_back(value[cell * ch + c] / area[cell]);
  }
  for (size_t s : kept) {
    out.directions.push_back(target.direction(s));
    out.solid_angle.push_back(target.solid_angle(s));
    out.pixels.push_back(1.0);
    for (int c = 0; c < ch; ++c) out.values.push_back(target.value(s)[c]);
  }
  return out;
}

FitSamples samples_at_most(const Target& target, size_t max_samples, size_t peaks) {
  int face = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(max_samples) / 6.0)));
  return aggregate_samples(target, face, peaks);
}

double luminance(const double* v, int channels) {
  if (channels == 3) return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
  double sum = 0;
  for (int c = 0; c < channels; ++c) sum += v[c];
  return sum / channels;
}

double luminance(const float* v, int channels) {
  double tmp[16];
  const int n = std::min(channels, 16);
  for (int c = 0; c < n; ++c) tmp[c] = v[c];
  return luminance(tmp, n);
}

std::vector<double> em_masses(const FitSamples& samples) {
  std::vector<double> mass(samples.size());
  for (size_t s = 0; s < samples.size(); ++s) {
    const double l = luminance(samples.value(s), samples.channels);
    mass[s] = std::isfinite(l) && l > 0 ? l * samples.solid_angle[s] : 0.0;
  }
  return mass;
}

}  // namespace sphc::mixture
