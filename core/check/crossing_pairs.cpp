#include "check/crossing_pairs.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "geom/intersect.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// Cells of about two mean edges hold a handful of triangles each; the floor keeps a mesh with
// a few huge triangles from asking for billions of cells.
constexpr double kCellOfMeanEdge = 2;
constexpr double kMinCellOfDiagonal = 1.0 / 4096;
constexpr int kKeyBits = 21;

uint64_t cell_key(int x, int y, int z)
{
    return (uint64_t(x) << (2 * kKeyBits)) | (uint64_t(y) << kKeyBits) | uint64_t(z);
}

//! Pairs (i < j) whose boxes, grown by \p grow, overlap and for which \p test holds.
template <class Test>
std::vector<std::pair<uint32_t, uint32_t>> box_pairs(const Mesh& m, double grow, const Test& test)
{
    const size_t nt = m.triangles.size();
    if (nt < 2) return {};
    const Box box = bounding_box(m);
    double mean_edge = 0;
    std::vector<glm::dvec3> lo(nt), hi(nt);
    for (size_t i = 0; i < nt; ++i) {
        const auto& t = m.triangles[i];
        const glm::dvec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
        lo[i] = glm::min(a, glm::min(b, c)) - grow;
        hi[i] = glm::max(a, glm::max(b, c)) + grow;
        mean_edge += glm::length(b - a);
    }
    mean_edge /= double(nt);
    const double diag = std::max(box.diagonal(), 1e-300);
    double cell = std::max(kCellOfMeanEdge * mean_edge, kMinCellOfDiagonal * diag);
    const int limit = (1 << kKeyBits) - 1;
    auto cell_of = [&](double v, int a) { return std::clamp(int(std::floor((v - box.lo[a]) / cell)), 0, limit); };

    // (cell, triangle) for every cell a triangle's box touches, sorted into runs per cell.
    std::vector<std::pair<uint64_t, uint64_t>> entries;
    for (uint32_t i = 0; i < nt; ++i) {
        const int x0 = cell_of(lo[i].x, 0), x1 = cell_of(hi[i].x, 0), y0 = cell_of(lo[i].y, 1), y1 = cell_of(hi[i].y, 1),
                  z0 = cell_of(lo[i].z, 2), z1 = cell_of(hi[i].z, 2);
        for (int z = z0; z <= z1; ++z)
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) entries.push_back({cell_key(x, y, z), i});
    }
    parallel_sort_pairs(entries);
    std::vector<size_t> runs;
    for (size_t k = 0; k < entries.size(); ++k)
        if (k == 0 || entries[k].first != entries[k - 1].first) runs.push_back(k);
    runs.push_back(entries.size());

    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> found(runs.size() - 1);
    parallel_for(runs.size() - 1, [&](size_t b, size_t e) {
        for (size_t r = b; r < e; ++r) {
            const uint64_t key = entries[runs[r]].first;
            for (size_t p = runs[r]; p < runs[r + 1]; ++p)
                for (size_t q = p + 1; q < runs[r + 1]; ++q) {
                    const uint32_t i = uint32_t(entries[p].second), j = uint32_t(entries[q].second);
                    const glm::dvec3 olo = glm::max(lo[i], lo[j]), ohi = glm::min(hi[i], hi[j]);
                    if (olo.x > ohi.x || olo.y > ohi.y || olo.z > ohi.z) continue;
                    // A pair whose boxes share several cells is tested in the cell of the low
                    // corner of their overlap only.
                    if (cell_key(cell_of(olo.x, 0), cell_of(olo.y, 1), cell_of(olo.z, 2)) != key) continue;
                    if (test(i, j)) found[r].push_back({std::min(i, j), std::max(i, j)});
                }
        }
    }, 16);
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

} // namespace

std::vector<std::pair<uint32_t, uint32_t>> crossing_pairs(const Mesh& m)
{
    return box_pairs(m, 0, [&](uint32_t i, uint32_t j) { return faces_cross(m.positions, m.triangles[i], m.triangles[j]); });
}

std::vector<std::pair<uint32_t, uint32_t>> crossing_or_stacked_pairs(const Mesh& m, double gap)
{
    return box_pairs(m, gap, [&](uint32_t i, uint32_t j) {
        return faces_cross(m.positions, m.triangles[i], m.triangles[j]) ||
               faces_stacked(m.positions, m.triangles[i], m.triangles[j], gap);
    });
}

} // namespace meshoffset
