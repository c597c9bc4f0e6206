// Paper §3.3, Algorithm 2, with an early exit as soon as one triangle is too close.
#include "cloud/trim_exact.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "error.h"
#include "parallel.h"

namespace meshoffset {
namespace {

constexpr double kTieOfDistance = 1e-9;

//! The radius for behind_within() at offset distance d: every sheet point lies at d from its
//! base up to rounding, far below the margin, and the triangles at d count. A point inside the
//! solid has its nearest triangle's back to it, and that may be its own base's neighbour at
//! exactly d: a vertex's sphere reaches past the normal cone, and at the bottom of a slot its
//! points lie inside the solid at d from the vertex and nearer to nothing (cat_01.stl).
//! Sharp convex edges and vertices have some points behind a neighbour's plane at d too;
//! those only cost a winding number each.
double behind_radius(double d) { return d * (1 + kTieOfDistance); }

} // namespace

std::vector<uint8_t> behind_a_closer_wall(const TriangleTree& grid, const std::vector<glm::dvec3>& points, double distance)
{
    std::vector<uint8_t> behind(points.size(), 0);
    const double radius = behind_radius(distance);
    parallel_for(points.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) behind[i] = grid.behind_within(points[i], radius);
    });
    return behind;
}

bool on_offset(const TriangleTree& grid, const glm::dvec3& x, const TrimOptions& o, uint32_t* witness, bool* behind,
               std::vector<std::pair<uint32_t, ClosestPoint>>* within)
{
    return grid.clear_and_unopposed(x, o.distance - o.slack, o.distance + o.gather, std::cos(kMinCreaseAngle), witness, behind,
                                    within);
}

TrimResult trim_exact(const TriangleTree& grid, const OffsetCloud& cloud, const ValidMask& surely_valid,
                      const TrimOptions& o, size_t begin, size_t end)
{
    MO_ASSERT(surely_valid.empty() || surely_valid.size() == cloud.size());
    begin = std::min(begin, cloud.size()), end = std::max(begin, std::min(end, cloud.size()));
    const size_t n = end - begin;
    TrimResult r;
    r.valid.assign(n, 0);
    r.state.assign(n, TrimState::deep);
    r.closer.assign(n, 0);
    r.by.assign(n, TriangleTree::kNoTriangle);
    const double limit = o.distance - o.slack;
    const double deep = std::max(0.0, limit - o.search);
    const double cos_opposed = std::cos(kMinCreaseAngle);
    const double closer = behind_radius(o.distance);
    // Blocks of kGroup consecutive points (mostly one face's samples, near one another) go down
    // the tree together; fixed blocks, so that the answers do not depend on the threads.
    constexpr size_t kBlock = TriangleTree::kGroup;
    parallel_for((n + kBlock - 1) / kBlock, [&](size_t b, size_t e) {
        for (size_t blk = b; blk < e; ++blk) {
            uint32_t at[kBlock];
            glm::dvec3 p[kBlock];
            int k = 0;
            for (size_t i = blk * kBlock; i < std::min(n, (blk + 1) * kBlock); ++i) {
                if (!surely_valid.empty() && surely_valid[begin + i]) {
                    r.valid[i] = 1;
                    r.state[i] = TrimState::valid;
                    continue;
                }
                at[k] = uint32_t(i), p[k++] = cloud.position[begin + i];
            }
            int cls[kBlock];
            uint8_t behind[kBlock];
            uint32_t by[kBlock];
            grid.trim_class_group(p, k, deep, limit, o.distance + o.gather, cos_opposed, closer, cls, behind, by);
            for (int j = 0; j < k; ++j) {
                const uint32_t i = at[j];
                r.state[i] = cls[j] == 0 ? TrimState::deep : cls[j] == 1 ? TrimState::near : TrimState::valid;
                r.valid[i] = cls[j] == 2;
                r.closer[i] = cls[j] == 2 && behind[j];
                r.by[i] = cls[j] == 1 ? by[j] : TriangleTree::kNoTriangle;
            }
        }
    }, 4);
    for (size_t i = 0; i < n; ++i) {
        r.valid_count += r.valid[i];
        r.near_count += r.state[i] == TrimState::near;
        r.skipped += !surely_valid.empty() && surely_valid[begin + i];
    }
    return r;
}

std::vector<uint8_t> invalid_by_own_faces(const Mesh& mesh, const MeshTopology& topo, const std::vector<uint8_t>& full_vertex,
                                          const OffsetCloud& cloud, const TrimOptions& o)
{
    const double limit = o.distance - o.slack, l2 = limit * limit;
    std::vector<uint8_t> out(cloud.size(), 0);
    parallel_for(cloud.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const SheetRef sh = cloud.sheet[i];
            if (sh.kind == SheetKind::plane) continue;
            if (sh.kind == SheetKind::sphere ? !full_vertex[sh.entity] : topo.edges[sh.entity].face_count == 2) continue;
            // The faces around the vertex, or around the edge's first end that hold its second.
            const uint32_t v = sh.kind == SheetKind::sphere ? sh.entity : topo.edges[sh.entity].v[0];
            const uint32_t w = sh.kind == SheetKind::sphere ? kNone : topo.edges[sh.entity].v[1];
            for (uint32_t k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k) {
                const auto& t = mesh.triangles[topo.vertex_faces[k]];
                if (w != kNone && t[0] != w && t[1] != w && t[2] != w) continue;
                if (closest_point_on_triangle(cloud.position[i], mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]])
                        .distance2 < l2) {
                    out[i] = 1;
                    break;
                }
            }
        }
    });
    return out;
}

OffsetPoints onto_offset(const TriangleTree& grid, const std::vector<glm::dvec3>& points, const TrimOptions& o)
{
    const double d = o.distance;
    std::vector<glm::dvec3> at(points.size()), normal(points.size());
    std::vector<uint8_t> ok(points.size(), 0), behind(points.size(), 0);
    parallel_for(points.size(), [&](size_t b, size_t e) {
        for (size_t k = b; k < e; ++k) {
            const ClosestPoint c = grid.closest_within(points[k], 2 * d);
            if (!std::isfinite(c.distance2) || c.distance2 <= 0) continue;
            normal[k] = glm::normalize(points[k] - c.point);
            at[k] = c.point + d * normal[k];
            bool is_behind = false;
            ok[k] = on_offset(grid, at[k], o, nullptr, &is_behind);
            behind[k] = is_behind;
        }
    });
    OffsetPoints out;
    for (size_t k = 0; k < points.size(); ++k)
        if (ok[k]) out.position.push_back(at[k]), out.normal.push_back(normal[k]), out.behind.push_back(behind[k]);
    return out;
}

} // namespace meshoffset
