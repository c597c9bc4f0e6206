// Paper §3.4, Algorithm 3. Deviations: segments are limited to the sheet's own domain (a plane
// point stays over its face, a cylinder point over its edge), so a search never "finds" a
// boundary beyond where the sheet ends; and since the cylinders and spheres cover exactly their
// normal cones (offset_sheets.cpp), a face point at a convex edge or vertex also searches into
// that cylinder or sphere, and a cylinder point at a vertex into its sphere, for creases that
// lie on the junction.
#include "cloud/trim_points.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <glm/geometric.hpp>

#include "cloud/assign_normals.h"
#include "cloud/offset_sheets.h"
#include "parallel.h"

namespace meshoffset {
namespace {

void frame(const glm::dvec3& n, glm::dvec3& e1, glm::dvec3& e2)
{
    const glm::dvec3 h = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    e1 = glm::normalize(glm::cross(n, h));
    e2 = glm::cross(n, e1);
}

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double angle)
{
    // Rodrigues' formula; axis is unit.
    const double c = std::cos(angle), s = std::sin(angle);
    return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1 - c);
}

bool inside_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                     const glm::dvec3& n)
{
    // Relative slack: a point on an edge of the face counts as inside.
    const double eps = -1e-12 * glm::dot(glm::cross(b - a, c - a), n);
    return glm::dot(glm::cross(b - a, p - a), n) >= eps && glm::dot(glm::cross(c - b, p - b), n) >= eps &&
           glm::dot(glm::cross(a - c, p - c), n) >= eps;
}

} // namespace

