#pragma once
// Private helper shared by quadric_decimation.cpp (vertex renumbering), poisson/samples.cpp
// (sample order) and octree.cpp (cell codes): 3D Morton codes, whose prefixes are the cells of
// coarser grids.
#include <cstdint>

namespace shapekit::detail {

// The low 21 bits of x moved to every third bit (bit b to bit 3b): one axis of a 63-bit Morton
// code, e.g. spread_bits_by_3(x) << 2 | spread_bits_by_3(y) << 1 | spread_bits_by_3(z).
inline std::uint64_t spread_bits_by_3(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

// The inverse of spread_bits_by_3: bits 0, 3, 6, ... of x gathered into the low 21 bits.
inline std::uint64_t compact_bits_by_3(std::uint64_t x) {
  x &= 0x1249249249249249ULL;
  x = (x | x >> 2) & 0x10c30c30c30c30c3ULL;
  x = (x | x >> 4) & 0x100f00f00f00f00fULL;
  x = (x | x >> 8) & 0x1f0000ff0000ffULL;
  x = (x | x >> 16) & 0x1f00000000ffffULL;
  x = (x | x >> 32) & 0x1fffff;
  return x;
}

}  // namespace shapekit::detail
