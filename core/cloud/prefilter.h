#pragma once
// The prefilter contract. core/ declares it; render/ implements it with Vulkan surfels and
// tools/ plugs it in. A prefilter only speeds things up: a point it marks must pass the exact
// test (no false positives), and a failure means "no bits".

#include <functional>
#include <string>

#include "types/clouds.h"
#include "types/mesh.h"
#include "types/topology.h"

namespace meshoffset {

struct PrefilterRequest {
    double distance = 0; // d, world units
    double spacing = 0;  // dense cloud spacing, world units
    double slack = 0;    // trim slack: an accepted point must have dist >= d - slack
    // The input, for the sheets' exact extents (discs are clipped to them); may be null.
    const Mesh* mesh = nullptr;
    const MeshTopology* topology = nullptr;
};

struct PrefilterOutcome {
    ValidMask surely_valid; // empty or one byte per point
    std::string backend;    // what ran ("vulkan: llvmpipe", "cpu")
    std::string error;      // set when nothing could be computed
};

using Prefilter = std::function<PrefilterOutcome(const OffsetCloud&, const PrefilterRequest&)>;

} // namespace meshoffset
