#include "check/crossing_pairs.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "geom/fast_angle.h"
#include "geom/intersect.h"
#include "index/point_grid.h"
#include "parallel.h"
#include "types/topology.h"

namespace meshoffset {
namespace {

// The floor keeps a mesh with a few huge triangles from asking for billions of cells.
constexpr double kCellOfMeanEdge = 2;
constexpr double kMinCellOfDiagonal = 1.0 / 4096;
// Bins in a dense array of cells where the grown boxes span at most this many per triangle.
constexpr double kDenseCellsOfTriangles = 8;

//! Pairs (i < j) whose boxes, grown by \p grow (at most the bins' margin), overlap and for which
//! \p test(triangle i, triangle j) holds; with \p flat, none that share a corner whose fan is flat.
template <class Test>
std::vector<std::pair<uint32_t, uint32_t>> box_pairs(const Mesh& m, const TriangleBins& bins, double grow, const Test& test,
                                                     const std::vector<uint8_t>* flat = nullptr)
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
            uint32_t flat; // bit k: corner k's fan is flat (\p flat)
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
                const auto& tri = m.triangles[i];
                const uint32_t bits = flat ? uint32_t((*flat)[tri[0]]) | uint32_t((*flat)[tri[1]]) << 1 | uint32_t((*flat)[tri[2]]) << 2 : 0;
                box.push_back({lo[i], hi[i], lo_cell[i], i, tri, bits});
            }
            for (size_t p = 0; p < box.size(); ++p)
                for (size_t q = p + 1; q < box.size(); ++q) {
                    const Box &u = box[p], &v = box[q];
                    // Sharing a corner whose fan is flat: they cannot cross (flat_fans()).
                    bool skip = false;
                    for (int k = 0; k < 3 && !skip; ++k)
                        skip = (u.flat >> k & 1) && (u.tri[k] == v.tri[0] || u.tri[k] == v.tri[1] || u.tri[k] == v.tri[2]);
                    if (skip) continue;
                    const glm::dvec3 olo = glm::max(u.lo, v.lo), ohi = glm::min(u.hi, v.hi);
                    if (olo.x > ohi.x || olo.y > ohi.y || olo.z > ohi.z) continue;
                    // A pair whose boxes share several cells is tested in the cell of the low
                    // corner of their overlap only (cells grow with the coordinates).
                    if (PointGrid::cell_key(glm::max(u.lo_cell, v.lo_cell)) != key) continue;
                    if (test(u.tri, v.tri)) found[r].push_back({std::min(u.id, v.id), std::max(u.id, v.id)});
                }
        }
    }, 16);
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    for (const auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end()); // cells whose keys alias
    return pairs;
}

// Fans of at most this many faces sum fast_angle(): 1e-2 at most off a whole number of turns.
constexpr uint32_t kFastAngles = 1000;

//! Per vertex: its faces form one fan whose projection along their summed normal is one to
//! one (every face's angle at the vertex positive, the wedges one cycle going once around), so
//! no two of them cross: if two did, a shared point would project into both wedges, which
//! meet only at the vertex. A wedge must turn by more than 1e-9 (its sine and cosine are within
//! 1e-13 of the exact ones), and the exact sum of a cycle's wedges is a whole number of turns,
//! which a sum of angles each within 1e-5 tells apart.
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
                const double sine = glm::dot(glm::cross(x, y), unit), cosine = glm::dot(x, y);
                // atan2(sine, cosine) > 1e-9, and the angle for the sum: a polynomial's, within
                // 1e-5 of it, is as good where the sum must only tell one turn from none or two.
                positive &= sine > 0 && (cosine <= 0 || sine > 1e-9 * cosine);
                turn += n <= kFastAngles ? fast_angle(sine, cosine) : std::atan2(sine, cosine);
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

size_t TriangleBins::run_at(const glm::dvec3& p) const
{
    const glm::ivec3 c = PointGrid::cell_of(p, cell);
    if (dense.empty()) {
        const uint64_t key = PointGrid::cell_key(c);
        const auto it = std::lower_bound(keys.begin(), keys.end(), key);
        return it != keys.end() && *it == key ? size_t(it - keys.begin()) : keys.size();
    }
    const glm::ivec3 q = c - first_cell;
    if (q.x < 0 || q.y < 0 || q.z < 0 || q.x >= dims.x || q.y >= dims.y || q.z >= dims.z) return cells();
    return dense[dense_index(c)];
}

