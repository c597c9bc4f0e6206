#pragma once
// Points binned into cubic cells, for neighbourhood and nearest-point queries within a reach.
// Flat: the points' positions sorted by cell in one array, and an open-addressing table from
// cell to its run in that array, so a query reads contiguous memory (it replaced an
// unordered_map of vectors: bench/results/triangle-index.md).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace meshoffset {

class PointGrid {
public:
    //! \param points copied (sorted by cell)   \param cell cell edge, world units, > 0
    PointGrid(const std::vector<glm::dvec3>& points, double cell) : cell_(cell)
    {
        const size_t n = points.size();
        std::vector<std::pair<uint64_t, uint32_t>> by_cell(n);
        for (uint32_t i = 0; i < n; ++i) by_cell[i] = {key(cell_of(points[i])), i};
        std::sort(by_cell.begin(), by_cell.end());
        index_.resize(n), pos_.resize(n);
        size_t cells = 0;
        for (size_t i = 0; i < n; ++i) {
            index_[i] = by_cell[i].second, pos_[i] = points[by_cell[i].second];
            cells += i == 0 || by_cell[i].first != by_cell[i - 1].first;
        }
        size_t cap = 16;
        while (cap < 2 * cells) cap *= 2;
        mask_ = cap - 1;
        slots_.assign(cap, Slot{});
        for (size_t b = 0; b < n;) {
            size_t e = b;
            while (e < n && by_cell[e].first == by_cell[b].first) ++e;
            size_t s = hash(by_cell[b].first);
            while (slots_[s].key != kEmpty) s = (s + 1) & mask_;
            slots_[s] = {by_cell[b].first, uint32_t(b), uint32_t(e)};
            b = e;
        }
    }

    //! Calls f(i) for every point within \p radius of \p q (i: its index in the points given).
    template <class F> void within(const glm::dvec3& q, double radius, F&& f) const
    {
        const glm::ivec3 lo = cell_of(q - glm::dvec3(radius)), hi = cell_of(q + glm::dvec3(radius));
        const double r2 = radius * radius;
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x) {
                    const Slot* s = find(key({x, y, z}));
                    if (!s) continue;
                    for (uint32_t k = s->begin; k < s->end; ++k) {
                        const glm::dvec3 v = pos_[k] - q;
                        if (glm::dot(v, v) <= r2) f(index_[k]);
                    }
                }
    }

    //! Distance to the nearest point, or \p reach when none is within it. Balls of doubling
    //! radius: a point found within one is the nearest, as every nearer one lies in it too.
    double nearest_within(const glm::dvec3& q, double reach) const
    {
        for (double r = std::min(cell_, reach);; r = std::min(2 * r, reach)) {
            double best2 = r * r;
            const glm::ivec3 lo = cell_of(q - glm::dvec3(r)), hi = cell_of(q + glm::dvec3(r));
            for (int z = lo.z; z <= hi.z; ++z)
                for (int y = lo.y; y <= hi.y; ++y)
                    for (int x = lo.x; x <= hi.x; ++x)
                        if (const Slot* s = find(key({x, y, z})))
                            for (uint32_t k = s->begin; k < s->end; ++k) {
                                const glm::dvec3 v = pos_[k] - q;
                                best2 = std::min(best2, glm::dot(v, v));
                            }
            if (best2 < r * r || r >= reach) return std::sqrt(best2);
        }
    }

private:
    static constexpr uint64_t kEmpty = ~uint64_t(0); // keys use 63 bits
    struct Slot {
        uint64_t key = kEmpty;
        uint32_t begin = 0, end = 0; // run in pos_ / index_
    };

    static uint64_t key(const glm::ivec3& c)
    {
        return (uint64_t(uint32_t(c.x) & 0x1fffff) << 42) | (uint64_t(uint32_t(c.y) & 0x1fffff) << 21) |
               uint64_t(uint32_t(c.z) & 0x1fffff);
    }
    size_t hash(uint64_t k) const { return size_t((k * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }
    const Slot* find(uint64_t k) const
    {
        for (size_t s = hash(k);; s = (s + 1) & mask_) {
            if (slots_[s].key == k) return &slots_[s];
            if (slots_[s].key == kEmpty) return nullptr;
        }
    }
    glm::ivec3 cell_of(const glm::dvec3& p) const
    {
        return {int(std::floor(p.x / cell_)), int(std::floor(p.y / cell_)), int(std::floor(p.z / cell_))};
    }

    double cell_;
    std::vector<Slot> slots_;
    size_t mask_ = 0;
    std::vector<glm::dvec3> pos_;  // sorted by cell
    std::vector<uint32_t> index_;  // original index of each entry of pos_
};

} // namespace meshoffset
