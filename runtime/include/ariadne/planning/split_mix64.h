// SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014): a tiny seeded generator whose sequence is the
// same on every platform and standard library. Private to the runtime.
#ifndef ARIADNE_PLANNING_SPLIT_MIX64_H_
#define ARIADNE_PLANNING_SPLIT_MIX64_H_

#include <cstdint>

namespace ariadne::planning {

inline uint64_t NextSplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// A uniform integer in [0, n), n >= 1, from the high 32 bits of one draw
// (Lemire's multiply-shift).
inline int UniformBelow(uint64_t* state, int n) {
  return int(((NextSplitMix64(state) >> 32) * uint64_t(n)) >> 32);
}

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_SPLIT_MIX64_H_
