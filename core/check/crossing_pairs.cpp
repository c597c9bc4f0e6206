#include "check/crossing_pairs.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "geom/intersect.h"
#include "index/point_grid.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// The floor keeps a mesh with a few huge triangles from asking for billions of cells.
constexpr double kCellOfMeanEdge = 2;
constexpr double kMinCellOfDiagonal = 1.0 / 4096;

//! Pairs (i < j) whose boxes, grown by \p grow (at most the bins' margin), overlap and for which
//! \p test holds.
template <class Test>
std::vector<std::pair<uint32_t, uint32_t>> box_pairs(const Mesh& m, const TriangleBins& bins, double grow, const Test& test)
{
    const size_t nt = m.triangles.size();
    if (nt < 2) return {};
    MO_ASSERT(grow <= bins.margin && bins.lo.size() == nt);
    std::vector<glm::dvec3> lo(nt), hi(nt);
    std::vector<glm::ivec3> lo_cell(nt);
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            lo[i] = bins.lo[i] - grow, hi[i] = bins.hi[i] + grow;
            lo_cell[i] = PointGrid::cell_of(lo[i], bins.cell);
        }
    });
    const auto& entries = bins.entries;
    const auto& runs = bins.runs;
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> found(bins.cells());
    parallel_for(bins.cells(), [&](size_t b, size_t e) {
        for (size_t r = b; r < e; ++r) {
            const uint64_t key = entries[runs[r]].first;
            for (size_t p = runs[r]; p < runs[r + 1]; ++p)
                for (size_t q = p + 1; q < runs[r + 1]; ++q) {
                    const uint32_t i = uint32_t(entries[p].second), j = uint32_t(entries[q].second);
                    const glm::dvec3 olo = glm::max(lo[i], lo[j]), ohi = glm::min(hi[i], hi[j]);
                    if (olo.x > ohi.x || olo.y > ohi.y || olo.z > ohi.z) continue;
                    // A pair whose boxes share several cells is tested in the cell of the low
                    // corner of their overlap only (cells grow with the coordinates).
                    if (PointGrid::cell_key(glm::max(lo_cell[i], lo_cell[j])) != key) continue;
                    if (test(i, j)) found[r].push_back({std::min(i, j), std::max(i, j)});
                }
        }
    }, 16);
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end()); // cells whose keys alias
    return pairs;
}

} // namespace

TriangleBins bin_triangles(const Mesh& m, double margin)
{
    TriangleBins bins;
    bins.margin = margin;
    const size_t nt = m.triangles.size();
    if (nt == 0) return bins;
    double mean_edge = 0;
    bins.lo.resize(nt), bins.hi.resize(nt);
    for (size_t i = 0; i < nt; ++i) {
        const auto& t = m.triangles[i];
        const glm::dvec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
        bins.lo[i] = glm::min(a, glm::min(b, c)), bins.hi[i] = glm::max(a, glm::max(b, c));
        mean_edge += glm::length(b - a);
    }
    mean_edge /= double(nt);
    bins.cell = std::max({kCellOfMeanEdge * mean_edge, kMinCellOfDiagonal * bounding_box(m).diagonal(), 1e-300});
    for (uint32_t i = 0; i < nt; ++i) {
        const glm::ivec3 lo = PointGrid::cell_of(bins.lo[i] - margin, bins.cell), hi = PointGrid::cell_of(bins.hi[i] + margin, bins.cell);
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x) bins.entries.push_back({PointGrid::cell_key({x, y, z}), i});
    }
    parallel_sort_pairs(bins.entries);
    for (size_t k = 0; k < bins.entries.size(); ++k)
        if (k == 0 || bins.entries[k].first != bins.entries[k - 1].first) bins.runs.push_back(k);
    bins.runs.push_back(bins.entries.size());
    return bins;
}

std::vector<std::pair<uint32_t, uint32_t>> crossing_pairs(const Mesh& m, const TriangleBins* bins)
{
    const TriangleBins own = bins ? TriangleBins{} : bin_triangles(m, 0);
    return box_pairs(m, bins ? *bins : own, 0,
                     [&](uint32_t i, uint32_t j) { return faces_cross(m.positions, m.triangles[i], m.triangles[j]); });
}

std::vector<std::pair<uint32_t, uint32_t>> crossing_or_stacked_pairs(const Mesh& m, double gap)
{
    return box_pairs(m, bin_triangles(m, gap), gap, [&](uint32_t i, uint32_t j) {
        return faces_cross(m.positions, m.triangles[i], m.triangles[j]) ||
               faces_stacked(m.positions, m.triangles[i], m.triangles[j], gap);
    });
}

} // namespace meshoffset
