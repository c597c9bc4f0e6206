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

#include <glm/geometric.hpp>

#include "error.h"
#include "index/point_grid.h"
#include "parallel.h"
#include "random.h"
#include "types/mesh.h"

namespace meshoffset {

PoissonResult poisson_decimate(const OrientedCloud& in, const PoissonOptions& o)
{
    if (!(o.spacing > 0)) throw InputError(ExitCode::bad_distance, "Poisson spacing must be > 0");
    const double r = o.spacing, rc = o.crease_spacing > 0 ? o.crease_spacing : o.spacing / 3;
    const size_t n = in.size();
    auto priority = [&](size_t i) { return 2 - std::min<int>(in.is_crease[i], 2); }; // 0 corner .. 2 sheet

    // Cells, by sorting (cell key, point), numbered in order of their first point; each lists
    // its points by index for now.
    std::vector<std::pair<uint64_t, uint64_t>> by_cell(n);
    parallel_for(n, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) by_cell[i] = {PointGrid::cell_key(PointGrid::cell_of(in.position[i], r)), i};
    });
    parallel_sort_pairs(by_cell);
    std::vector<uint32_t> run_start;
    std::vector<uint64_t> run_key;
    for (size_t k = 0; k < n; ++k)
        if (k == 0 || by_cell[k].first != by_cell[k - 1].first) run_start.push_back(uint32_t(k)), run_key.push_back(by_cell[k].first);
    run_start.push_back(uint32_t(n));
    const size_t nc = run_key.size();
    std::vector<uint32_t> run_of_cell(nc), cell_of_run(nc);
    std::iota(run_of_cell.begin(), run_of_cell.end(), 0u);
    std::sort(run_of_cell.begin(), run_of_cell.end(),
              [&](uint32_t x, uint32_t y) { return by_cell[run_start[x]].second < by_cell[run_start[y]].second; });
    std::vector<glm::ivec3> keys(nc);
    std::vector<uint32_t> offsets(nc + 1, 0), order(n);
    for (uint32_t c = 0; c < nc; ++c) {
        const uint32_t run = run_of_cell[c];
        cell_of_run[run] = c;
        keys[c] = PointGrid::cell_of(in.position[by_cell[run_start[run]].second], r);
        offsets[c + 1] = offsets[c] + run_start[run + 1] - run_start[run];
    }
    parallel_for(nc, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) {
            const uint32_t run = run_of_cell[c];
            for (uint32_t k = run_start[run], at = offsets[c]; k < run_start[run + 1]; ++k) order[at++] = uint32_t(by_cell[k].second);
        }
    });
    by_cell = {};
    std::vector<uint64_t> rank(n);
    for (size_t i = 0; i < n; ++i) rank[i] = (uint64_t(priority(i)) << 62) | (hash64(o.seed, i) >> 2);
    parallel_for(nc, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c)
            std::sort(order.begin() + offsets[c], order.begin() + offsets[c + 1],
                      [&](uint32_t x, uint32_t y) { return rank[x] < rank[y]; });
    });
    // Neighbour cell ids (27, kNone where empty), so the parallel phase reads only. The keys
    // sort by x, then y, then z: a column of cells (one x and y) is one stretch of runs, in z
    // order. Column by column, each of its 9 neighbour columns is looked up once and walked
    // along z beside it.
    std::vector<std::array<uint32_t, 27>> nb(nc);
    std::vector<uint32_t> column_start;
    for (uint32_t run = 0; run < nc; ++run)
        if (run == 0 || (run_key[run] >> 21) != (run_key[run - 1] >> 21)) column_start.push_back(run);
    column_start.push_back(uint32_t(nc));
    std::vector<uint64_t> column_key(column_start.size() - 1);
    for (size_t k = 0; k + 1 < column_start.size(); ++k) column_key[k] = run_key[column_start[k]] >> 21;
    parallel_for(column_key.size(), [&](size_t b, size_t e) {
        struct Walk {
            uint32_t first = 0, last = 0, at = 0;
            uint64_t previous = 0;
        };
        for (size_t col = b; col < e; ++col) {
            const glm::ivec3 at = keys[cell_of_run[column_start[col]]];
            Walk walks[9];
            for (int k = 0; k < 9; ++k) {
                const uint64_t want = PointGrid::cell_key({at.x + k % 3 - 1, at.y + k / 3 - 1, 0}) >> 21;
                const auto found = std::lower_bound(column_key.begin(), column_key.end(), want);
                if (found != column_key.end() && *found == want) {
                    const size_t j = size_t(found - column_key.begin());
                    walks[k] = {column_start[j], column_start[j + 1], column_start[j], 0};
                }
            }
            for (uint32_t run = column_start[col]; run < column_start[col + 1]; ++run) {
                const uint32_t c = cell_of_run[run];
                for (int k = 0; k < 9; ++k) {
                    Walk& w = walks[k];
                    for (int dz = -1; dz <= 1; ++dz) {
                        uint32_t& slot = nb[c][9 * (dz + 1) + k];
                        slot = kNone;
                        if (w.first == w.last) continue;
                        const uint64_t key = PointGrid::cell_key(keys[c] + glm::ivec3(k % 3 - 1, k / 3 - 1, dz));
                        // z ascends along the column, but a wrapped field (cells 2^21 apart
                        // share a key) starts the walk again.
                        if (key < w.previous) w.at = w.first;
                        w.previous = key;
                        while (w.at < w.last && run_key[w.at] < key) ++w.at;
                        if (w.at < w.last && run_key[w.at] == key) slot = cell_of_run[w.at];
                    }
                }
            }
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