TrimPointResult find_trim_points(const Mesh& mesh, const MeshTopology& topo, const TriangleTree& grid,
                                 const OffsetCloud& cloud, const TrimResult& trim, const TrimPointOptions& o)
{
    const double d = o.distance;
    const TrimOptions rule{.distance = d, .slack = o.slack, .search = o.search, .gather = o.gather};
    auto valid_at = [&](const glm::dvec3& x) { return on_offset(grid, x, rule); };
    const std::vector<glm::dvec3> normals = face_normals(mesh);
    const std::vector<Arc> arcs = edge_arcs(mesh, topo, normals);
    const std::vector<Cap> caps = vertex_caps(mesh, topo, normals, arcs);

    // Found points chunk by chunk, put in seed order afterwards: the same at any thread count.
    struct Chunk {
        size_t begin = 0, searched = 0, bisections = 0;
        TrimPoints points;
    };
    std::vector<Chunk> chunks;
    std::mutex chunks_mutex;
    parallel_for(cloud.size(), [&](size_t b, size_t e) {
        Chunk out;
        out.begin = b;
        for (size_t i = b; i < e; ++i) {
            if (trim.state[i] != TrimState::near) continue;
            const SheetRef sh = cloud.sheet[i];
            const glm::dvec3 base = cloud.base[i], n = cloud.normal[i];
            // A segment is a map s in [0, 1] -> point on the sheet; s = 0 is the invalid point.
            auto bisect_to = [&](auto&& at, double length, const SheetRef& on) {
                double lo = 0, hi = 1; // lo invalid, hi valid
                while ((hi - lo) * length > o.precision) {
                    const double mid = 0.5 * (lo + hi);
                    (valid_at(at(mid)) ? hi : lo) = mid;
                }
                out.points.position.push_back(at(hi));
                out.points.sheet.push_back(on);
                ++out.bisections;
            };
            auto bisect = [&](auto&& at, double length) {
                if (valid_at(at(1.0))) bisect_to(at, length, sh);
            };
            // A point at a vertex is also on the rim of the vertex's sphere, and a face point at
            // a convex edge is the end of that edge's cylinder: where the point is invalid and
            // the sphere or cylinder next to it is not, the crease is the junction (the cusps
            // where the rim cylinders and corner spheres over a slot exactly 2d wide meet),
            // which only a search from the point into that patch finds.
            auto into_cap = [&](uint32_t v) {
                const Cap& cap = caps[v];
                if (!(cap.angle > 0) || cap.full || base != mesh.positions[v]) return;
                const glm::dvec3 k = glm::cross(n, cap.axis);
                const double theta = std::atan2(glm::length(k), glm::dot(n, cap.axis));
                if (theta < 1e-9) return;
                const double span = std::min(o.search / d, theta);
                bisect([&](double s) { return base + d * rotate(n, glm::normalize(k), s * span); }, d * span);
            };
            auto into_arc = [&](uint32_t edge) {
                if (edge == kNone || !(arcs[edge].alpha > 0) || topo.edges[edge].face_count != 2) return;
                const glm::dvec3 P = mesh.positions[topo.edges[edge].v[0]], Q = mesh.positions[topo.edges[edge].v[1]];
                if (glm::length(glm::cross(Q - P, base - P)) > 1e-9 * glm::dot(Q - P, Q - P)) return;
                const Arc& arc = arcs[edge];
                const bool first = topo.edges[edge].faces[0] == sh.entity;
                const double span = std::min(o.search / d, arc.alpha);
                bisect([&](double s) {
                    const double phi = first ? s * span : arc.alpha - s * span;
                    return base + d * (std::cos(phi) * arc.u + std::sin(phi) * arc.w);
                }, d * span);
            };
            if (sh.kind == SheetKind::plane) {
                const auto& t = mesh.triangles[sh.entity];
                const glm::dvec3 A = mesh.positions[t[0]], B = mesh.positions[t[1]], C = mesh.positions[t[2]];
                glm::dvec3 e1, e2;
                frame(n, e1, e2);
                for (const glm::dvec3 dir : {e1, -e1, e2, -e2}) {
                    // Clip the segment to the face so it stays on this sheet.
                    double len = o.search;
                    if (!inside_triangle(base + len * dir, A, B, C, n)) {
                        double lo = 0, hi = len;
                        for (int k = 0; k < 40; ++k) {
                            const double mid = 0.5 * (lo + hi);
                            (inside_triangle(base + mid * dir, A, B, C, n) ? lo : hi) = mid;
                        }
                        len = lo;
                    }
                    if (len <= o.precision) continue;
                    bisect([&](double s) { return base + (s * len) * dir + d * n; }, len);
                }
                for (const uint32_t edge : topo.face_edges[sh.entity]) into_arc(edge);
                for (const uint32_t v : t) into_cap(v);
            } else if (sh.kind == SheetKind::cylinder) {
                const auto& ed = topo.edges[sh.entity];
                const glm::dvec3 A = mesh.positions[ed.v[0]], B = mesh.positions[ed.v[1]];
                const double L = glm::length(B - A);
                const glm::dvec3 axis = (B - A) / L;
                const double at0 = glm::dot(base - A, axis);
                for (const double sgn : {1.0, -1.0}) {
                    const double len = std::min(o.search, sgn > 0 ? L - at0 : at0);
                    if (len > o.precision)
                        bisect([&](double s) { return base + (sgn * s * len) * axis + d * n; }, len);
                    const double ang = sgn * o.search / d;
                    bisect([&](double s) { return base + d * rotate(n, axis, s * ang); }, o.search);
                }
                into_cap(ed.v[0]), into_cap(ed.v[1]);
            } else {
                glm::dvec3 e1, e2;
                frame(n, e1, e2);
                const double ang = o.search / d;
                for (const glm::dvec3 axis : {e1, e2})
                    for (const double sgn : {1.0, -1.0})
                        bisect([&](double s) { return base + d * rotate(n, axis, sgn * s * ang); }, o.search);
            }
            ++out.searched;
        }
        const std::lock_guard<std::mutex> lock(chunks_mutex);
        chunks.push_back(std::move(out));
    });
    std::sort(chunks.begin(), chunks.end(), [](const Chunk& x, const Chunk& y) { return x.begin < y.begin; });
    TrimPointResult res;
    for (const Chunk& ch : chunks) {
        res.searched += ch.searched, res.bisections += ch.bisections;
        res.points.position.insert(res.points.position.end(), ch.points.position.begin(), ch.points.position.end());
        res.points.sheet.insert(res.points.sheet.end(), ch.points.sheet.begin(), ch.points.sheet.end());
    }
    return res;
}

