// splitmix64 (Steele, Lea and Flood 2014): a 64-bit mixing hash, the same value for the same
// key on every platform. Internal, not installed.
#pragma once

#include <cstdint>

namespace shapekit {

inline std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace shapekit
