#include "check/crossing_pairs.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "geom/intersect.h"
#include "index/point_grid.h"
#include "parallel.h"
#include "types/topology.h"

namespace meshoffset {
namespace {

// The floor keeps a mesh with a few huge triangles from asking for billions of cells.
constexpr double kCellOfMeanEdge = 2;
constexpr double kMinCellOfDiagonal = 1.0 / 4096;

//! Pairs (i < j) whose boxes, grown by \p grow (at most the bins' margin), overlap and for which
//! \p test(i, j, triangle i, triangle j) holds.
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
        // A cell's boxes side by side: its pairs read them many times each.
        struct Box {
            glm::dvec3 lo, hi;
            glm::ivec3 lo_cell;
            uint32_t id;
            std::array<uint32_t, 3> tri;
        };
        std::vector<Box> box;
        for (size_t r = b; r < e; ++r) {
            const uint64_t key = bins.keys[r];
            // Boxes not grown overlap only where both touch the cell: its core entries.
            size_t begin = runs[r];
            if (grow == 0)
                while (begin < runs[r + 1] && entries[begin].second < TriangleBins::kCore) ++begin;
            box.clear();
            for (size_t p = begin; p < runs[r + 1]; ++p) {
                const uint32_t i = uint32_t(entries[p].second);
                box.push_back({lo[i], hi[i], lo_cell[i], i, m.triangles[i]});
            }
            for (size_t p = 0; p < box.size(); ++p)
                for (size_t q = p + 1; q < box.size(); ++q) {
                    const Box &u = box[p], &v = box[q];
                    const glm::dvec3 olo = glm::max(u.lo, v.lo), ohi = glm::min(u.hi, v.hi);
                    if (olo.x > ohi.x || olo.y > ohi.y || olo.z > ohi.z) continue;
                    // A pair whose boxes share several cells is tested in the cell of the low
                    // corner of their overlap only (cells grow with the coordinates).
                    if (PointGrid::cell_key(glm::max(u.lo_cell, v.lo_cell)) != key) continue;
                    if (test(u.id, v.id, u.tri, v.tri)) found[r].push_back({std::min(u.id, v.id), std::max(u.id, v.id)});
                }
        }
    }, 16);
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end()); // cells whose keys alias
    return pairs;
}

//! Per vertex: its faces form one fan whose projection along their summed normal is one to
//! one (every face's angle at the vertex positive, the wedges one cycle going once around), so
//! no two of them cross: if two did, a shared point would project into both wedges, which
//! meet only at the vertex. Computed angles are within 1e-13 of the exact ones; a wedge must
//! turn by more than 1e-9, and the exact sum of a cycle's wedges is a whole number of turns.
std::vector<uint8_t> flat_fans(const Mesh& m)
{
    const VertexFaces around = vertex_faces(m);
    const size_t nv = m.positions.size();
    std::vector<uint8_t> flat(nv, 0);
    parallel_for(nv, [&](size_t b, size_t e) {
        std::vector<std::pair<uint32_t, uint32_t>> wedge; // (from, to) around the vertex
        for (size_t v = b; v < e; ++v) {
            const uint32_t first = around.offsets[v], n = around.offsets[v + 1] - first;
            if (n < 3) continue;
            wedge.clear();
            glm::dvec3 normal(0);
            bool plain = true;
            for (uint32_t k = first; k < first + n && plain; ++k) {
                const auto& t = m.triangles[around.faces[k]];
                const int i = t[0] == v ? 0 : t[1] == v ? 1 : 2;
                const uint32_t a = t[(i + 1) % 3], c = t[(i + 2) % 3];
                plain = a != v && c != v && a != c;
                wedge.push_back({a, c});
                normal += glm::cross(m.positions[a] - m.positions[v], m.positions[c] - m.positions[v]);
            }
            const double len = glm::length(normal);
            if (!plain || !(len > 0) || !std::isfinite(len)) continue;
            const glm::dvec3 unit = normal / len, p = m.positions[v];
            auto onto_plane = [&](uint32_t w) {
                const glm::dvec3 x = m.positions[w] - p;
                return x - glm::dot(x, unit) * unit;
            };
            double turn = 0;
            bool positive = true;
            for (const auto& [a, c] : wedge) {
                const glm::dvec3 x = onto_plane(a), y = onto_plane(c);
                const double angle = std::atan2(glm::dot(glm::cross(x, y), unit), glm::dot(x, y));
                positive &= angle > 1e-9;
                turn += angle;
            }
            if (!positive || std::abs(turn - 2 * 3.14159265358979323846) > 0.1) continue;
            // One cycle: from the first wedge, each wedge's end starts exactly one next wedge,
            // and n steps come back.
            uint32_t at = 0, steps = 0;
            bool cycle = true;
            do {
                uint32_t next = kNone;
                for (uint32_t k = 0; k < n; ++k)
                    if (wedge[k].first == wedge[at].second) cycle &= next == kNone, next = k;
                cycle &= next != kNone;
                at = next, ++steps;
            } while (cycle && at != 0 && steps <= n);
            flat[v] = cycle && at == 0 && steps == n;
        }
    });
    return flat;
}

} // namespace

