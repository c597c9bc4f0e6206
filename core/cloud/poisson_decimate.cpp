// Paper §3.2, Algorithm 1, parallel as in the paper's "constrained sampling" reference [8]:
// points are bucketed into cells of edge r; cells of one parity phase (x, y, z mod 2) are never
// neighbours, so they are thinned in parallel, each reading only the kept points of its 26
// neighbours, which no other task of that phase writes. Phases, and priority classes
// (corners, creases, sheet points), run one after another; inside a cell points go in a seeded
// random order. The result depends on the seed only, never on the thread count.
#include "cloud/poisson_decimate.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

#include "error.h"
#include "index/fibonacci_hash.h"
#include "index/point_grid.h"
#include "parallel.h"
#include "random.h"
#include "types/mesh.h"

namespace meshoffset {
namespace {

//! Cell key -> cell number, by open addressing.
class CellTable {
public:
    //! Room for \p n cells without growing (each growth moves every key again).
    void reserve(size_t n)
    {
        while (2 * (n + 1) > keys_.size()) grow();
    }
    //! The number of the cell with key \p key; \p fresh where it had none yet.
    uint32_t find_or_add(uint64_t key, uint32_t fresh)
    {
        if (2 * (used_ + 1) > keys_.size()) grow();
        const size_t s = slot(key);
        if (keys_[s] == key) return ids_[s];
        keys_[s] = key, ids_[s] = fresh, ++used_;
        return fresh;
    }
    //! kNone where no cell has the key.
    uint32_t find(uint64_t key) const
    {
        const size_t s = slot(key);
        return keys_[s] == key ? ids_[s] : kNone;
    }

private:
    static constexpr uint64_t kEmpty = ~uint64_t(0); // cell keys use 63 bits
    size_t slot(uint64_t key) const
    {
        const size_t mask = keys_.size() - 1;
        size_t s = fibonacci_slot(key, shift_);
        while (keys_[s] != key && keys_[s] != kEmpty) s = (s + 1) & mask;
        return s;
    }
    void grow()
    {
        std::vector<uint64_t> old_keys(keys_.empty() ? 1024 : 2 * keys_.size(), kEmpty);
        std::vector<uint32_t> old_ids(old_keys.size(), kNone);
        old_keys.swap(keys_), old_ids.swap(ids_);
        shift_ = 64 - std::countr_zero(keys_.size());
        for (size_t k = 0; k < old_keys.size(); ++k)
            if (old_keys[k] != kEmpty) {
                const size_t s = slot(old_keys[k]);
                keys_[s] = old_keys[k], ids_[s] = old_ids[k];
            }
    }
    std::vector<uint64_t> keys_;
    std::vector<uint32_t> ids_;
    size_t used_ = 0;
    int shift_ = 64;
};

} // namespace

PoissonResult poisson_decimate(const OrientedCloud& in, const PoissonOptions& o)
{
    if (!(o.spacing > 0)) throw InputError(ExitCode::bad_distance, "Poisson spacing must be > 0");
    const double r = o.spacing, rc = o.crease_spacing > 0 ? o.crease_spacing : o.spacing / 3;
    const size_t n = in.size();
    auto priority = [&](size_t i) { return 2 - std::min<int>(in.is_crease[i], 2); }; // 0 corner .. 2 sheet

    // Cells numbered in order of their first point, through a table from cell key to number
    // (sorting (key, point) pairs, then the runs by first point, was a third of the stage on
    // two threads: the sample part at 2 %, 287 k points); each lists its points by index for now.
    std::vector<uint64_t> point_key(n);
    parallel_for(n, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) point_key[i] = PointGrid::cell_key(PointGrid::cell_of(in.position[i], r));
    });
    CellTable table;
    // Dense points lie some r / 2 apart on their sheets: a few to a cell of r.
    table.reserve(n / 4);
    std::vector<uint32_t> cell_of_point(n);
    std::vector<glm::ivec3> keys;
    for (size_t i = 0; i < n; ++i) {
        cell_of_point[i] = table.find_or_add(point_key[i], uint32_t(keys.size()));
        if (cell_of_point[i] == keys.size()) keys.push_back(PointGrid::cell_of(in.position[i], r));
    }
    point_key = {};
    const size_t nc = keys.size();
    std::vector<uint32_t> offsets(nc + 1, 0), order(n);
    for (size_t i = 0; i < n; ++i) ++offsets[cell_of_point[i] + 1];
    for (size_t c = 0; c < nc; ++c) offsets[c + 1] += offsets[c];
    {
        std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
        for (size_t i = 0; i < n; ++i) order[fill[cell_of_point[i]]++] = uint32_t(i);
    }
    cell_of_point = {};
    std::vector<uint64_t> rank(n);
    parallel_for(n, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) rank[i] = (uint64_t(priority(i)) << 62) | (hash64(o.seed, i) >> 2);
    });
    parallel_for(nc, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c)
            std::sort(order.begin() + offsets[c], order.begin() + offsets[c + 1],
                      [&](uint32_t x, uint32_t y) { return rank[x] < rank[y]; });
    });
    // Neighbour cell ids (27, kNone where empty), so the parallel phase reads only; slot
    // 9 (dz + 1) + 3 (dy + 1) + dx + 1. Keys wrap at 2^21 cells an axis, as the points' do.
    // A cell looks up the 13 neighbours before it in slot order and tells each that it is its
    // neighbour in the mirrored slot 26 - k: half the lookups (the table is larger than the
    // caches), and each slot has one writer.
    std::vector<std::array<uint32_t, 27>> nb(nc);
    parallel_for(nc, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) nb[c].fill(kNone);
    });
    parallel_for(nc, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) {
            for (int k = 0; k < 13; ++k) {
                const uint32_t m = table.find(PointGrid::cell_key(keys[c] + glm::ivec3(k % 3 - 1, (k / 3) % 3 - 1, k / 9 - 1)));
                nb[c][k] = m;
                if (m != kNone) nb[m][26 - k] = uint32_t(c);
            }
            nb[c][13] = uint32_t(c);
        }
    });
    std::vector<std::vector<uint32_t>> phase_cells(8);
    for (uint32_t c = 0; c < nc; ++c)
        phase_cells[(keys[c].x & 1) | ((keys[c].y & 1) << 1) | ((keys[c].z & 1) << 2)].push_back(c);

    std::vector<uint8_t> kept(n, 0);
    std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1); // next unprocessed point per cell
    // Each cell's kept points so far, in its own stretch of `order`'s length: a point is tested
    // against kept points only (a few a cell), not against every point of its 27 cells.
    std::vector<uint32_t> kept_at(n), kept_end(offsets.begin(), offsets.end() - 1);
    for (int cls = 0; cls < 3; ++cls)
        for (const auto& cells : phase_cells)
            parallel_for(cells.size(), [&](size_t b, size_t e) {
                for (size_t q = b; q < e; ++q) {
                    const uint32_t c = cells[q];
                    for (; cursor[c] < offsets[c + 1] && priority(order[cursor[c]]) == cls; ++cursor[c]) {
                        const uint32_t i = order[cursor[c]];
                        const glm::dvec3 p = in.position[i];
                        bool blocked = false;
                        for (uint32_t m : nb[c]) {
                            if (m == kNone) continue;
                            for (uint32_t k = offsets[m]; k < kept_end[m] && !blocked; ++k) {
                                const uint32_t j = kept_at[k];
                                // The finer of the two spacings rules, so a refined region
                                // is not thinned by coarse neighbours.
                                double lim = std::min(in.spacing[i], in.spacing[j]);
                                if (in.is_crease[i] && in.is_crease[j]) lim *= rc / r;
                                const glm::dvec3 v = in.position[j] - p;
                                blocked = glm::dot(v, v) < lim * lim &&
                                          glm::dot(in.normal[i], in.normal[j]) > o.min_normal_dot;
                            }
                            if (blocked) break;
                        }
                        kept[i] = !blocked;
                        if (!blocked) kept_at[kept_end[c]++] = i;
                    }
                }
            }, 16);

    PoissonResult res;
    for (uint32_t c = 0; c < nc; ++c)
        for (uint32_t k = offsets[c]; k < offsets[c + 1]; ++k) {
            const uint32_t i = order[k];
            if (kept[i]) {
                res.cloud.push(in.position[i], in.normal[i], in.is_crease[i], in.spacing[i]);
                res.source.push_back(i);
            }
            else ++res.removed;
        }
    return res;
}

} // namespace meshoffset