namespace {

//! The sheets meeting at \p x: those within d + gather, and where only one is, a sheet facing it
//! within d + 2 gather. That is a fold, where the opposed rule ended both sheets (cylinders
//! tangent over a slot of exactly 2d): the bisection stops where the facing sheet is at
//! d + gather, so it falls just outside the first radius. Facing means what it means in that
//! rule: within kMinCreaseAngle of opposite.
std::vector<glm::dvec3> meeting_at(const TriangleTree& grid, const glm::dvec3& x, double d, double gather)
{
    auto dirs = meeting_normals(grid, x, d + gather);
    if (dirs.size() != 1) return dirs;
    for (const auto& u : meeting_normals(grid, x, d + 2 * gather))
        if (glm::dot(u, dirs[0]) < -std::cos(kMinCreaseAngle)) { // facing, as the opposed rule has it
            dirs.push_back(u);
            break;
        }
    return dirs;
}

void record_meet(const std::vector<glm::dvec3>& dirs, glm::dvec3& sum, uint8_t& count)
{
    sum = glm::dvec3(0);
    for (const auto& u : dirs) sum += u;
    count = uint8_t(std::min<size_t>(dirs.size(), 255));
}

} // namespace

TrimPoints find_corner_points(const TriangleTree& grid, TrimPoints& creases, const TrimPointOptions& o)
{
    creases.meet_sum.assign(creases.size(), glm::dvec3(0));
    creases.meet_count.assign(creases.size(), 0);
    const double gather = o.gather;
    const TrimOptions rule{.distance = o.distance, .slack = o.slack, .search = o.search, .gather = o.gather};
    auto valid_at = [&](const glm::dvec3& x) { return on_offset(grid, x, rule); };
    struct Found {
        glm::dvec3 p[4], sum[4];
        uint8_t count[4];
        int n = 0;
    };
    std::vector<Found> found(creases.size());
    const double fill = 0.5 * o.search;
    parallel_for(creases.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const glm::dvec3 x = creases.position[i];
            const auto dirs = meeting_at(grid, x, o.distance, gather);
            record_meet(dirs, creases.meet_sum[i], creases.meet_count[i]);
            if (dirs.size() != 2) continue;
            const glm::dvec3 c = glm::cross(dirs[0], dirs[1]);
            if (glm::length(c) < std::sin(kMinCreaseAngle)) continue;
            const glm::dvec3 t = glm::normalize(c);
            for (const double sgn : {1.0, -1.0}) {
                // Fill: the point half a spacing along the crease, if it is still on it (two
                // sheets meet there; a curved crease leaves its tangent and fails this).
                const glm::dvec3 half = x + sgn * fill * t;
                if (valid_at(half)) {
                    const auto at_half = meeting_at(grid, half, o.distance, gather);
                    if (at_half.size() == 2) {
                        Found& f = found[i];
                        record_meet(at_half, f.sum[f.n], f.count[f.n]);
                        f.p[f.n++] = half;
                    }
                }
                const glm::dvec3 far = x + sgn * o.search * t;
                if (valid_at(far)) continue;
                double lo = 0, hi = o.search; // lo valid, hi invalid
                while (hi - lo > o.precision) {
                    const double mid = 0.5 * (lo + hi);
                    (valid_at(x + sgn * mid * t) ? lo : hi) = mid;
                }
                // Only a corner if three sheets meet there; else the line just left the crease
                // (a curved crease, or the end of a sheet).
                const glm::dvec3 q = x + sgn * lo * t;
                const auto at_q = meeting_at(grid, q, o.distance, gather);
                if (at_q.size() >= 3) {
                    Found& f = found[i];
                    record_meet(at_q, f.sum[f.n], f.count[f.n]);
                    f.p[f.n++] = q;
                }
            }
        }
    });
    TrimPoints out;
    for (size_t i = 0; i < creases.size(); ++i)
        for (int k = 0; k < found[i].n; ++k) {
            out.position.push_back(found[i].p[k]);
            out.sheet.push_back(creases.sheet[i]);
            out.meet_sum.push_back(found[i].sum[k]);
            out.meet_count.push_back(found[i].count[k]);
        }
    return out;
}

} // namespace meshoffset
