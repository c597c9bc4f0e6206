// Paper §3.3, Algorithm 2, with an early exit as soon as one triangle is too close.
#include "cloud/trim_exact.h"

#include <cmath>

#include "error.h"
#include "parallel.h"

namespace meshoffset {

bool on_offset(const TriangleTree& grid, const glm::dvec3& x, const TrimOptions& o)
{
    return grid.clear_and_unopposed(x, o.distance - o.slack, o.distance + o.gather, std::cos(kMinCreaseAngle));
}

TrimResult trim_exact(const TriangleTree& grid, const OffsetCloud& cloud, const ValidMask& surely_valid,
                      const TrimOptions& o)
{
    MO_ASSERT(surely_valid.empty() || surely_valid.size() == cloud.size());
    const size_t n = cloud.size();
    TrimResult r;
    r.valid.assign(n, 0);
    r.state.assign(n, TrimState::deep);
    const double limit = o.distance - o.slack;
    const double deep = std::max(0.0, limit - o.search);
    const double cos_opposed = std::cos(kMinCreaseAngle);
    parallel_for(n, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            if (!surely_valid.empty() && surely_valid[i]) {
                r.valid[i] = 1;
                r.state[i] = TrimState::valid;
                continue;
            }
            const int c = grid.trim_class(cloud.position[i], deep, limit, o.distance + o.gather, cos_opposed);
            r.state[i] = c == 0 ? TrimState::deep : c == 1 ? TrimState::near : TrimState::valid;
            r.valid[i] = c == 2;
        }
    });
    for (size_t i = 0; i < n; ++i) {
        r.valid_count += r.valid[i];
        r.near_count += r.state[i] == TrimState::near;
        r.skipped += !surely_valid.empty() && surely_valid[i];
    }
    return r;
}

} // namespace meshoffset
