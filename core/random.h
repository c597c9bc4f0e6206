#pragma once
// Deterministic randomness: a counter-based hash of (seed, index) and the R2 sequence. No
// engines with state, so results do not depend on thread scheduling.

#include <cstdint>

namespace meshoffset {

//! SplitMix64 finaliser of seed and index: a well-mixed 64-bit value.
inline uint64_t hash64(uint64_t seed, uint64_t index)
{
    uint64_t z = seed * 0x9E3779B97F4A7C15ull + index + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

//! Uniform in [0, 1).
inline double hash01(uint64_t seed, uint64_t index) { return double(hash64(seed, index) >> 11) * 0x1.0p-53; }

//! R2 quasi-random sequence (Roberts 2018): the plastic number's reciprocals as increments.
inline constexpr double kR2a1 = 0.7548776662466927; // 1 / g
inline constexpr double kR2a2 = 0.5698402909980532; // 1 / g^2

} // namespace meshoffset
