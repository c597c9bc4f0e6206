#pragma once
// Internal to render/: the visibility rule both surfel backends share (the argument is at the
// top of surfel_prefilter.cpp). One view is an orthographic frame; the points that (nearly)
// face it are binned by image position in cells one surfel radius wide; a tested point looks
// up the sheets with a point within that radius of its image position and asks each whether
// it lies in front of it along the view direction, from the sheet's exact surface.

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

constexpr double kSurfelRadius = 2.5;    // surfel radius in dense spacings (VULKAN-NOTES: >= 2.5 closes holes)
constexpr double kMinFacing = 0.05;      // a point more oblique to a view than ~87 degrees is not judged by it
constexpr double kDepthEpsOfSlack = 0.9; // eps_depth, below the slack as the argument needs
constexpr double kMaxCellsPerAxis = 1 << 14;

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

//! One view's points, binned by image position (a, b relative to the middle of the view) in
//! cells one surfel radius wide; entries are stored in cell order (cell c holds entries
//! start[c] .. start[c + 1]).
struct ViewGrid {
    double radius = 0, cell = 0, amin = 0, bmin = 0;
    int W = 0, H = 0;
    std::vector<uint32_t> start;
    std::vector<double> a, b;
    std::vector<uint32_t> sheet, point; // dense sheet id and cloud index of each entry
    std::vector<uint8_t> tested;        // facing the view enough to be judged by it
    size_t size() const { return point.size(); }
    void cell_xy(double x, double y, int& cx, int& cy) const
    {
        cx = std::clamp(int((x - amin) / cell), 0, W - 1), cy = std::clamp(int((y - bmin) / cell), 0, H - 1);
    }
};

//! Lists every point whose normal is within reach of facing the view: the exit point q of the
//! argument faces it, and a sample of q's sheet within R of q has a normal within R / d of
//! q's (for a plane the same normal, for a cylinder or sphere of radius d the chord bound).
inline ViewGrid view_grid(const OffsetCloud& cloud, const SheetIds& ids, const View& view, double spacing, double d)
{
    ViewGrid v;
    v.radius = kSurfelRadius * spacing;
    const double reach = -std::min(1.0, 1.01 * v.radius / d);
    std::vector<uint32_t> listed;
    for (uint32_t i = 0; i < cloud.size(); ++i)
        if (glm::dot(cloud.normal[i], view.dir) > reach) listed.push_back(i);
    if (listed.empty()) return v;
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    std::vector<std::array<double, 2>> ab(listed.size());
    for (size_t k = 0; k < listed.size(); ++k) {
        const glm::dvec3 p = cloud.position[listed[k]];
        ab[k] = {glm::dot(p, view.e1), glm::dot(p, view.e2)};
        for (int c = 0; c < 2; ++c) lo[c] = std::min(lo[c], ab[k][c]), hi[c] = std::max(hi[c], ab[k][c]);
    }
    const double a_mid = 0.5 * (lo[0] + hi[0]), b_mid = 0.5 * (lo[1] + hi[1]);
    // A hair wider than the radius, so that rounding in the binning cannot put two entries
    // within the radius of each other two cells apart.
    v.cell = std::max({v.radius * (1 + 1e-9), (hi[0] - lo[0]) / kMaxCellsPerAxis, (hi[1] - lo[1]) / kMaxCellsPerAxis});
    v.amin = lo[0] - a_mid - v.cell, v.bmin = lo[1] - b_mid - v.cell;
    v.W = int((hi[0] - lo[0]) / v.cell) + 3, v.H = int((hi[1] - lo[1]) / v.cell) + 3;
    std::vector<uint32_t> cell_of(listed.size());
    std::vector<uint32_t> count(size_t(v.W) * v.H + 1, 0);
    for (size_t k = 0; k < listed.size(); ++k) {
        ab[k][0] -= a_mid, ab[k][1] -= b_mid;
        int cx, cy;
        v.cell_xy(ab[k][0], ab[k][1], cx, cy);
        cell_of[k] = uint32_t(cy * v.W + cx);
        ++count[cell_of[k] + 1];
    }
    for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    v.start = count;
    const size_t n = listed.size();
    v.a.resize(n), v.b.resize(n), v.sheet.resize(n), v.point.resize(n), v.tested.resize(n);
    for (size_t k = 0; k < n; ++k) {
        const uint32_t e = count[cell_of[k]]++, i = listed[k];
        v.a[e] = ab[k][0], v.b[e] = ab[k][1], v.point[e] = i, v.sheet[e] = ids.id[i];
        v.tested[e] = glm::dot(cloud.normal[i], view.dir) >= kMinFacing;
    }
    return v;
}

