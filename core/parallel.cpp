#include "parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

namespace meshoffset {

void parallel_for(size_t n, const std::function<void(size_t, size_t)>& body, size_t grain)
{
    if (n <= grain) {
        if (n) body(0, n);
        return;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                      [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
}

void parallel_sort_pairs(std::vector<std::pair<uint64_t, uint64_t>>& v) { tbb::parallel_sort(v.begin(), v.end()); }

} // namespace meshoffset
