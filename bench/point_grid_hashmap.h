#pragma once
// The point grid the pipeline used before issue 16 (an unordered_map of vectors), kept for the
// micro-benchmark bench/triangle_index.cpp only.

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace meshoffset {

class HashMapPointGrid {
public:
    //! \param points kept by reference; must outlive the grid   \param cell cell edge, world units
    HashMapPointGrid(const std::vector<glm::dvec3>& points, double cell) : pts_(&points), cell_(cell)
    {
        for (uint32_t i = 0; i < points.size(); ++i) cells_[key(cell_of(points[i]))].push_back(i);
    }

    //! Calls f(i) for every point within \p radius of \p q.
    template <class F> void within(const glm::dvec3& q, double radius, F&& f) const
    {
        const glm::ivec3 lo = cell_of(q - glm::dvec3(radius)), hi = cell_of(q + glm::dvec3(radius));
        const double r2 = radius * radius;
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x) {
                    const auto it = cells_.find(key({x, y, z}));
                    if (it == cells_.end()) continue;
                    for (uint32_t i : it->second) {
                        const glm::dvec3 v = (*pts_)[i] - q;
                        if (glm::dot(v, v) <= r2) f(i);
                    }
                }
    }

private:
    static uint64_t key(const glm::ivec3& c)
    {
        return (uint64_t(uint32_t(c.x) & 0x1fffff) << 42) | (uint64_t(uint32_t(c.y) & 0x1fffff) << 21) |
               uint64_t(uint32_t(c.z) & 0x1fffff);
    }
    glm::ivec3 cell_of(const glm::dvec3& p) const
    {
        return {int(std::floor(p.x / cell_)), int(std::floor(p.y / cell_)), int(std::floor(p.z / cell_))};
    }

    const std::vector<glm::dvec3>* pts_;
    double cell_;
    std::unordered_map<uint64_t, std::vector<uint32_t>> cells_;
};

} // namespace meshoffset
