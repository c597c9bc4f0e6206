#pragma once
// Internal to render/: the visibility rule both surfel backends share (the argument is at the
// top of surfel_prefilter.cpp). One view is an orthographic frame; every front-facing point is
// a disc whose per-pixel depth upper bound is `disc_bound()`.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "types/clouds.h"
#include "types/mesh.h"
#include "types/topology.h"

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

//! Dense 32-bit sheet ids: id[i] for each point, and the sheet of each id.
struct SheetIds {
    std::vector<uint32_t> id;
    std::vector<SheetRef> sheet;
};

inline SheetIds dense_sheet_ids(const OffsetCloud& cloud)
{
    SheetIds r;
    r.id.resize(cloud.size());
    std::vector<std::pair<uint64_t, uint32_t>> keys(cloud.size());
    for (uint32_t i = 0; i < cloud.size(); ++i) keys[i] = {sheet_key(cloud.sheet[i]), i};
    std::sort(keys.begin(), keys.end());
    for (size_t k = 0; k < keys.size(); ++k) {
        if (k == 0 || keys[k].first != keys[k - 1].first) r.sheet.push_back(cloud.sheet[keys[k].second]);
        r.id[keys[k].second] = uint32_t(r.sheet.size() - 1);
    }
    return r;
}

// Discs are clipped to their sheet's exact extent: the part of the sheet where it can be the
// offset surface O. A point q of O on a plane sheet lies on the face moved by d; on a cylinder
// sheet its direction from the edge lies in the wedge of the two face normals (q's foot is on
// the edge and q - foot is in the normal cone there). The argument at the top of
// surfel_prefilter.cpp needs only discs over the pixel of such a q, and that pixel's square
// meets the extent's projection; so a pixel whose centre is within half a pixel diagonal of
// the projected extent keeps the disc, any other drops it. Without the clip a disc stands
// above a neighbouring sheet near every junction and costs that sheet its recall. A sphere
// sheet's extent is the cap its samples were made on (offset_sheets.cpp: around the mean
// normal, out to the farthest face normal plus `widen`), which holds the vertex's normal cone.
constexpr int kClipEdges = 10;
constexpr double kClipGrowth = kHalfDiagonal + 0.05; // + float rounding of the Vulkan test (< 0.01 px)

//! Convex polygon in pixel coordinates: inside iff nx x + ny y + c >= 0 for every edge.
struct Extent {
    std::array<std::array<double, 3>, kClipEdges> edge{};
    int edges = 0; // 0: not clipped
    bool contains(double x, double y) const
    {
        for (int k = 0; k < edges; ++k)
            if (edge[k][0] * x + edge[k][1] * y + edge[k][2] < 0) return false;
        return true;
    }
};

inline Extent extent_of_points(std::vector<std::array<double, 2>> pts)
{
    // Andrew's monotone chain, counter-clockwise, collinear points dropped.
    std::sort(pts.begin(), pts.end());
    auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b) {
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    };
    std::vector<std::array<double, 2>> hull(2 * pts.size());
    size_t k = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
        while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
        hull[k++] = pts[i];
    }
    for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
        hull[k++] = pts[i];
    }
    hull.resize(k > 0 ? k - 1 : 0);
    Extent e;
    if (hull.size() < 3 || hull.size() > size_t(kClipEdges)) return e; // degenerate seen edge-on: no clip
    for (size_t i = 0; i < hull.size(); ++i) {
        const auto& p = hull[i];
        const auto& q = hull[(i + 1) % hull.size()];
        const double dx = q[0] - p[0], dy = q[1] - p[1], len = std::hypot(dx, dy);
        if (!(len > 0)) return Extent{};
        const double nx = -dy / len, ny = dx / len;
        e.edge[i] = {nx, ny, -(nx * p[0] + ny * p[1]) + kClipGrowth};
    }
    e.edges = int(hull.size());
    return e;
}

