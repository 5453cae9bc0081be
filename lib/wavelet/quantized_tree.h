// The quantized, range-coded payload of the icosahedral quad-tree wavelets `haar` and
// `wavelet-linear` (precision q; format/SPEC.md, "haar, wavelet-linear, precision q").
//
// Unlike the float payload (a pruned tree of f32/f16 deltas with child pointers), the
// quantized payload codes the complete analysis tree: every coefficient is quantized, and
// the budget decides only the step. What makes that affordable is zerotree coding of the
// quad-tree: one adaptive bit per subtree says whether it holds any nonzero coefficient, so
// the zero subtrees that make up most of a tree at a coarse step cost a fraction of a bit.
//
// Quantization: RGB in the orthonormal opponent colours of core/colour.h; a value of level l
// is q * step / sqrt(E_l), E_l the squared L2 norm on the sphere of the synthesis function of
// a unit value there (TreeBasis), so that every coefficient adds the same squared error per
// unit of step (the equal-slope condition of transform coding; exact for the orthonormal
// Haar basis, an approximation for the linear one). The encoder rounds with a dead zone.
//
// Coding order: the top values (face means or vertex values), then face by face a depth-first
// walk of the tree. Per visited node: its subtree bit T (coded by its parent, see below), the
// node bit N (the node's own values hold a nonzero; implied 1 at the finest level), its
// values when N = 1, then the T bits of its four children (the fourth implied 1 when N = 0 and
// the first three are 0), then the children with T = 1. Contexts: T bits by level, parent N
// and the number of significant earlier siblings; N bits by level and parent N; values
// (IntegerModel) by colour class, level and a bucket of the parent's magnitudes in the same
// channel.
//
// The decoded CoefficientTree holds exactly the nodes on the path to a nonzero value, with
// child blocks allocated only when a child is significant; the decoder refuses a stream that
// asks for more than kMaxTreeNodesFloor + kMaxTreeNodesPerByte * payload bytes nodes, so a
// small blob cannot make it allocate a large tree, and values beyond float range.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "core/status.h"
#include "wavelet/coefficient_tree.h"

namespace sphc {

// What the quantizer needs to know about a family's basis.
struct TreeBasis {
  int top_count = 0;                  // 20 face means (haar) or 12 vertex values (linear)
  double top_energy = 1;              // E of a unit top value
  std::vector<double> delta_energy;   // per level 0..levels-1: E of a unit delta
};

struct QuantizedTreeShape {
  int levels = 1;    // the dense tree has nodes of levels 0 .. levels - 1
  int channels = 1;
  TreeBasis basis;
};

struct QuantizedTreeCode {
  uint16_t step_code = 0;
  std::vector<uint8_t> bytes;  // the range-coded stream
};

// The bases of the two families (haar_wavelet.cpp, linear_wavelet.cpp), with their energies.
TreeBasis haar_tree_basis(int levels);
TreeBasis linear_tree_basis(int levels, bool lift);

// Decoders allocate at most this many nodes (a node is ~90 bytes in memory). Honest blobs hold
// 0.4-1.3 nodes per payload byte (measured on apartment and blender-sunrise, 64 B to 8 KB);
// the encoder refuses steps that would exceed the bound.
inline constexpr size_t kMaxTreeNodesFloor = 4096;
inline constexpr size_t kMaxTreeNodesPerByte = 4;

// The finest step whose blob fits: `blob_bytes(payload bytes)` is the whole blob's size for a
// payload of that many bytes (the 2-byte step code included), `budget` 0 means no budget (a
// step about 12 octaves below the largest value). top: top_count x channels values, RGB when
// 3 channels; dense: the complete analysis tree. Fails when even the coarsest step (only the
// largest value kept) does not fit.
Result<QuantizedTreeCode> encode_quantized_tree(const QuantizedTreeShape& shape, std::span<const float> top,
                                                const DenseTree& dense, size_t budget,
                                                const std::function<size_t(size_t payload_bytes)>& blob_bytes);

// The inverse: top values (RGB) and the sparse tree. `payload_bytes` (step code included)
// bounds the node count. Any stream decodes or is refused with Corrupt; never crashes.
Status decode_quantized_tree(const QuantizedTreeShape& shape, const QuantizedTreeCode& code, size_t payload_bytes,
                             std::vector<float>& top, CoefficientTree& tree);

// The quantized fit of both families: codes `dense` (top values in `top`) at the finest step
// whose blob, with a config of `config_bytes`, fits `budget`, then decodes the code back into
// `top` and `tree`, because a quantized model is what its blob decodes to. `note` says the
// step and how many nodes were kept.
Status quantize_tree_within(const QuantizedTreeShape& shape, const DenseTree& dense, size_t config_bytes,
                            size_t budget, std::vector<float>& top, CoefficientTree& tree, QuantizedTreeCode& code,
                            std::string& note);

}  // namespace sphc
