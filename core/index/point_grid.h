#pragma once
// Points binned into cubic cells, for neighbourhood and nearest-point queries within a reach.
// Flat: the points' positions grouped by cell in one array, and an open-addressing table from
// cell to its run in that array, so a query reads contiguous memory (it replaced an
// unordered_map of vectors: bench/results/triangle-index.md).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "index/fibonacci_hash.h"

namespace meshoffset {

class PointGrid {
public:
    //! \param points copied (sorted by cell)   \param cell cell edge, world units, > 0
    PointGrid(const std::vector<glm::dvec3>& points, double cell) : cell_(cell)
    {
        // Counting sort by cell through the table itself: count per slot, runs by prefix sum,
        // scatter in index order (so a run lists its points by index, whatever the hashing).
        const size_t n = points.size();
        std::vector<uint64_t> keys(n);
        for (size_t i = 0; i < n; ++i) keys[i] = cell_key(cell_of(points[i]));
        size_t cap = 16, used = 0;
        slots_.assign(cap, Slot{});
        mask_ = cap - 1, shift_ = 60;
        for (size_t i = 0; i < n; ++i) {
            if (2 * (used + 1) > cap) {
                cap *= 2;
                std::vector<Slot> old(cap, Slot{});
                old.swap(slots_);
                mask_ = cap - 1, --shift_;
                for (const Slot& s : old)
                    if (s.key != kEmpty) slots_[probe(s.key)] = s;
            }
            const size_t s = probe(keys[i]);
            if (slots_[s].key == kEmpty) slots_[s].key = keys[i], ++used;
            ++slots_[s].end; // a count for now
        }
        uint32_t at = 0;
        for (Slot& s : slots_) {
            if (s.key == kEmpty) continue;
            s.begin = at, at += s.end, s.end = s.begin;
        }
        index_.resize(n), pos_.resize(n);
        for (size_t i = 0; i < n; ++i) {
            Slot& s = slots_[probe(keys[i])];
            index_[s.end] = uint32_t(i), pos_[s.end] = points[i];
            ++s.end;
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
                    const Slot* s = find(cell_key({x, y, z}));
                    if (!s) continue;
                    for (uint32_t k = s->begin; k < s->end; ++k) {
                        const glm::dvec3 v = pos_[k] - q;
                        if (glm::dot(v, v) <= r2) f(index_[k]);
                    }
                }
    }

    //! Points are kept grouped by cell, in slots 0 .. size() - 1; index(slot) is the point's own.
    size_t size() const { return pos_.size(); }
    uint32_t index(size_t slot) const { return index_[slot]; }
    const glm::dvec3& position(size_t slot) const { return pos_[slot]; }
    //! The slots [begin, end) of the points in the cell with key \p k (empty when none is).
    std::pair<uint32_t, uint32_t> cell_slots(uint64_t k) const
    {
        const Slot* s = find(k);
        return s ? std::make_pair(s->begin, s->end) : std::make_pair(0u, 0u);
    }
    //! The cell of \p p for cells of edge \p cell (the origin at 0); its key, 21 bits an axis
    //! (cells 2^21 apart share one: a query only ever reads too much, never too little).
    static glm::ivec3 cell_of(const glm::dvec3& p, double cell)
    {
        // Clamped: far out (a part a million diagonals from the origin) cells merge, which
        // only makes a query read more.
        auto axis = [cell](double v) { return int(std::clamp(std::floor(v / cell), -1e9, 1e9)); };
        return {axis(p.x), axis(p.y), axis(p.z)};
    }
    static uint64_t cell_key(const glm::ivec3& c)
    {
        return (uint64_t(uint32_t(c.x) & 0x1fffff) << 42) | (uint64_t(uint32_t(c.y) & 0x1fffff) << 21) |
               uint64_t(uint32_t(c.z) & 0x1fffff);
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
                        if (const Slot* s = find(cell_key({x, y, z})))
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

    size_t hash(uint64_t k) const { return fibonacci_slot(k, shift_); }
    //! The slot holding key k, or the empty one where it would go.
    size_t probe(uint64_t k) const
    {
        size_t s = hash(k);
        while (slots_[s].key != k && slots_[s].key != kEmpty) s = (s + 1) & mask_;
        return s;
    }
    const Slot* find(uint64_t k) const
    {
        const Slot& s = slots_[probe(k)];
        return s.key == k ? &s : nullptr;
    }
    glm::ivec3 cell_of(const glm::dvec3& p) const { return cell_of(p, cell_); }

    double cell_;
    std::vector<Slot> slots_;
    size_t mask_ = 0;
    int shift_ = 63; // 64 - log2(slots)
    std::vector<glm::dvec3> pos_;  // sorted by cell
    std::vector<uint32_t> index_;  // original index of each entry of pos_
};

} // namespace meshoffset