//! Each sheet's exact surface and a superset of its extent (the part that can be the offset O):
//! a plane sheet is its face moved by d (foot inside the triangle); a cylinder's point has its
//! foot on the edge and its direction m (perpendicular to the edge) away from both faces
//! (m . (c - foot) <= 0 for each face's third corner c); a sphere's point has its direction away
//! from every neighbour (m . (w - v) <= 0). Where the foot x is the nearest point of M to
//! q = x + d m, M near x is not closer, which gives these conditions; at a convex edge or
//! vertex they are its whole normal cone, elsewhere a superset of it (a superset only costs
//! recall).
struct SheetGeometry {
    SheetKind kind = SheetKind::plane;
    bool known = false;
    glm::dvec3 o{0}, e1{0}, e2{0}, n{0}; // plane: corner, edges, unit normal; cylinder: end, edge, face directions
    uint32_t nb_begin = 0, nb_end = 0;   // sphere: its neighbours' offsets w - v in SheetGeometries::nb
};

struct SheetGeometries {
    std::vector<SheetGeometry> sheet;
    std::vector<glm::dvec3> nb;
};

inline SheetGeometries sheet_geometries(const SheetIds& ids, const Mesh* mesh, const MeshTopology* topo)
{
    SheetGeometries out;
    out.sheet.resize(ids.sheet.size());
    if (!mesh || !topo) return out;
    const auto& P = mesh->positions;
    for (size_t s = 0; s < ids.sheet.size(); ++s) {
        const SheetRef sh = ids.sheet[s];
        SheetGeometry& g = out.sheet[s];
        g.kind = sh.kind;
        if (sh.kind == SheetKind::plane) {
            const auto& t = mesh->triangles[sh.entity];
            g.o = P[t[0]], g.e1 = P[t[1]] - g.o, g.e2 = P[t[2]] - g.o;
            const glm::dvec3 n = glm::cross(g.e1, g.e2);
            if (!(glm::length(n) > 0)) continue;
            g.n = glm::normalize(n);
        } else if (sh.kind == SheetKind::cylinder) {
            const auto& ed = topo->edges[sh.entity];
            if (ed.face_count != 2) continue;
            g.o = P[ed.v[0]], g.e1 = P[ed.v[1]] - g.o;
            const double ll = glm::dot(g.e1, g.e1);
            if (!(ll > 0)) continue;
            glm::dvec3 w[2];
            for (int k = 0; k < 2; ++k) {
                glm::dvec3 c = g.o;
                for (uint32_t v : mesh->triangles[ed.faces[k]])
                    if (v != ed.v[0] && v != ed.v[1]) c = P[v];
                w[k] = (c - g.o) - glm::dot(c - g.o, g.e1) / ll * g.e1;
            }
            g.e2 = w[0], g.n = w[1];
        } else if (sh.kind == SheetKind::sphere) {
            const uint32_t v = sh.entity;
            g.o = P[v];
            g.nb_begin = uint32_t(out.nb.size());
            // Each neighbour once (two faces share it), so the hot test asks it once.
            std::vector<uint32_t> nb;
            for (uint32_t k = topo->vertex_offsets[v]; k < topo->vertex_offsets[v + 1]; ++k)
                for (uint32_t w : mesh->triangles[topo->vertex_faces[k]])
                    if (w != v) nb.push_back(w);
            std::sort(nb.begin(), nb.end());
            nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
            for (uint32_t w : nb) out.nb.push_back(P[w] - g.o);
            g.nb_end = uint32_t(out.nb.size());
        } else {
            continue;
        }
        g.known = true;
    }
    return out;
}

