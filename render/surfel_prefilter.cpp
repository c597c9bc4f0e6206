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

namespace meshoffset::render {
namespace {

constexpr double kSurfelRadius = 2.5;     // disc radius in dense spacings (VULKAN-NOTES: >= 2.5 closes holes)
constexpr double kPixelsPerSpacing = 2.0; // pixel = spacing / 2: a disc spans ~10 px
constexpr double kMinFacing = 0.2;        // points more oblique than ~78 degrees are left to exact trim
constexpr double kDepthEpsOfSlack = 0.5;  // eps_depth, below the slack as the argument needs
constexpr int kTile = 256;                // pixels per tile edge; tiles are the parallel unit
constexpr double kMaxPixelsPerAxis = 1 << 16;
constexpr double kHalfDiagonal = 0.70710678118654752;

struct View {
    glm::dvec3 dir, e1, e2;
    std::string name;
};

std::vector<View> make_views(int count)
{
    std::vector<glm::dvec3> dirs = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    if (count >= 14)
        for (int x : {-1, 1})
            for (int y : {-1, 1})
                for (int z : {-1, 1}) dirs.push_back(glm::normalize(glm::dvec3(x, y, z)));
    if (count >= 26)
        for (int a = 0; a < 3; ++a)
            for (int s1 : {-1, 1})
                for (int s2 : {-1, 1}) {
                    glm::dvec3 v(0);
                    v[(a + 1) % 3] = s1, v[(a + 2) % 3] = s2;
                    dirs.push_back(glm::normalize(v));
                }
    std::vector<View> views;
    for (const auto& d : dirs) {
        View v;
        v.dir = d;
        const glm::dvec3 h = std::abs(d.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        v.e1 = glm::normalize(glm::cross(d, h));
        v.e2 = glm::cross(d, v.e1);
        char buf[64];
        std::snprintf(buf, sizeof buf, "(%+.2f %+.2f %+.2f)", d.x, d.y, d.z);
        v.name = buf;
        views.push_back(v);
    }
    return views;
}

uint64_t sheet_key(const SheetRef& s) { return (uint64_t(s.kind) << 32) | s.entity; }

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
size_t splat_view(const OffsetCloud& cloud, const View& view, double spacing, double eps, ValidMask& accept,
                  size_t& tested)
{
    const size_t n = cloud.size();
    const double radius = kSurfelRadius * spacing;
    double h = spacing / kPixelsPerSpacing;
    std::vector<uint32_t> facing;
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (uint32_t i = 0; i < n; ++i) {
        if (glm::dot(cloud.normal[i], view.dir) <= 0) continue;
        facing.push_back(i);
        const double a = glm::dot(cloud.position[i], view.e1), b = glm::dot(cloud.position[i], view.e2);
        amin = std::min(amin, a), amax = std::max(amax, a), bmin = std::min(bmin, b), bmax = std::max(bmax, b);
    }
    if (facing.empty()) return 0;
    amin -= radius + h, bmin -= radius + h, amax += radius + h, bmax += radius + h;
    h = std::max({h, (amax - amin) / kMaxPixelsPerAxis, (bmax - bmin) / kMaxPixelsPerAxis});
    const int W = int(std::ceil((amax - amin) / h)), H = int(std::ceil((bmax - bmin) / h));
    const int tx = (W + kTile - 1) / kTile, ty = (H + kTile - 1) / kTile;
    const double reach = radius + h * kHalfDiagonal;

    // Discs by tile (a disc straddling tiles is listed in each), and tested points by tile.
    auto tile_range = [&](uint32_t i, int& x0, int& x1, int& y0, int& y1) {
        const double a = (glm::dot(cloud.position[i], view.e1) - amin) / h, b = (glm::dot(cloud.position[i], view.e2) - bmin) / h;
        x0 = std::max(0, int((a - reach / h) / kTile)), x1 = std::min(tx - 1, int((a + reach / h) / kTile));
        y0 = std::max(0, int((b - reach / h) / kTile)), y1 = std::min(ty - 1, int((b + reach / h) / kTile));
    };
    auto own_tile = [&](uint32_t i) {
        const int x = int((glm::dot(cloud.position[i], view.e1) - amin) / h) / kTile;
        const int y = int((glm::dot(cloud.position[i], view.e2) - bmin) / h) / kTile;
        return size_t(std::clamp(y, 0, ty - 1)) * tx + std::clamp(x, 0, tx - 1);
    };
    std::vector<std::vector<uint32_t>> discs(size_t(tx) * ty), points(size_t(tx) * ty);
    for (uint32_t i : facing) {
        int x0, x1, y0, y1;
        tile_range(i, x0, x1, y0, y1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) discs[size_t(y) * tx + x].push_back(i);
        if (glm::dot(cloud.normal[i], view.dir) >= kMinFacing) points[own_tile(i)].push_back(i);
    }

    std::vector<size_t> accepted_in(discs.size(), 0);
    parallel_for(discs.size(), [&](size_t b, size_t e) {
        std::vector<Top2> pix(size_t(kTile) * kTile);
        for (size_t t = b; t < e; ++t) {
            if (points[t].empty()) continue;
            std::fill(pix.begin(), pix.end(), Top2{});
            const int ox = int(t % tx) * kTile, oy = int(t / tx) * kTile;
            for (uint32_t j : discs[t]) {
                const glm::dvec3 p = cloud.position[j], nrm = cloud.normal[j];
                const double na = glm::dot(nrm, view.e1), nb = glm::dot(nrm, view.e2), nv = glm::dot(nrm, view.dir);
                const double a = (glm::dot(p, view.e1) - amin) / h, bb = (glm::dot(p, view.e2) - bmin) / h;
                const double s = glm::dot(p, view.dir);
                const double ga = -na / nv * h, gb = -nb / nv * h; // depth change per pixel
                const double slope_bound = std::sqrt(ga * ga + gb * gb) * kHalfDiagonal;
                const double disc_top = s + radius * std::sqrt(std::max(0.0, 1 - nv * nv));
                const double rp = reach / h;
                const int x0 = std::max(ox, int(std::floor(a - rp))), x1 = std::min(ox + kTile - 1, int(std::ceil(a + rp)));
                const int y0 = std::max(oy, int(std::floor(bb - rp))), y1 = std::min(oy + kTile - 1, int(std::ceil(bb + rp)));
                const uint64_t key = sheet_key(cloud.sheet[j]);
                for (int y = y0; y <= y1; ++y)
                    for (int x = x0; x <= x1; ++x) {
                        const double da = x + 0.5 - a, db = y + 0.5 - bb;
                        if (da * da + db * db > rp * rp) continue;
                        const double top = std::min(s + ga * da + gb * db + slope_bound, disc_top);
                        pix[size_t(y - oy) * kTile + (x - ox)].insert(top, key);
                    }
            }
            for (uint32_t i : points[t]) {
                const glm::dvec3 p = cloud.position[i];
                const int x = std::clamp(int((glm::dot(p, view.e1) - amin) / h) - ox, 0, kTile - 1);
                const int y = std::clamp(int((glm::dot(p, view.e2) - bmin) / h) - oy, 0, kTile - 1);
                const double front = pix[size_t(y) * kTile + x].other_than(sheet_key(cloud.sheet[i]));
                if (glm::dot(p, view.dir) >= front - eps && !accept[i]) {
                    accept[i] = 1; // distinct i per tile: points are listed in one tile only
                    ++accepted_in[t];
                }
            }
        }
    }, 1);
    tested = 0;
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
    if (options.backend != "cpu") {
        res.outcome.error = "unknown prefilter backend '" + options.backend + "' (cpu)";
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
    res.outcome.backend = "cpu splatter";
    res.outcome.surely_valid.assign(cloud.size(), 0);
    const double eps = kDepthEpsOfSlack * request.slack;
    for (const View& v : make_views(options.views)) {
        const auto tv = std::chrono::steady_clock::now();
        ViewStats vs;
        vs.direction = v.name;
        vs.accepted = splat_view(cloud, v, request.spacing, eps, res.outcome.surely_valid, vs.tested);
        vs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
        res.views.push_back(vs);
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
