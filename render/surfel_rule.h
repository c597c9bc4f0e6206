#pragma once
// Internal to render/: the visibility rule both surfel backends share (the argument is at the
// top of surfel_prefilter.cpp). One view is an orthographic frame; every front-facing point is
// a disc in its tangent plane, binned in a grid of cells one disc radius wide; a tested point
// looks up the discs of other sheets over its own image position.

#include <algorithm>
#include <cfloat>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "types/clouds.h"
#include "types/mesh.h"
#include "offset_sheets.h"
#include "types/topology.h"

namespace meshoffset::render {

constexpr double kSurfelRadius = 2.5; // disc radius in dense spacings (VULKAN-NOTES: >= 2.5 closes holes)
constexpr double kMinFacing = 0.2;    // points more oblique than ~78 degrees are left to exact trim
constexpr double kDepthEpsOfSlack = 0.5; // eps_depth, below the slack as the argument needs
constexpr double kSteepDisc = 0.1;    // a disc more oblique than this is bounded by its highest depth alone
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

//! A disc in view coordinates (a, b across the view, depth towards the camera, all relative to
//! the middle of the view's discs): its point's depth, the plane's depth s0 at the centre,
//! depth change per unit (ga, gb) and the disc's highest depth. A steep disc is a flat bound at
//! its top (s0 = top, no slope): still an upper bound, and the numbers stay small for float.
struct Disc {
    double a, b, depth, s0, ga, gb, top;
    bool tested; // facing enough for its own point to be judged by this view
};

struct ViewDiscs {
    double a_mid = 0, b_mid = 0, s_mid = 0; // world coordinates of the relative origin
    double radius = 0, cell = 0, amin = 0, bmin = 0;
    int W = 0, H = 0;              // cells
    std::vector<uint32_t> facing;  // cloud index of each disc
    std::vector<Disc> disc;
    std::vector<uint32_t> start, items; // discs of cell c: items[start[c] .. start[c + 1])
    double extent_ab = 0, extent_depth = 0; // largest |a|, |b| and |depth| (for float margins)
    void cell_xy(double a, double b, int& x, int& y) const
    {
        x = std::clamp(int((a - amin) / cell), 0, W - 1), y = std::clamp(int((b - bmin) / cell), 0, H - 1);
    }
    int cell_of(double a, double b) const
    {
        int x, y;
        cell_xy(a, b, x, y);
        return y * W + x;
    }
};

inline ViewDiscs view_discs(const OffsetCloud& cloud, const View& view, double spacing)
{
    ViewDiscs v;
    v.radius = kSurfelRadius * spacing;
    for (uint32_t i = 0; i < cloud.size(); ++i)
        if (glm::dot(cloud.normal[i], view.dir) > 0) v.facing.push_back(i);
    if (v.facing.empty()) return v;
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t i : v.facing) {
        const glm::dvec3 p = cloud.position[i];
        const double c[3] = {glm::dot(p, view.e1), glm::dot(p, view.e2), glm::dot(p, view.dir)};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
    }
    v.a_mid = 0.5 * (lo[0] + hi[0]), v.b_mid = 0.5 * (lo[1] + hi[1]), v.s_mid = 0.5 * (lo[2] + hi[2]);
    v.cell = std::max({v.radius, (hi[0] - lo[0]) / kMaxCellsPerAxis, (hi[1] - lo[1]) / kMaxCellsPerAxis});
    v.amin = lo[0] - v.a_mid - v.cell, v.bmin = lo[1] - v.b_mid - v.cell;
    v.W = int((hi[0] - lo[0]) / v.cell) + 3, v.H = int((hi[1] - lo[1]) / v.cell) + 3;
    v.disc.resize(v.facing.size());
    for (size_t k = 0; k < v.facing.size(); ++k) {
        const glm::dvec3 p = cloud.position[v.facing[k]], nrm = cloud.normal[v.facing[k]];
        const double na = glm::dot(nrm, view.e1), nb = glm::dot(nrm, view.e2), nv = glm::dot(nrm, view.dir);
        Disc& d = v.disc[k];
        d.a = glm::dot(p, view.e1) - v.a_mid, d.b = glm::dot(p, view.e2) - v.b_mid, d.depth = glm::dot(p, view.dir) - v.s_mid;
        d.top = d.depth + v.radius * std::sqrt(std::max(0.0, 1 - nv * nv));
        if (nv >= kSteepDisc) d.s0 = d.depth, d.ga = -na / nv, d.gb = -nb / nv;
        else d.s0 = d.top, d.ga = d.gb = 0;
        d.tested = nv >= kMinFacing;
        static_assert(kMinFacing >= kSteepDisc, "a tested point's s0 is its depth");
        v.extent_ab = std::max({v.extent_ab, std::abs(d.a), std::abs(d.b)});
        v.extent_depth = std::max({v.extent_depth, std::abs(d.depth), std::abs(d.top)});
    }
    std::vector<uint32_t> count(size_t(v.W) * v.H + 1, 0);
    for (const Disc& d : v.disc) ++count[v.cell_of(d.a, d.b) + 1];
    for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    v.start = count;
    v.items.resize(v.disc.size());
    for (uint32_t k = 0; k < v.disc.size(); ++k) v.items[count[v.cell_of(v.disc[k].a, v.disc[k].b)]++] = k;
    return v;
}