size_t TriangleBins::run_of(uint64_t key) const
{
    const auto it = std::lower_bound(keys.begin(), keys.end(), key);
    return it != keys.end() && *it == key ? size_t(it - keys.begin()) : keys.size();
}

TriangleBins bin_triangles(const Mesh& m, double margin)
{
    TriangleBins bins;
    bins.margin = margin;
    const size_t nt = m.triangles.size();
    if (nt == 0) {
        bins.runs.push_back(0);
        return bins;
    }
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
    // Counted, then written in place in parallel: the entries are most of the check's memory
    // traffic outside its distance queries.
    auto cells_of = [&](size_t i, double grow) {
        return std::make_pair(PointGrid::cell_of(bins.lo[i] - grow, bins.cell), PointGrid::cell_of(bins.hi[i] + grow, bins.cell));
    };
    std::vector<size_t> first(nt + 1, 0);
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const auto [lo, hi] = cells_of(i, margin);
            first[i + 1] = size_t(hi.x - lo.x + 1) * size_t(hi.y - lo.y + 1) * size_t(hi.z - lo.z + 1);
        }
    });
    for (size_t i = 0; i < nt; ++i) first[i + 1] += first[i];
    bins.entries.resize(first[nt]);
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const auto [lo, hi] = cells_of(i, margin);
            const auto [core_lo, core_hi] = cells_of(i, 0);
            size_t at = first[i];
            for (int z = lo.z; z <= hi.z; ++z)
                for (int y = lo.y; y <= hi.y; ++y)
                    for (int x = lo.x; x <= hi.x; ++x) {
                        const bool core = x >= core_lo.x && y >= core_lo.y && z >= core_lo.z && x <= core_hi.x &&
                                          y <= core_hi.y && z <= core_hi.z;
                        bins.entries[at++] = {PointGrid::cell_key({x, y, z}), i + (core ? TriangleBins::kCore : 0)};
                    }
        }
    });
    parallel_sort_pairs(bins.entries);
    for (size_t k = 0; k < bins.entries.size(); ++k)
        if (k == 0 || bins.entries[k].first != bins.entries[k - 1].first)
            bins.runs.push_back(k), bins.keys.push_back(bins.entries[k].first);
    bins.runs.push_back(bins.entries.size());
    return bins;
}

std::vector<std::pair<uint32_t, uint32_t>> crossing_pairs(const Mesh& m, const TriangleBins* bins)
{
    const TriangleBins own = bins ? TriangleBins{} : bin_triangles(m, 0);
    // Nearly every pair whose boxes overlap shares a vertex; where that vertex's fan is flat,
    // the two cannot cross.
    const std::vector<uint8_t> flat = flat_fans(m);
    return box_pairs(m, bins ? *bins : own, 0, [&](uint32_t, uint32_t, const auto& t, const auto& u) {
        for (uint32_t a : t)
            for (uint32_t b : u)
                if (a == b && flat[a]) return false;
        return faces_cross(m.positions, t, u);
    });
}

std::vector<std::pair<uint32_t, uint32_t>> crossing_or_stacked_pairs(const Mesh& m, double gap)
{
    return box_pairs(m, bin_triangles(m, gap), gap, [&](uint32_t, uint32_t, const auto& t, const auto& u) {
        return faces_cross(m.positions, t, u) || faces_stacked(m.positions, t, u, gap);
    });
}

} // namespace meshoffset
