// Paper §3.3 (surfel prefilter) with a visibility rule that cannot accept an invalid point:
//
//  * Every front-facing point is a disc of radius kSurfelRadius x spacing in its tangent
//    plane. A plane sheet's disc lies on the sheet; a cylinder's or sphere's lies outside it (a
//    tangent plane of a convex surface). So wherever a sheet's discs cover an image position,
//    the highest of them there is at or in front of the sheet.
//  * A tested point p is compared with the discs of sheets other than its own that lie over
//    its own image position, each clipped to its sheet's exact extent (surfel_rule.h). Its own
//    sheet can never be in front of it (a ray leaving a plane, or a convex cylinder or sphere,
//    never meets it again).
//  * An invalid point lies more than `slack` inside the offset solid (dist is 1-Lipschitz), so
//    the ray towards the camera leaves the solid through O at a point q more than `slack` in
//    front of it. q lies on some sheet within that sheet's extent, and that sheet's discs cover
//    q's image position (= p's), at least as high as q. Accepting p only when no such disc is
//    higher than depth(p) + eps_depth, eps_depth = kDepthEpsOfSlack * slack < slack, rejects it.
//  The premise is coverage: discs of radius 2.5 x the dense spacing close every gap between a
//  sheet's samples. A valid patch smaller than the spacing that got no sample is not covered;
//  the profile command measures false positives against exact trimming on every run.
//  Departure from rasterising surfels into an ID + depth image: the test looks the discs up at
//  the point's exact image position (a grid of cells one disc radius wide holds them), so no
//  pixel-sized bound is needed; a per-pixel depth bound of a tilted disc, or of one clipped at
//  pixel granularity, stood above the neighbouring sheet along every junction and cost ~1/3 of
//  the recall on tessellated parts.
#include "surfel_prefilter.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "parallel.h"
#include "surfel_rule.h"
#include "surfel_vulkan.h"

namespace meshoffset::render {
namespace {

//! One view: marks accepted points in `accept` (only ever sets to 1).
size_t splat_view(const ViewDiscs& v, const SheetIds& ids, const std::vector<std::array<uint32_t, kAlsoOn>>& also,
                  const std::vector<Extent>& extent, double eps, ValidMask& accept, size_t& tested)
{
    tested = 0;
    for (const Disc& d : v.disc) tested += d.tested;
    auto accepts = [&](size_t k) {
        const Disc& p = v.disc[k];
        if (!p.tested) return false;
        const uint32_t own = ids.id[v.facing[k]];
        const auto& skip = also[v.facing[k]];
        int cx, cy;
        v.cell_xy(p.a, p.b, cx, cy);
        for (int y = std::max(0, cy - 1); y <= std::min(v.H - 1, cy + 1); ++y)
            for (int x = std::max(0, cx - 1); x <= std::min(v.W - 1, cx + 1); ++x) {
                const size_t c = size_t(y) * v.W + x;
                for (uint32_t t = v.start[c]; t < v.start[c + 1]; ++t) {
                    const uint32_t j = v.items[t];
                    const uint32_t sheet = ids.id[v.facing[j]];
                    double bound;
                    if (sheet == own || !disc_over(v.disc[j], v.radius, p.a, p.b, bound) || bound <= p.depth + eps) continue;
                    if (std::find(skip.begin(), skip.end(), sheet) != skip.end()) continue;
                    if (extent[sheet].contains(p.a, p.b)) return false;
                }
            }
        const uint32_t i = v.facing[k];
        if (accept[i]) return false;
        accept[i] = 1; // one k per point: facing lists each point once
        return true;
    };
    std::atomic<size_t> accepted{0};
    parallel_for(v.disc.size(), [&](size_t b, size_t e) {
        size_t n = 0;
        for (size_t k = b; k < e; ++k) n += accepts(k);
        accepted += n;
    });
    return accepted;
}

} // namespace

SurfelResult run_surfel_prefilter(const OffsetCloud& cloud, const PrefilterRequest& request, const SurfelOptions& options)
{
    SurfelResult res;
    const auto t0 = std::chrono::steady_clock::now();
    if (options.backend != "cpu" && options.backend != "vulkan" && options.backend != "auto") {
        res.outcome.error = "unknown prefilter backend '" + options.backend + "' (auto, vulkan or cpu)";
        return res;
    }
    if (options.views != 6 && options.views != 14 && options.views != 26) {
        res.outcome.error = "--views must be 6, 14 or 26";
        return res;
    }
    if (!(request.spacing > 0) || !(request.slack > 0)) {
        res.outcome.error = "prefilter needs a positive spacing and slack";
        return res;
    }
    const double eps = kDepthEpsOfSlack * request.slack;
    const std::vector<View> views = make_views(options.views);
    res.outcome.surely_valid.assign(cloud.size(), 0);
    const SheetIds ids = dense_sheet_ids(cloud);
    const auto also = sheets_also_on(cloud, ids, request.mesh, request.topology);
    const std::vector<SheetShape> shapes =
        sheet_shapes(ids, request.mesh, request.topology, request.distance, request.spacing / request.distance);
    auto extents = [&](const View& v, const ViewDiscs& discs) {
        return sheet_extents(shapes, request.distance, extent_growth(discs), v, discs);
    };

    // auto: Vulkan where the device is a real GPU; on lavapipe the CPU splatter, which
    // bench/results/prefilter.md measured faster there.
    std::unique_ptr<Context> ctx;
    if (options.backend != "cpu") {
        try {
            ctx = std::make_unique<Context>();
        } catch (const RenderError& e) {
            if (options.backend == "vulkan") {
                res.outcome.error = std::string("Vulkan: ") + e.what();
                res.outcome.surely_valid.clear();
                return res;
            }
        }
        if (ctx && options.backend == "auto" && !ctx->info().is_gpu) ctx.reset();
    }
    if (ctx) {
        res.outcome.backend = "vulkan: " + ctx->info().name;
        try {
            VulkanSplatter splatter(*ctx, cloud.size(), ids.sheet.size());
            for (const View& v : views) {
                const auto tv = std::chrono::steady_clock::now();
                ViewStats vs;
                vs.direction = v.name;
                VulkanSplatter::Times times;
                const ViewDiscs discs = view_discs(cloud, v, request.spacing);
                vs.accepted = splatter.splat_view(discs, ids, also, extents(v, discs), eps, res.outcome.surely_valid,
                                                  vs.tested, times);
                vs.readback_seconds = times.readback_s;
                vs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
                res.readback_seconds += vs.readback_seconds;
                res.views.push_back(vs);
            }
        } catch (const RenderError& e) {
            res = SurfelResult{};
            res.outcome.error = std::string("Vulkan: ") + e.what();
            return res;
        }
    } else {
        res.outcome.backend = "cpu splatter";
        for (const View& v : views) {
            const auto tv = std::chrono::steady_clock::now();
            ViewStats vs;
            vs.direction = v.name;
            const ViewDiscs discs = view_discs(cloud, v, request.spacing);
            vs.accepted = splat_view(discs, ids, also, extents(v, discs), eps, res.outcome.surely_valid, vs.tested);
            vs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
            res.views.push_back(vs);
        }
    }
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

Prefilter make_surfel_prefilter(const SurfelOptions& options)
{
    return [options](const OffsetCloud& cloud, const PrefilterRequest& request) {
        return run_surfel_prefilter(cloud, request, options).outcome;
    };
}

} // namespace meshoffset::render