//! Does disc \p d reach the image position (x, y), and how high is it there? The test is the
//! disc's circle of radius R around its centre, not its projected ellipse: a point q of the
//! sheet within R of the disc's point projects inside that circle, and there both the disc's
//! plane (q is on its inner side, and the plane faces the camera) and its top are at least as
//! high as q. The ellipse would miss such a q near a curved sheet's silhouette.
inline bool disc_over(const Disc& d, double radius, double x, double y, double& bound)
{
    const double dx = x - d.a, dy = y - d.b;
    if (dx * dx + dy * dy > radius * radius) return false;
    bound = std::min(d.s0 + d.ga * dx + d.gb * dy, d.top);
    return true;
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

// A point on the line where its plane sheet meets an edge's cylinder (a sample on the face's
// edge) lies on that cylinder too, with the same normal; a ring point at an edge's end lies on
// the vertex's sphere. Those sheets can no more be in front of it than its own (a ray leaving a
// plane, cylinder or sphere outwards never meets it again), but their tangent discs stand
// above it by up to R^2/2d: they are skipped like its own sheet. At most kAlsoOn per point;
// any further ones are simply not skipped.
constexpr int kAlsoOn = 4;
constexpr uint32_t kNoSheet = ~0u;

inline std::vector<std::array<uint32_t, kAlsoOn>> sheets_also_on(const OffsetCloud& cloud, const SheetIds& ids,
                                                                 const Mesh* mesh, const MeshTopology* topo)
{
    std::vector<std::array<uint32_t, kAlsoOn>> also(cloud.size());
    for (auto& a : also) a.fill(kNoSheet);
    if (!mesh || !topo) return also;
    auto id_of = [&](SheetKind kind, uint32_t entity) {
        const SheetRef key{kind, entity};
        auto it = std::lower_bound(ids.sheet.begin(), ids.sheet.end(), key,
                                   [](const SheetRef& x, const SheetRef& y) { return sheet_key(x) < sheet_key(y); });
        return it != ids.sheet.end() && sheet_key(*it) == sheet_key(key) ? uint32_t(it - ids.sheet.begin()) : kNoSheet;
    };
    auto add = [&](size_t i, uint32_t id) {
        if (id == kNoSheet) return;
        for (uint32_t& slot : also[i])
            if (slot == kNoSheet || slot == id) {
                slot = id;
                return;
            }
    };
    auto edge_of = [&](uint32_t f, uint32_t va, uint32_t vb) {
        for (uint32_t e : topo->face_edges[f]) {
            const auto& ed = topo->edges[e];
            if ((ed.v[0] == va && ed.v[1] == vb) || (ed.v[0] == vb && ed.v[1] == va)) return e;
        }
        return kNoSheet;
    };
    for (size_t i = 0; i < cloud.size(); ++i) {
        const SheetRef sh = cloud.sheet[i];
        const glm::dvec3 b = cloud.base[i];
        if (sh.kind == SheetKind::plane) {
            const auto& t = mesh->triangles[sh.entity];
            const glm::dvec3 p0 = mesh->positions[t[0]], e1 = mesh->positions[t[1]] - p0, e2 = mesh->positions[t[2]] - p0;
            const glm::dvec3 n = glm::cross(e1, e2);
            const double nn = glm::dot(n, n);
            if (!(nn > 0)) continue;
            // Barycentric coordinates of the foot; a zero one puts it on the opposite edge.
            const glm::dvec3 r = b - p0;
            const double l1 = glm::dot(glm::cross(r, e2), n) / nn, l2 = glm::dot(glm::cross(e1, r), n) / nn;
            const double lambda[3] = {1 - l1 - l2, l1, l2};
            constexpr double kOnEdge = 1e-9;
            for (int k = 0; k < 3; ++k) {
                if (std::abs(lambda[k]) > kOnEdge) continue;
                const uint32_t e = edge_of(sh.entity, t[(k + 1) % 3], t[(k + 2) % 3]);
                if (e != kNoSheet) add(i, id_of(SheetKind::cylinder, e));
                for (int m = 1; m <= 2; ++m)
                    if (std::abs(lambda[(k + m) % 3] - 1) <= kOnEdge) add(i, id_of(SheetKind::sphere, t[(k + m) % 3]));
            }
        } else if (sh.kind == SheetKind::cylinder) {
            const auto& ed = topo->edges[sh.entity];
            for (uint32_t v : ed.v)
                if (b == mesh->positions[v]) add(i, id_of(SheetKind::sphere, v));
        }
    }
    return also;
}

// Discs are clipped to their sheet's exact extent: the part of the sheet where it can be the
// offset surface O. A point q of O on a plane sheet lies on the face moved by d; on a cylinder
// sheet its direction from the edge lies in the wedge of the two face normals (q's foot is on
// the edge and q - foot is in the normal cone there). The argument at the top of
// surfel_prefilter.cpp needs only discs over the image position of such a q, which is the
// tested point's own; so a disc counts only over its sheet's projected extent. Without the
// clip a disc stands above a neighbouring sheet near every junction and costs that sheet its
// recall. A sphere sheet's extent is a cap around the mean normal out to the farthest face
// normal, which holds a convex vertex's normal cone (spanned by its face normals); at other
// vertices the cap its samples were made on (plus `widen`, offset_sheets.cpp).
constexpr int kClipEdges = 10;
//! How far extents are grown: a point on an extent's edge (where two faces meet, or a view
//! grazing a face's edge: CAD parts are full of both) must test inside in double and in the
//! Vulkan shader's float (whose rounding stays below 16 FLT_EPSILON of the coordinates).
inline double extent_growth(const ViewDiscs& v) { return 16 * double(FLT_EPSILON) * (v.extent_ab + v.radius); }

//! Convex polygon in view coordinates: inside iff nx x + ny y + c >= 0 for every edge.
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

//! \param growth how far the edges move out (the float rounding of the Vulkan test)
inline Extent extent_of_points(std::vector<std::array<double, 2>> pts, double growth)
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
        e.edge[i] = {nx, ny, -(nx * p[0] + ny * p[1]) + growth};
    }
    e.edges = int(hull.size());
    return e;
}

