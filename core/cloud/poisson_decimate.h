#pragma once
// Poisson-disk decimation (paper §3.2, Alg. 1). Deviations: removal is gated by normal
// agreement (keeps both walls of a narrow channel, §3.5), and crease points go first and keep
// each other at a third of the spacing, so that the crease stays densely sampled.

#include <cstdint>

#include "types/clouds.h"

namespace meshoffset {

struct PoissonOptions {
    double spacing = 0;           // r, world units; required, > 0; the largest of in.spacing
    double crease_spacing = 0;    // between two crease points, world units; 0 = spacing / 3
                                  // (greedy thinning leaves gaps below twice this: < r)
    double min_normal_dot = 0;    // neighbours with n.n' <= this are kept (the other wall)
    uint64_t seed = 1;            // same seed -> same output at any thread count
};

struct PoissonResult {
    OrientedCloud cloud;
    std::vector<uint32_t> source; // per kept point, its index in the input
    size_t removed = 0;
};

//! Dart throwing in a seeded random order (corners, then creases, then sheet points), in
//! parallel over cells of edge r by parity phase: a point is kept unless a kept point with
//! agreeing normal lies closer than the finer of the two points' spacings (scaled by
//! crease_spacing / spacing between two crease points).
//! \pre in arrays all of in.size()   \throw InputError if spacing <= 0
PoissonResult poisson_decimate(const OrientedCloud& in, const PoissonOptions& options);

} // namespace meshoffset
