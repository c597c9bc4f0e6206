// Paper §3.3 (surfel prefilter) with a visibility rule that cannot accept an invalid point:
//
//  * An invalid point p lies more than `slack` inside the offset solid (dist is 1-Lipschitz), so
//    the ray p + t dir towards the camera leaves the solid through O at a point q with
//    t > slack. q's nearest point on M lies on a face, edge or vertex whose sheet holds q
//    inside that sheet's extent (surfel_rule.h), and q is where the ray leaves that plane,
//    cylinder or sphere (its normal faces the camera): the exit root of the line.
//  * Coverage: every point of a sheet's extent is within R = kSurfelRadius x spacing of one of
//    the sheet's samples, and that sample's normal is within R / d of q's, so it is listed in
//    the view's grid within R of q's image position, which is p's.
//  * So p is rejected when any sheet other than its own, with a listed point within R of p's
//    image position, meets the line inside its extent at t > eps_depth, eps_depth =
//    kDepthEpsOfSlack x slack < slack. Its own sheet cannot hold q: p is the line's exit
//    root of its own plane, cylinder or sphere (p faces the camera), so there is no later one.
//  The premise is coverage: a valid patch smaller than the spacing that got no sample is not
//  covered; the profile command measures false positives against exact trimming on every run.
//  A valid point is accepted when the line from it meets no sheet in front of it within the
//  sheets' extents, which is visibility against the sheets themselves; the extents are
//  supersets (a sheet's part inside the solid is in them), but a ray from a point that is
//  seen never meets those parts. So recall is what the views see of the surface, less the
//  points more oblique to every view than kMinFacing and those within eps_depth of a sheet
//  in front of them (a valid point can lie up to `slack` inside a neighbouring sheet).
//  Departure from the paper's surfel rasterisation: no image, no per-pixel depth. A surfel
//  rasterised into pixels stands above its neighbours wherever its sheet curves or ends; at
//  sheet junctions on tessellated parts that lost most of the recall (bench/results).
#include "surfel_prefilter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <glm/geometric.hpp>

#include "parallel.h"
#include "surfel_rule.h"
#include "surfel_vulkan.h"

namespace meshoffset::render {
namespace {

//! The rule for one listed entry: is its point judged and seen? (Both backends.)
bool accepts(const OffsetCloud& cloud, const View& view, const ViewGrid& v, const SheetGeometries& geo, double d,
             double eps, size_t k)
{
    if (!v.tested[k]) return false;
    const uint32_t own = v.sheet[k];
    const glm::dvec3 p = cloud.position[v.point[k]];
    constexpr int kSeen = 16; // sheets already asked, so that each is asked once (when fewer)
    uint32_t seen[kSeen];
    int nseen = 0;
    int cx, cy;
    v.cell_xy(v.a[k], v.b[k], cx, cy);
    const double rr = v.radius * v.radius;
    const int x0 = std::max(0, cx - 1), x1 = std::min(v.W - 1, cx + 1);
    for (int y = std::max(0, cy - 1); y <= std::min(v.H - 1, cy + 1); ++y) {
        // Cells x0 .. x1 of a row are one run of entries (cell order).
        const size_t row = size_t(y) * v.W;
        for (uint32_t j = v.start[row + x0]; j < v.start[row + x1 + 1]; ++j) {
            const uint32_t sheet = v.sheet[j];
            if (sheet == own) continue;
            const double da = v.a[j] - v.a[k], db = v.b[j] - v.b[k];
            if (da * da + db * db > rr) continue;
            if (std::find(seen, seen + nseen, sheet) != seen + nseen) continue;
            if (nseen < kSeen) seen[nseen++] = sheet;
            if (sheet_in_front(geo, geo.sheet[sheet], p, view.dir, d, eps)) return false;
        }
    }
    return true;
}

//! One view on the CPU: marks accepted points in `accept` (only ever sets to 1); points an
//! earlier view accepted are not judged again.
size_t splat_view(const OffsetCloud& cloud, const View& view, const ViewGrid& v, const SheetGeometries& geo, double d,
                  double eps, ValidMask& accept)
{
    std::vector<uint8_t> yes(v.size(), 0);
    parallel_for(v.size(), [&](size_t b, size_t e) {
        for (size_t k = b; k < e; ++k) yes[k] = !accept[v.point[k]] && accepts(cloud, view, v, geo, d, eps, k);
    });
    size_t accepted = 0;
    for (size_t k = 0; k < v.size(); ++k) // a point is listed once per view
        if (yes[k]) accept[v.point[k]] = 1, ++accepted;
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
    const SheetGeometries geo = sheet_geometries(ids, request.mesh, request.topology);
    const double d = request.distance;

    // auto: Vulkan where the device is a real GPU with 64-bit floats in shaders (the rule's
    // roots and extents are computed in double, like the CPU's); elsewhere the CPU splatter,
    // which bench/results/prefilter.md measured faster on lavapipe.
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
        if (ctx && options.backend == "auto" && !(ctx->info().is_gpu && ctx->info().float64)) ctx.reset();
        if (ctx && !ctx->info().float64) {
            res.outcome.error = "Vulkan: " + ctx->info().name + " has no 64-bit floats in shaders (shaderFloat64)";
            res.outcome.surely_valid.clear();
            return res;
        }
    }
    res.outcome.backend = ctx ? "vulkan: " + ctx->info().name : "cpu splatter";
    try {
        std::optional<VulkanSplatter> splatter;
        if (ctx) splatter.emplace(*ctx, geo, options.max_buffer_bytes);
        for (const View& v : views) {
            const auto tv = std::chrono::steady_clock::now();
            ViewStats vs;
            vs.direction = v.name;
            const ViewGrid grid = view_grid(cloud, ids, v, request.spacing, d);
            vs.tested = size_t(std::count(grid.tested.begin(), grid.tested.end(), 1));
            if (splatter) {
                VulkanSplatter::Times times;
                vs.accepted = splatter->splat_view(cloud, v, grid, d, eps, res.outcome.surely_valid, times);
                vs.readback_seconds = times.readback_s;
                res.readback_seconds += vs.readback_seconds;
            } else {
                vs.accepted = splat_view(cloud, v, grid, geo, d, eps, res.outcome.surely_valid);
            }
            vs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
            res.views.push_back(vs);
        }
    } catch (const RenderError& e) {
        res = SurfelResult{};
        res.outcome.error = std::string("Vulkan: ") + e.what();
        return res;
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