//! What of a sheet's extent does not depend on the view: for a plane or a sphere the points
//! whose projected hull holds it, for a cylinder its edge and wedge (the facing part of the
//! wedge depends on the view). kind == none: the sheet is not clipped.
struct SheetShape {
    enum class Kind { none, hull, wedge } kind = Kind::none;
    std::vector<glm::dvec3> points; // hull
    glm::dvec3 a{0}, b{0}, u{0}, w{0}; // wedge: edge ends; directions from the edge at angles 0 and pi/2
    double alpha = 0;                  // wedge angle
};

//! Once per cloud: the shape of every sheet's extent; all unclipped without a mesh.
inline std::vector<SheetShape> sheet_shapes(const SheetIds& ids, const Mesh* mesh, const MeshTopology* topo, double d,
                                            double widen)
{
    std::vector<SheetShape> shape(ids.sheet.size());
    if (!mesh || !topo) return shape;
    const std::vector<uint8_t> convex = convex_edges(*mesh, *topo, face_normals(*mesh));
    auto normal_of = [&](uint32_t face) {
        const auto& t = mesh->triangles[face];
        const glm::dvec3 n = glm::cross(mesh->positions[t[1]] - mesh->positions[t[0]], mesh->positions[t[2]] - mesh->positions[t[0]]);
        const double l = glm::length(n);
        return l > 0 ? n / l : glm::dvec3(0);
    };
    for (size_t s = 0; s < ids.sheet.size(); ++s) {
        const SheetRef sh = ids.sheet[s];
        SheetShape& out = shape[s];
        if (sh.kind == SheetKind::plane) {
            const glm::dvec3 n = normal_of(sh.entity);
            if (glm::dot(n, n) == 0) continue;
            for (uint32_t v : mesh->triangles[sh.entity]) out.points.push_back(mesh->positions[v] + d * n);
            out.kind = SheetShape::Kind::hull;
        } else if (sh.kind == SheetKind::cylinder) {
            const auto& ed = topo->edges[sh.entity];
            if (ed.face_count != 2) continue;
            const glm::dvec3 u = normal_of(ed.faces[0]), n1 = normal_of(ed.faces[1]);
            const glm::dvec3 w0 = n1 - glm::dot(n1, u) * u;
            if (glm::dot(u, u) == 0 || glm::length(w0) < 1e-12) continue;
            out.w = glm::normalize(w0);
            out.alpha = std::atan2(glm::dot(n1, out.w), glm::dot(n1, u));
            if (!(out.alpha > 0) || out.alpha >= 3.1) continue;
            out.u = u, out.a = mesh->positions[ed.v[0]], out.b = mesh->positions[ed.v[1]];
            out.kind = SheetShape::Kind::wedge;
        } else if (sh.kind == SheetKind::sphere) {
            const uint32_t v = sh.entity;
            glm::dvec3 axis(0);
            for (uint32_t k = topo->vertex_offsets[v]; k < topo->vertex_offsets[v + 1]; ++k) axis += normal_of(topo->vertex_faces[k]);
            if (glm::length(axis) < 1e-12) continue;
            axis = glm::normalize(axis);
            double angle = 0;
            for (uint32_t k = topo->vertex_offsets[v]; k < topo->vertex_offsets[v + 1]; ++k)
                angle = std::max(angle, std::acos(std::clamp(glm::dot(axis, normal_of(topo->vertex_faces[k])), -1.0, 1.0)));
            // A convex vertex's normal cone is spanned by its face normals, so the cap out to the
            // farthest of them holds it; elsewhere keep the sampled cap's widening.
            bool convex_vertex = true;
            for (uint32_t k = topo->vertex_offsets[v]; k < topo->vertex_offsets[v + 1] && convex_vertex; ++k)
                for (uint32_t e : topo->face_edges[topo->vertex_faces[k]])
                    if ((topo->edges[e].v[0] == v || topo->edges[e].v[1] == v) && !convex[e]) convex_vertex = false;
            if (!convex_vertex) angle += widen;
            if (angle > 1.2) continue; // the cone around a wide cap reaches far out: no clip
            // The cap lies in the cone from axis / cos(angle) to its rim circle; an octagon
            // around the rim circle and that apex hold it.
            const glm::dvec3 e1 = glm::normalize(std::abs(axis.x) < 0.6 ? glm::cross(axis, glm::dvec3(1, 0, 0))
                                                                         : glm::cross(axis, glm::dvec3(0, 1, 0)));
            const glm::dvec3 e2 = glm::cross(axis, e1);
            const double rim = std::sin(angle) / std::cos(3.14159265358979 / 8), z = std::cos(angle);
            out.points.push_back(mesh->positions[v] + d / z * axis);
            for (int k = 0; k < 8; ++k) {
                const double a = k * 3.14159265358979 / 4;
                out.points.push_back(mesh->positions[v] + d * (z * axis + rim * (std::cos(a) * e1 + std::sin(a) * e2)));
            }
            out.kind = SheetShape::Kind::hull;
        }
    }
    return shape;
}