namespace {

//! bin_triangles() where bins.dims is set: each entry counted into its cell of the dense
//! array, the runs in the array's order, each run's entries by triangle, the core ones last.
template <class CellsOf> void bin_dense(TriangleBins& bins, size_t nt, const CellsOf& cells_of)
{
    const glm::ivec3 dims = bins.dims;
    const size_t total = size_t(dims.x) * size_t(dims.y) * size_t(dims.z);
    // Per cell: entries not core, then core; counts first, then where the next one goes.
    std::vector<uint32_t> rim(total, 0), core(total, 0);
    auto each = [&](size_t i, auto&& f) {
        const auto [lo, hi] = cells_of(i, bins.margin);
        const auto [core_lo, core_hi] = cells_of(i, 0);
        for (int x = lo.x; x <= hi.x; ++x)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int z = lo.z; z <= hi.z; ++z)
                    f(bins.dense_index({x, y, z}), x >= core_lo.x && y >= core_lo.y && z >= core_lo.z && x <= core_hi.x &&
                                          y <= core_hi.y && z <= core_hi.z);
    };
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i)
            each(i, [&](size_t c, bool is_core) { std::atomic_ref(is_core ? core[c] : rim[c]).fetch_add(1, std::memory_order_relaxed); });
    });
    // A run for each cell with entries (cells() for the others, set at the end).
    constexpr uint32_t kNoRun = UINT32_MAX;
    bins.dense.assign(total, kNoRun);
    size_t at = 0;
    for (int x = 0; x < dims.x; ++x)
        for (int y = 0; y < dims.y; ++y)
            for (int z = 0; z < dims.z; ++z) {
                const glm::ivec3 cell = bins.first_cell + glm::ivec3(x, y, z);
                const size_t c = bins.dense_index(cell);
                if (rim[c] + core[c] == 0) continue;
                bins.dense[c] = uint32_t(bins.keys.size());
                bins.runs.push_back(at);
                bins.keys.push_back(PointGrid::cell_key(cell));
                const uint32_t r = rim[c], k = core[c];
                rim[c] = uint32_t(at), core[c] = uint32_t(at + r), at += r + k;
            }
    bins.runs.push_back(at);
    bins.entries.resize(at);
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i)
            each(i, [&](size_t c, bool is_core) {
                const uint32_t slot = std::atomic_ref(is_core ? core[c] : rim[c]).fetch_add(1, std::memory_order_relaxed);
                bins.entries[slot] = {bins.keys[bins.dense[c]], i + (is_core ? TriangleBins::kCore : 0)};
            });
    });
    // Written in any order by the threads: each run sorted (by core, then triangle).
    parallel_for(bins.cells(), [&](size_t b, size_t e) {
        for (size_t r = b; r < e; ++r) std::sort(bins.entries.begin() + bins.runs[r], bins.entries.begin() + bins.runs[r + 1]);
    }, 64);
    for (uint32_t& r : bins.dense)
        if (r == kNoRun) r = uint32_t(bins.cells());
}

} // namespace

TriangleBins bin_triangles(const Mesh& m, double margin)
{
    TriangleBins bins;
    bins.margin = margin;
    const size_t nt = m.triangles.size();
    if (nt == 0) {
        bins.runs.push_back(0);
        return bins;
    }
    std::vector<double> edge(nt);
    bins.lo.resize(nt), bins.hi.resize(nt);
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const auto& t = m.triangles[i];
            const glm::dvec3 p = m.positions[t[0]], q = m.positions[t[1]], r = m.positions[t[2]];
            bins.lo[i] = glm::min(p, glm::min(q, r)), bins.hi[i] = glm::max(p, glm::max(q, r));
            edge[i] = glm::length(q - p);
        }
    });
    double mean_edge = 0;
    for (double l : edge) mean_edge += l; // in order: the same cells every run
    mean_edge /= double(nt);
    const Box box = bounding_box(m);
    bins.cell = std::max({kCellOfMeanEdge * mean_edge, kMinCellOfDiagonal * box.diagonal(), 1e-300});
    // Counted, then written in place in parallel: the entries are most of the check's memory
    // traffic outside its distance queries.
    auto cells_of = [&](size_t i, double grow) {
        return std::make_pair(PointGrid::cell_of(bins.lo[i] - grow, bins.cell), PointGrid::cell_of(bins.hi[i] + grow, bins.cell));
    };
    const glm::ivec3 lo_cell = PointGrid::cell_of(box.lo - margin, bins.cell), hi_cell = PointGrid::cell_of(box.hi + margin, bins.cell);
    const glm::dvec3 extent = glm::dvec3(hi_cell - lo_cell) + 1.0;
    if (extent.x * extent.y * extent.z <= kDenseCellsOfTriangles * double(nt)) {
        bins.first_cell = lo_cell, bins.dims = glm::ivec3(extent);
        bin_dense(bins, nt, cells_of);
        return bins;
    }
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
    return box_pairs(m, bins ? *bins : own, 0, [&](const auto& t, const auto& u) { return faces_cross(m.positions, t, u); }, &flat);
}

std::vector<std::pair<uint32_t, uint32_t>> crossing_or_stacked_pairs(const Mesh& m, double gap)
{
    return box_pairs(m, bin_triangles(m, gap), gap, [&](const auto& t, const auto& u) {
        return faces_cross(m.positions, t, u) || faces_stacked(m.positions, t, u, gap);
    });
}

} // namespace meshoffset