//! The extent of every sheet in one view; empty (no clipping) without a mesh.
inline std::vector<Extent> sheet_extents(const SheetIds& ids, const Mesh* mesh, const MeshTopology* topo, double d,
                                         double widen, const View& view, const ViewFrame& f)
{
    std::vector<Extent> ext(ids.sheet.size());
    if (!mesh || !topo || f.h <= 0) return ext;
    auto px = [&](const glm::dvec3& p) {
        return std::array<double, 2>{(glm::dot(p, view.e1) - f.amin) / f.h, (glm::dot(p, view.e2) - f.bmin) / f.h};
    };
    auto normal_of = [&](uint32_t face) {
        const auto& t = mesh->triangles[face];
        const glm::dvec3 n = glm::cross(mesh->positions[t[1]] - mesh->positions[t[0]], mesh->positions[t[2]] - mesh->positions[t[0]]);
        const double l = glm::length(n);
        return l > 0 ? n / l : glm::dvec3(0);
    };
    for (size_t s = 0; s < ids.sheet.size(); ++s) {
        const SheetRef sh = ids.sheet[s];
        if (sh.kind == SheetKind::plane) {
            const glm::dvec3 n = normal_of(sh.entity);
            if (glm::dot(n, n) == 0) continue;
            std::vector<std::array<double, 2>> pts;
            for (uint32_t v : mesh->triangles[sh.entity]) pts.push_back(px(mesh->positions[v] + d * n));
            ext[s] = extent_of_points(pts);
        } else if (sh.kind == SheetKind::cylinder) {
            const auto& ed = topo->edges[sh.entity];
            if (ed.face_count != 2) continue;
            const glm::dvec3 u = normal_of(ed.faces[0]), n1 = normal_of(ed.faces[1]);
            const glm::dvec3 w0 = n1 - glm::dot(n1, u) * u;
            if (glm::dot(u, u) == 0 || glm::length(w0) < 1e-12) continue;
            const glm::dvec3 w = glm::normalize(w0);
            const double alpha = std::atan2(glm::dot(n1, w), glm::dot(n1, u));
            if (!(alpha > 0) || alpha >= 3.1) continue;
            // The arc of each half lies in the triangle of its ends and their tangents' meeting point.
            auto dir = [&](double phi) { return std::cos(phi) * u + std::sin(phi) * w; };
            const glm::dvec3 r0 = dir(0), r1 = dir(alpha / 2), r2 = dir(alpha);
            const double lift = 1 + std::cos(alpha / 2);
            const glm::dvec3 dirs[5] = {r0, r1, r2, (r0 + r1) / lift, (r1 + r2) / lift};
            std::vector<std::array<double, 2>> pts;
            for (uint32_t v : ed.v)
                for (const glm::dvec3& r : dirs) pts.push_back(px(mesh->positions[v] + d * r));
            ext[s] = extent_of_points(pts);
        } else if (sh.kind == SheetKind::sphere) {
            const uint32_t v = sh.entity;
            glm::dvec3 axis(0);
            for (uint32_t k = topo->vertex_offsets[v]; k < topo->vertex_offsets[v + 1]; ++k) axis += normal_of(topo->vertex_faces[k]);
            if (glm::length(axis) < 1e-12) continue;
            axis = glm::normalize(axis);
            double angle = 0;
            for (uint32_t k = topo->vertex_offsets[v]; k < topo->vertex_offsets[v + 1]; ++k)
                angle = std::max(angle, std::acos(std::clamp(glm::dot(axis, normal_of(topo->vertex_faces[k])), -1.0, 1.0)));
            angle += widen;
            if (angle > 1.2) continue; // the cone around a wide cap reaches far out: no clip
            // The cap lies in the cone from axis / cos(angle) to its rim circle; an octagon
            // around the rim circle and that apex hold it.
            const glm::dvec3 e1 = glm::normalize(std::abs(axis.x) < 0.6 ? glm::cross(axis, glm::dvec3(1, 0, 0))
                                                                         : glm::cross(axis, glm::dvec3(0, 1, 0)));
            const glm::dvec3 e2 = glm::cross(axis, e1);
            const double rim = std::sin(angle) / std::cos(3.14159265358979 / 8), z = std::cos(angle);
            std::vector<std::array<double, 2>> pts{px(mesh->positions[v] + d / z * axis)};
            for (int k = 0; k < 8; ++k) {
                const double a = k * 3.14159265358979 / 4;
                pts.push_back(px(mesh->positions[v] + d * (z * axis + rim * (std::cos(a) * e1 + std::sin(a) * e2))));
            }
            ext[s] = extent_of_points(pts);
        }
    }
    return ext;
}

} // namespace meshoffset::render
