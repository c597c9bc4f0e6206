// DESIGN.md "Beyond the paper": exact crease normals from closest features.
#include "cloud/assign_normals.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "cloud/local_spacing.h"
#include "parallel.h"

namespace meshoffset {
namespace {

//! The direction to \p x from triangle \p tri's closest point, unless one listed is of the same
//! sheet (one_sheet()).
void add_direction(std::vector<glm::dvec3>& dirs, std::vector<uint32_t>* triangles, const glm::dvec3& x, uint32_t tri,
                   const ClosestPoint& cp)
{
    const glm::dvec3 u = glm::normalize(x - cp.point);
    for (const auto& v : dirs)
        if (one_sheet(u, v)) return;
    dirs.push_back(u);
    if (triangles) triangles->push_back(tri);
}

} // namespace

std::vector<glm::dvec3> meeting_normals(const TriangleTree& grid, const glm::dvec3& x, double radius,
                                        std::vector<uint32_t>* triangles, bool* behind)
{
    std::vector<glm::dvec3> dirs;
    if (triangles) triangles->clear();
    if (behind) *behind = false;
    const double r2 = radius * radius;
    grid.for_each_within(x, radius, [&](uint32_t tri, const ClosestPoint& cp) {
        if (behind && !*behind && cp.distance2 < r2) *behind = grid.behind_plane(tri, x, cp);
        add_direction(dirs, triangles, x, tri, cp);
    });
    return dirs;
}

std::vector<glm::dvec3> meeting_normals(const glm::dvec3& x, const std::vector<std::pair<uint32_t, ClosestPoint>>& within,
                                        std::vector<uint32_t>* triangles)
{
    std::vector<glm::dvec3> dirs;
    if (triangles) triangles->clear();
    for (const auto& [tri, cp] : within) add_direction(dirs, triangles, x, tri, cp);
    return dirs;
}

glm::dvec3 meeting_normal(const std::vector<glm::dvec3>& dirs)
{
    glm::dvec3 sum(0);
    for (const auto& u : dirs) sum += u;
    const double length = glm::length(sum);
    const size_t n = dirs.size();
    if (n < 3 || length < kMinMeanNormal * double(n)) return sum;
    // The narrowest cone is fixed by two of the directions (its axis their mean) or by three
    // (the axis equidistant from them); of the candidates that hold every direction, the one
    // with the largest least cosine.
    glm::dvec3 best = sum / length;
    double best_cos = 1;
    for (const auto& u : dirs) best_cos = std::min(best_cos, glm::dot(u, best));
    auto consider = [&](glm::dvec3 axis) {
        const double len = glm::length(axis);
        if (!(len > 1e-12)) return;
        axis /= len;
        double least = 1;
        for (const auto& u : dirs) least = std::min(least, glm::dot(u, axis));
        if (least > best_cos) best = axis, best_cos = least;
    };
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j) {
            consider(dirs[i] + dirs[j]);
            for (size_t k = j + 1; k < n; ++k) {
                glm::dvec3 c = glm::cross(dirs[j] - dirs[i], dirs[k] - dirs[i]);
                if (glm::dot(c, dirs[i]) < 0) c = -c;
                consider(c);
            }
        }
    return best * length;
}

NormalResult assign_normals(const TriangleTree& grid, const OffsetCloud& cloud, const ValidMask& valid,
                            const TrimPoints& creases, const NormalOptions& o)
{
    NormalResult res;
    auto spacing_of = [&](const SheetRef& s) {
        return sheet_spacing(s, o.face_spacing, o.edge_spacing, o.vertex_spacing, o.spacing);
    };
    // Allocated once (doubling, the arrays were copied some twenty times, and on a heap that
    // keeps freed memory each copy is a block first touched), grown and filled in parallel.
    OrientedCloud& out = res.cloud;
    size_t kept = 0;
    parallel_compact(
        cloud.size(), [&](size_t i) { return valid[i] != 0; },
        [&](size_t n) {
            kept = n;
            out.reserve(n + creases.size());
            parallel_jobs({[&] { out.position.resize(n); }, [&] { out.normal.resize(n); }, [&] { out.is_crease.resize(n, 0); },
                           [&] { out.spacing.resize(n); }});
        },
        [&](size_t i, size_t to) {
            out.position[to] = cloud.position[i], out.normal[to] = cloud.normal[i];
            out.spacing[to] = spacing_of(cloud.sheet[i]);
        });
    res.sheet_points = kept;

    std::vector<glm::dvec3> normal(creases.size());
    std::vector<uint8_t> ok(creases.size(), 0); // 0 dropped, 1 crease, 2 corner, 3 smooth junction
    const bool known = creases.meet_count.size() == creases.size() && creases.meet_sum.size() == creases.size();
    parallel_for(creases.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            glm::dvec3 m(0);
            size_t count = 0;
            if (known) {
                m = creases.meet_sum[i], count = creases.meet_count[i];
            } else {
                const auto dirs = meeting_normals(grid, creases.position[i], o.distance + o.gather);
                m = meeting_normal(dirs);
                count = dirs.size();
            }
            if (count == 0 || glm::length(m) < kMinMeanNormal * double(count)) continue;
            normal[i] = glm::normalize(m);
            ok[i] = count == 1 ? 3 : count >= 3 ? 2 : 1;
        }
    });
    for (size_t i = 0; i < creases.size(); ++i) {
        if (!ok[i]) {
            ++res.dropped_opposed;
            continue;
        }
        res.cloud.push(creases.position[i], normal[i], ok[i] == 3 ? 0 : ok[i], spacing_of(creases.sheet[i]));
        res.crease_points += ok[i] != 3;
    }
    return res;
}

} // namespace meshoffset
