// Records the largest single heap allocation made while a probe is armed, so tests can prove
// that a decoder refuses hostile counts before allocating (the replaced global operator new is
// in allocation_probe.cpp; unarmed it is a plain malloc).
#pragma once

#include <cstddef>

namespace sphc::test {

class AllocationProbe {
 public:
  AllocationProbe();   // arms the probe and clears the record
  ~AllocationProbe();  // disarms it
  AllocationProbe(const AllocationProbe&) = delete;
  AllocationProbe& operator=(const AllocationProbe&) = delete;
  // Bytes of the largest single allocation since construction.
  size_t largest() const;
  size_t total() const;
};

}  // namespace sphc::test
