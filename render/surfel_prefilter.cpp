// Paper §3.3 (surfel prefilter) with a visibility rule that cannot accept an invalid point:
//
//  * Every front-facing point is drawn as a disc of radius kSurfelRadius x spacing in its
//    tangent plane. A plane sheet's disc lies on the sheet; a cylinder's or sphere's lies
//    outside it (a tangent plane of a convex surface). So wherever a sheet's valid discs cover
//    the image, the frontmost disc is at or in front of the offset surface O.
//  * Each pixel keeps an upper bound of every disc's depth over the whole pixel (the depth at
//    the centre plus the slope times half the pixel diagonal), the two largest from distinct
//    sheets. A point is compared with the largest bound from sheets other than its own: its
//    own sheet can never be in front of it (a ray leaving a plane, or a convex cylinder or
//    sphere, never meets it again).
//  * An invalid point lies more than `slack` inside the offset solid (dist is 1-Lipschitz), so
//    the ray towards the camera leaves the solid through O more than `slack` in front of it,
//    where some other sheet's disc bound is at least that high. Accepting only points with
//    depth >= bound - eps_depth, eps_depth = kDepthEpsOfSlack * slack < slack, rejects it.
//  The premise is coverage: discs of radius 2.5 x the dense spacing close every gap between a
//  sheet's samples. A valid patch smaller than the spacing that got no sample is not covered;
//  the profile command measures false positives against exact trimming on every run.
#include "surfel_prefilter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "parallel.h"
#include "surfel_rule.h"
#include "surfel_vulkan.h"

namespace meshoffset::render {
namespace {

constexpr int kTile = 256; // pixels per tile edge; tiles are the parallel unit

struct Top2 {
    double v1 = -std::numeric_limits<double>::infinity(), v2 = -std::numeric_limits<double>::infinity();
    uint64_t k1 = ~0ull, k2 = ~0ull;
    void insert(double v, uint64_t k)
    {
        if (k == k1) {
            v1 = std::max(v1, v);
        } else if (k == k2) {
            v2 = std::max(v2, v);
            if (v2 > v1) std::swap(v1, v2), std::swap(k1, k2);
        } else if (v > v1) {
            v2 = v1, k2 = k1, v1 = v, k1 = k;
        } else if (v > v2) {
            v2 = v, k2 = k;
        }
    }
    double other_than(uint64_t k) const { return k1 != k ? v1 : v2; }
};

//! One view: marks accepted points in `accept` (only ever sets to 1).
size_t splat_view(const OffsetCloud& cloud, const View& view, const ViewFrame& f, const SheetIds& ids,
                  const std::vector<Extent>& extent, double eps, ValidMask& accept, size_t& tested)
{
    tested = 0;
    if (f.facing.empty()) return 0;
    const int tx = (f.W + kTile - 1) / kTile, ty = (f.H + kTile - 1) / kTile;
    const double rp = f.reach_px;

    // Discs by tile (a disc straddling tiles is listed in each), and tested points by tile.
    std::vector<Disc> disc(f.facing.size());
    std::vector<std::vector<uint32_t>> discs(size_t(tx) * ty), points(size_t(tx) * ty);
    for (uint32_t k = 0; k < f.facing.size(); ++k) {
        const Disc& d = disc[k] = disc_of(cloud, f.facing[k], view, f);
        const int x0 = std::max(0, int((d.a - rp) / kTile)), x1 = std::min(tx - 1, int((d.a + rp) / kTile));
        const int y0 = std::max(0, int((d.b - rp) / kTile)), y1 = std::min(ty - 1, int((d.b + rp) / kTile));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) discs[size_t(y) * tx + x].push_back(k);
        if (d.tested)
            points[size_t(std::clamp(int(d.b) / kTile, 0, ty - 1)) * tx + std::clamp(int(d.a) / kTile, 0, tx - 1)].push_back(k);
    }

    std::vector<size_t> accepted_in(discs.size(), 0);
    parallel_for(discs.size(), [&](size_t b, size_t e) {
        std::vector<Top2> pix(size_t(kTile) * kTile);
        for (size_t t = b; t < e; ++t) {
            if (points[t].empty()) continue;
            std::fill(pix.begin(), pix.end(), Top2{});
            const int ox = int(t % tx) * kTile, oy = int(t / tx) * kTile;
            for (uint32_t k : discs[t]) {
                const Disc& d = disc[k];
                const int x0 = std::max(ox, int(std::floor(d.a - rp))), x1 = std::min(ox + kTile - 1, int(std::ceil(d.a + rp)));
                const int y0 = std::max(oy, int(std::floor(d.b - rp))), y1 = std::min(oy + kTile - 1, int(std::ceil(d.b + rp)));
                const uint32_t key = ids.id[f.facing[k]];
                const Extent& clip = extent[key];
                for (int y = y0; y <= y1; ++y)
                    for (int x = x0; x <= x1; ++x) {
                        const double da = x + 0.5 - d.a, db = y + 0.5 - d.b;
                        if (da * da + db * db > rp * rp || !clip.contains(x + 0.5, y + 0.5)) continue;
                        pix[size_t(y - oy) * kTile + (x - ox)].insert(disc_bound(d, da, db), key);
                    }
            }
            for (uint32_t k : points[t]) {
                const Disc& d = disc[k];
                const uint32_t i = f.facing[k];
                const int x = std::clamp(int(d.a) - ox, 0, kTile - 1), y = std::clamp(int(d.b) - oy, 0, kTile - 1);
                const double front = pix[size_t(y) * kTile + x].other_than(ids.id[i]);
                if (d.depth >= front - eps && !accept[i]) {
                    accept[i] = 1; // distinct i per tile: points are listed in one tile only
                    ++accepted_in[t];
                }
            }
        }
    }, 1);
    for (const auto& pts : points) tested += pts.size();
    size_t accepted = 0;
    for (size_t a : accepted_in) accepted += a;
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
    auto extents = [&](const View& v, const ViewFrame& frame) {
        return sheet_extents(ids, request.mesh, request.topology, request.distance, request.spacing / request.distance, v,
                             frame);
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
                const ViewFrame frame = frame_view(cloud, v, request.spacing);
                vs.accepted = splatter.splat_view(cloud, ids, extents(v, frame), v, frame, eps, res.outcome.surely_valid,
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
            const ViewFrame frame = frame_view(cloud, v, request.spacing);
            vs.accepted = splat_view(cloud, v, frame, ids, extents(v, frame), eps, res.outcome.surely_valid, vs.tested);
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
