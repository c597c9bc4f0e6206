#pragma once
// Deterministic parallel loops over index ranges (TBB stays in parallel.cpp). Bodies must write
// only to index-addressed outputs; results then do not depend on the thread count.

#include <cstddef>
#include <functional>

namespace meshoffset {

//! Runs body(begin, end) over disjoint chunks covering [0, n); sequential below \p grain.
void parallel_for(size_t n, const std::function<void(size_t, size_t)>& body, size_t grain = 256);

} // namespace meshoffset