//! The extent of every sheet in one view.
inline std::vector<Extent> sheet_extents(const std::vector<SheetShape>& shapes, double d, double growth, const View& view,
                                         const ViewDiscs& f)
{
    std::vector<Extent> ext(shapes.size());
    if (f.disc.empty()) return ext;
    auto px = [&](const glm::dvec3& p) {
        return std::array<double, 2>{glm::dot(p, view.e1) - f.a_mid, glm::dot(p, view.e2) - f.b_mid};
    };
    std::vector<std::array<double, 2>> pts;
    for (size_t s = 0; s < shapes.size(); ++s) {
        const SheetShape& sh = shapes[s];
        pts.clear();
        if (sh.kind == SheetShape::Kind::hull) {
            for (const glm::dvec3& p : sh.points) pts.push_back(px(p));
        } else if (sh.kind == SheetShape::Kind::wedge) {
            // q leaves the solid there, so its normal faces the camera: only the facing part of
            // the wedge, [lo, hi], can hold it (the back part would project over the
            // neighbouring face's sheet from some views).
            const double facing = std::atan2(glm::dot(sh.w, view.dir), glm::dot(sh.u, view.dir));
            double lo = 1, hi = 0;
            for (int k = -1; k <= 1; ++k) {
                const double c = facing + k * 2 * 3.14159265358979;
                const double l = std::max(0.0, c - 1.5707963267949), h = std::min(sh.alpha, c + 1.5707963267949);
                if (l <= h) lo = l, hi = h;
            }
            if (lo > hi) continue; // not facing: it has no discs in this view
            // The arc of each half lies in the triangle of its ends and their tangents' meeting point.
            auto dir = [&](double phi) { return std::cos(phi) * sh.u + std::sin(phi) * sh.w; };
            const double mid = 0.5 * (lo + hi);
            const glm::dvec3 r0 = dir(lo), r1 = dir(mid), r2 = dir(hi);
            const double lift = 1 + std::cos(0.5 * (hi - lo));
            const glm::dvec3 dirs[5] = {r0, r1, r2, (r0 + r1) / lift, (r1 + r2) / lift};
            for (const glm::dvec3& end : {sh.a, sh.b})
                for (const glm::dvec3& r : dirs) pts.push_back(px(end + d * r));
        } else {
            continue;
        }
        ext[s] = extent_of_points(pts, growth);
    }
    return ext;
}

} // namespace meshoffset::render
