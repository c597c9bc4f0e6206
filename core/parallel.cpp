#include "parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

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

} // namespace meshoffset
