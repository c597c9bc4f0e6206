#pragma once
// The surfel prefilter (paper §3.3): the offset cloud drawn as normal-oriented discs from
// several axis directions; a point that nothing of another sheet covers in front of it is
// valid and skips exact trimming. Backends share one visibility rule (surfel_prefilter.cpp).

#include <string>
#include <vector>

#include "prefilter.h"
#include "types/clouds.h"

namespace meshoffset::render {

struct SurfelOptions {
    std::string backend = "auto"; // "vulkan" (compute shader), "cpu" (TBB splatter), "auto": vulkan on a GPU, else cpu
    int views = 6;               // 6 (+-x +-y +-z), 14 (+ the 8 cube diagonals), 26 (+ 12 edge diagonals)
};

struct ViewStats {
    std::string direction;
    size_t tested = 0, accepted = 0; // front-facing points, and those marked valid by this view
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
