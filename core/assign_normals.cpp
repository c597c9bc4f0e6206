// DESIGN.md "Beyond the paper": exact crease normals from closest features.
#include "assign_normals.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "parallel.h"

namespace meshoffset {
namespace {

// Directions closer than this (1 - cos) come from the same sheet: a face split into coplanar
// triangles, or an edge/vertex reached through several of its faces.
constexpr double kSameSheet = 1e-9;

} // namespace

std::vector<glm::dvec3> meeting_normals(const TriangleGrid& grid, const glm::dvec3& x, double radius)
{
    std::vector<glm::dvec3> dirs;
    grid.for_each_within(x, radius, [&](uint32_t, const ClosestPoint& cp) {
        const glm::dvec3 u = glm::normalize(x - cp.point);
        for (const auto& v : dirs)
            if (glm::dot(u, v) > 1 - kSameSheet) return;
        dirs.push_back(u);
    });
    return dirs;
}

NormalResult assign_normals(const TriangleGrid& grid, const OffsetCloud& cloud, const ValidMask& valid,
                            const TrimPoints& creases, const NormalOptions& o)
{
    NormalResult res;
    for (size_t i = 0; i < cloud.size(); ++i)
        if (valid[i]) res.cloud.push(cloud.position[i], cloud.normal[i], 0);
    res.sheet_points = res.cloud.size();

    std::vector<glm::dvec3> normal(creases.size());
    std::vector<uint8_t> ok(creases.size(), 0); // 0 dropped, 1 crease, 2 corner, 3 smooth junction
    parallel_for(creases.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const auto dirs = meeting_normals(grid, creases.position[i], o.distance + o.gather);
            glm::dvec3 m(0);
            for (const auto& u : dirs) m += u;
            if (dirs.empty() || glm::length(m) < kMinMeanNormal * double(dirs.size())) continue;
            normal[i] = glm::normalize(m);
            double widest = 1;
            for (size_t a = 0; a < dirs.size(); ++a)
                for (size_t b2 = a + 1; b2 < dirs.size(); ++b2) widest = std::min(widest, glm::dot(dirs[a], dirs[b2]));
            ok[i] = widest >= std::cos(kMinCreaseAngle) ? 3 : dirs.size() >= 3 ? 2 : 1;
        }
    });
    for (size_t i = 0; i < creases.size(); ++i) {
        if (!ok[i]) {
            ++res.dropped_opposed;
            continue;
        }
        res.cloud.push(creases.position[i], normal[i], ok[i] == 3 ? 0 : ok[i]);
        res.crease_points += ok[i] != 3;
    }
    return res;
}

} // namespace meshoffset
