#pragma once
// The one hashing rule of the open-addressing tables (PointGrid, KeySet, the decimation's cell
// table): the top bits of key * 2^64 / phi, which every bit of the key moves. Bits from 17 or 20
// up, as the tables used until 2026-12-22, depend only on a key's low bits: a cell's x never
// counted, and the edges into one vertex collided.

#include <cstddef>
#include <cstdint>

namespace meshoffset {

//! Home slot of \p key in a table of 2^(64 - shift) slots.
inline size_t fibonacci_slot(uint64_t key, int shift) { return size_t((key * 0x9E3779B97F4A7C15ull) >> shift); }

} // namespace meshoffset