//! The larger root of a t^2 + 2 b t + c (the line's exit from a cylinder or ball, whose normal
//! faces the line), -inf where it misses. A line within a hair of tangent (disc > -1e-9 a r^2,
//! r the radius) counts as touching: at a grazing exit the sign of a rounded discriminant
//! would otherwise decide, and two backends that round differently would disagree. The
//! larger root is formed without cancellation (c / a over the smaller one where b > 0).
inline double exit_root(double a, double b, double c, double ar2)
{
    const double disc = b * b - a * c;
    if (disc < -1e-9 * ar2) return -HUGE_VAL;
    const double q = std::sqrt(std::max(disc, 0.0));
    return b <= 0 ? (q - b) / a : c / (-b - q);
}

//! Does the line p + t dir meet sheet \p g inside its extent at some t > eps? Unknown sheets
//! and lines lying in a sheet answer yes (the caller rejects the point).
inline bool sheet_in_front(const SheetGeometries& all, const SheetGeometry& g, const glm::dvec3& p, const glm::dvec3& dir,
                           double d, double eps)
{
    constexpr double kGrow = 1e-9; // relative: extents a hair larger than exact, against rounding
    if (!g.known) return true;
    if (g.kind == SheetKind::plane) {
        const double nd = glm::dot(g.n, dir), h = glm::dot(g.n, g.o) + d - glm::dot(g.n, p);
        // The ray leaves the solid through the sheet, so only a sheet facing it can be where.
        if (nd < 1e-12) return nd > -1e-12 && std::abs(h) < kGrow * d;
        const double t = h / nd;
        if (!(t > eps)) return false;
        const glm::dvec3 r = p + t * dir - d * g.n - g.o, n = glm::cross(g.e1, g.e2);
        const double nn = glm::dot(n, n);
        const double l1 = glm::dot(glm::cross(r, g.e2), n) / nn, l2 = glm::dot(glm::cross(g.e1, r), n) / nn;
        return l1 >= -kGrow && l2 >= -kGrow && 1 - l1 - l2 >= -kGrow;
    }
    if (g.kind == SheetKind::cylinder) {
        const double ll = glm::dot(g.e1, g.e1);
        const glm::dvec3 r0 = p - g.o;
        const glm::dvec3 pr = r0 - glm::dot(r0, g.e1) / ll * g.e1, pd = dir - glm::dot(dir, g.e1) / ll * g.e1;
        const double a = glm::dot(pd, pd), b = glm::dot(pr, pd), c = glm::dot(pr, pr) - d * d;
        auto inside = [&](double t) {
            const glm::dvec3 r = r0 + t * dir;
            const double s = glm::dot(r, g.e1) / ll;
            if (s < -kGrow || s > 1 + kGrow) return false;
            const glm::dvec3 m = r - s * g.e1;
            return glm::dot(m, g.e2) <= kGrow * d * glm::length(g.e2) && glm::dot(m, g.n) <= kGrow * d * glm::length(g.n);
        };
        if (a < 1e-12) { // line along the axis
            if (std::abs(std::sqrt(std::max(0.0, c + d * d)) - d) > kGrow * d) return false;
            const double t0 = -glm::dot(r0, dir), t1 = glm::dot(g.e1 - r0, dir);
            return std::max(t0, t1) > eps && inside(std::max(t0, t1));
        }
        const double t = exit_root(a, b, c, a * d * d);
        return t > eps && inside(t);
    }
    // sphere
    const glm::dvec3 r0 = p - g.o;
    const double t = exit_root(1, glm::dot(r0, dir), glm::dot(r0, r0) - d * d, d * d);
    if (!(t > eps)) return false;
    const glm::dvec3 m = r0 + t * dir;
    for (uint32_t k = g.nb_begin; k < g.nb_end; ++k)
        if (glm::dot(m, all.nb[k]) > kGrow * d * glm::length(all.nb[k])) return false;
    return true;
}

} // namespace meshoffset::render
