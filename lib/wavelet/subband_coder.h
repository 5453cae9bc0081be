// Entropy coding of quantized 2D wavelet coefficients: wavelet2d's quantized payload
// (format/SPEC.md, "wavelet2d, precision q").
//
// The coefficients form `planes` planes (one per chart and channel) of n x n integers in the
// Mallat layout of lifting.h. Order: subband by subband from the coarse LL to the finest HH
// (octave levels-1 first; within an octave: high-x, high-y, both), and within a subband plane
// by plane. Each plane's subband is a quadtree (SPECK-like significance coding): one adaptive
// bit says whether a square region holds a nonzero value; nonzero regions split into four
// quadrants in Z order down to single coefficients; a region whose three earlier siblings were
// all zero is known to be nonzero and costs no bit. A significant coefficient stores
// |q| - 1 with an IntegerModel and its sign with an adaptive bit.
//
// Contexts, so that the adaptive probabilities learn what wavelet statistics look like:
// - region bits: by plane class (luma / chroma), log2 region size, and whether the same region
//   of the parent subband (half the coordinates, one octave coarser, same orientation) held a
//   nonzero value; from SubbandContexts::kNeighbourhood also by how many of the regions of the
//   same size to the left of, above and above-left of it (already coded: Z order is monotone
//   in x and in y) held a nonzero, and for a class-1 plane whether the same region of its
//   chart's class-0 plane (coded just before it) did: significance clusters in space and
//   across colours;
// - magnitudes: by plane class, octave, and a bucket of |left| + |up| + 2 |parent| (neighbours
//   already coded: Z order visits the left and upper neighbours first);
// - signs: kParent one per class; kNeighbourhood by class, orientation and the signs of the
//   left and upper coefficients (edges make neighbouring detail coefficients agree in sign).
// A zero subband thus costs a fraction of a bit, which is what lets a blob keep the input's
// full resolution at any budget.
//
// kNeighbourhood contexts are format::CountingBit ones: a payload of a few hundred bytes spread
// over hundreds of contexts cannot wait dozens of bits for each to learn. On the sunsetflat
// sample's quantized coefficients at 1.5 KB they take 20 % fewer bytes than kParent.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace sphc {

// Which contexts the coder uses (the bit streams differ; a blob's model version says which).
enum class SubbandContexts { kParent = 1, kNeighbourhood = 2 };

struct SubbandLayout {
  int planes = 0;
  int n = 1;       // a power of two
  int levels = 0;  // octaves of the transform, n >> levels >= 1
  SubbandContexts contexts = SubbandContexts::kNeighbourhood;
};

// coefficients: planes * n * n values, plane-major; plane_class: planes entries, 0 or 1.
std::vector<uint8_t> encode_subbands(const SubbandLayout& layout, std::span<const int32_t> coefficients,
                                     std::span<const uint8_t> plane_class);

// The inverse of encode_subbands for the same layout and classes. Any byte string decodes to
// some coefficients (past its end the stream reads as zeros); magnitudes are bounded by
// max_magnitude, so a hostile stream cannot make dequantization overflow.
std::vector<int32_t> decode_subbands(const SubbandLayout& layout, std::span<const uint8_t> bytes,
                                     std::span<const uint8_t> plane_class, int32_t max_magnitude);

}  // namespace sphc
