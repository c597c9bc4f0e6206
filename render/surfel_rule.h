#pragma once
// Internal to render/: the visibility rule both surfel backends share (the argument is at the
// top of surfel_prefilter.cpp). One view is an orthographic frame; every front-facing point is
// a disc whose per-pixel depth upper bound is `disc_bound()`.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "types/clouds.h"

namespace meshoffset::render {

constexpr double kSurfelRadius = 2.5;     // disc radius in dense spacings (VULKAN-NOTES: >= 2.5 closes holes)
constexpr double kPixelsPerSpacing = 2.0; // pixel = spacing / 2: a disc spans ~10 px
constexpr double kMinFacing = 0.2;        // points more oblique than ~78 degrees are left to exact trim
constexpr double kDepthEpsOfSlack = 0.5;  // eps_depth, below the slack as the argument needs
constexpr double kMaxPixelsPerAxis = 1 << 16;
constexpr double kHalfDiagonal = 0.70710678118654752;

struct View {
    glm::dvec3 dir, e1, e2; // dir points at the camera; depth = dot(p, dir), larger is nearer
    std::string name;
};

inline std::vector<View> make_views(int count)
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

//! The image of one view: pixel size h, origin (amin, bmin), W x H pixels, and its discs.
struct ViewFrame {
    double amin = 0, bmin = 0, h = 0, radius = 0, reach_px = 0;
    int W = 0, H = 0;
    std::vector<uint32_t> facing; // points whose disc is drawn (normal towards the camera)
};

inline ViewFrame frame_view(const OffsetCloud& cloud, const View& view, double spacing)
{
    ViewFrame f;
    f.radius = kSurfelRadius * spacing;
    double h = spacing / kPixelsPerSpacing;
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (uint32_t i = 0; i < cloud.size(); ++i) {
        if (glm::dot(cloud.normal[i], view.dir) <= 0) continue;
        f.facing.push_back(i);
        const double a = glm::dot(cloud.position[i], view.e1), b = glm::dot(cloud.position[i], view.e2);
        amin = std::min(amin, a), amax = std::max(amax, a), bmin = std::min(bmin, b), bmax = std::max(bmax, b);
    }
    if (f.facing.empty()) return f;
    amin -= f.radius + h, bmin -= f.radius + h, amax += f.radius + h, bmax += f.radius + h;
    h = std::max({h, (amax - amin) / kMaxPixelsPerAxis, (bmax - bmin) / kMaxPixelsPerAxis});
    f.amin = amin, f.bmin = bmin, f.h = h;
    f.W = int(std::ceil((amax - amin) / h)), f.H = int(std::ceil((bmax - bmin) / h));
    f.reach_px = (f.radius + h * kHalfDiagonal) / h;
    return f;
}

constexpr double kSteepDisc = 0.1; // a disc more oblique than this is bounded by its highest depth alone

//! A disc in pixel units: centre (a, b), its point's depth, the plane's depth s0 at the centre,
//! depth change per pixel (ga, gb), the slope's bound over half a pixel diagonal, and the disc's
//! highest depth anywhere. A steep disc is a flat bound at its top (s0 = top, no slope), which
//! is still an upper bound and keeps the numbers small enough for float (surfel_vulkan.cpp).
struct Disc {
    double a, b, depth, s0, ga, gb, slope, top;
    bool tested; // facing enough for its own point to be judged by this view
};

inline Disc disc_of(const OffsetCloud& cloud, uint32_t j, const View& view, const ViewFrame& f)
{
    const glm::dvec3 p = cloud.position[j], nrm = cloud.normal[j];
    const double na = glm::dot(nrm, view.e1), nb = glm::dot(nrm, view.e2), nv = glm::dot(nrm, view.dir);
    Disc d;
    d.a = (glm::dot(p, view.e1) - f.amin) / f.h, d.b = (glm::dot(p, view.e2) - f.bmin) / f.h;
    d.depth = glm::dot(p, view.dir);
    d.top = d.depth + f.radius * std::sqrt(std::max(0.0, 1 - nv * nv));
    if (nv >= kSteepDisc) {
        d.s0 = d.depth, d.ga = -na / nv * f.h, d.gb = -nb / nv * f.h;
        d.slope = std::sqrt(d.ga * d.ga + d.gb * d.gb) * kHalfDiagonal;
    } else {
        d.s0 = d.top, d.ga = d.gb = d.slope = 0;
    }
    d.tested = nv >= kMinFacing;
    static_assert(kMinFacing >= kSteepDisc, "a tested point's s0 is its depth");
    return d;
}

//! Upper bound of the disc's depth over the pixel whose centre is (da, db) pixels from its centre.
inline double disc_bound(const Disc& d, double da, double db) { return std::min(d.s0 + d.ga * da + d.gb * db + d.slope, d.top); }

inline uint64_t sheet_key(const SheetRef& s) { return (uint64_t(s.kind) << 32) | s.entity; }

} // namespace meshoffset::render
