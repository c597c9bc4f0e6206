// Paper §3.2, Algorithm 1, parallel as in the paper's "constrained sampling" reference [8]:
// points are bucketed into cells of edge r; cells of one parity phase (x, y, z mod 2) are never
// neighbours, so they are thinned in parallel, each reading only the kept points of its 26
// neighbours, which no other task of that phase writes. Phases, and priority classes
// (corners, creases, sheet points), run one after another; inside a cell points go in a seeded
// random order. The result depends on the seed only, never on the thread count.
#include "cloud/poisson_decimate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "error.h"
#include "parallel.h"
#include "random.h"
#include "types/mesh.h"

namespace meshoffset {
namespace {

struct CellKey {
    int x, y, z;
    bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct CellHash {
    size_t operator()(const CellKey& c) const
    {
        return (uint64_t(uint32_t(c.x)) * 73856093ull) ^ (uint64_t(uint32_t(c.y)) * 19349663ull) ^
               (uint64_t(uint32_t(c.z)) * 83492791ull);
    }
};

} // namespace

PoissonResult poisson_decimate(const OrientedCloud& in, const PoissonOptions& o)
{
    if (!(o.spacing > 0)) throw InputError(ExitCode::bad_distance, "Poisson spacing must be > 0");
    const double r = o.spacing, rc = o.crease_spacing > 0 ? o.crease_spacing : o.spacing / 3;
    const size_t n = in.size();
    auto cell_of = [&](const glm::dvec3& p) {
        return CellKey{int(std::floor(p.x / r)), int(std::floor(p.y / r)), int(std::floor(p.z / r))};
    };
    auto priority = [&](size_t i) { return 2 - std::min<int>(in.is_crease[i], 2); }; // 0 corner .. 2 sheet

    // Cells, numbered in order of their first point; each lists its points by (class, hash).
    std::unordered_map<CellKey, uint32_t, CellHash> cell_id;
    std::vector<CellKey> keys;
    std::vector<uint32_t> point_cell(n);
    for (size_t i = 0; i < n; ++i) {
        const CellKey c = cell_of(in.position[i]);
        auto [it, fresh] = cell_id.emplace(c, uint32_t(keys.size()));
        if (fresh) keys.push_back(c);
        point_cell[i] = it->second;
    }
    const size_t nc = keys.size();
    std::vector<uint32_t> offsets(nc + 1, 0), order(n);
    for (size_t i = 0; i < n; ++i) ++offsets[point_cell[i] + 1];
    for (size_t c = 0; c < nc; ++c) offsets[c + 1] += offsets[c];
    {
        std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
        for (uint32_t i = 0; i < n; ++i) order[fill[point_cell[i]]++] = i;
    }
    std::vector<uint64_t> rank(n);
    for (size_t i = 0; i < n; ++i) rank[i] = (uint64_t(priority(i)) << 62) | (hash64(o.seed, i) >> 2);
    parallel_for(nc, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c)
            std::sort(order.begin() + offsets[c], order.begin() + offsets[c + 1],
                      [&](uint32_t x, uint32_t y) { return rank[x] < rank[y]; });
    });
    // Neighbour cell ids (27, kNone where empty), so the parallel phase reads only.
    std::vector<std::array<uint32_t, 27>> nb(nc);
    for (size_t c = 0; c < nc; ++c) {
        int k = 0;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const auto it = cell_id.find({keys[c].x + dx, keys[c].y + dy, keys[c].z + dz});
                    nb[c][k++] = it == cell_id.end() ? kNone : it->second;
                }
    }
    std::vector<std::vector<uint32_t>> phase_cells(8);
    for (uint32_t c = 0; c < nc; ++c)
        phase_cells[(keys[c].x & 1) | ((keys[c].y & 1) << 1) | ((keys[c].z & 1) << 2)].push_back(c);

    std::vector<uint8_t> kept(n, 0);
    std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1); // next unprocessed point per cell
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
                            for (uint32_t k = offsets[m]; k < offsets[m + 1] && !blocked; ++k) {
                                const uint32_t j = order[k];
                                if (!kept[j]) continue;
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
