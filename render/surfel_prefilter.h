#pragma once
// The surfel prefilter (paper §3.3): the offset cloud seen from several axis directions; a
// point that no other sheet lies in front of is valid and skips exact trimming. Backends
// share one visibility rule (surfel_prefilter.cpp).

#include <string>
#include <vector>

#include "cloud/prefilter.h"
#include "types/clouds.h"

namespace meshoffset::render {

struct SurfelOptions {
    std::string backend = "auto"; // "vulkan" (compute shader), "cpu" (TBB splatter), "auto": vulkan on a GPU, else cpu
    int views = 6;               // 6 (+-x +-y +-z), 14 (+ the 8 cube diagonals), 26 (+ 12 edge diagonals)
    size_t max_buffer_bytes = 0; // Vulkan: below the device's storage buffer range, to test the bands
};

struct ViewStats {
    std::string direction;
    size_t tested = 0, accepted = 0; // points facing the view by kMinFacing, and those it newly marked valid
    double seconds = 0, readback_seconds = 0; // readback: Vulkan only, part of seconds
};

struct SurfelResult {
    PrefilterOutcome outcome;
    std::vector<ViewStats> views;
    double seconds = 0, readback_seconds = 0; // seconds: everything, device set-up included
};

//! \param request distance, dense spacing and the trim slack of the cloud
SurfelResult run_surfel_prefilter(const OffsetCloud& cloud, const PrefilterRequest& request, const SurfelOptions& options);

//! A Prefilter for offset_mesh() that runs run_surfel_prefilter().
Prefilter make_surfel_prefilter(const SurfelOptions& options);

} // namespace meshoffset::render
