// Boundary loops traced over directed half-edges whose twin is missing; each closed by the
// classic O(n^3) minimal-area polygon triangulation (Barequet & Sharir style dynamic program).
#include "patch_holes.h"

#include <algorithm>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>

namespace meshoffset {
namespace {

uint64_t undirected(uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

//! Empty when no triangulation avoids the mesh's existing edges (which would make them
//! non-manifold).
std::vector<std::array<uint32_t, 3>> min_area_fill(const Mesh& m, const std::vector<uint32_t>& loop,
                                                   const std::unordered_set<uint64_t>& edges)
{
    const size_t n = loop.size();
    // A chord between non-neighbours of the loop must be a new edge.
    auto chord_ok = [&](size_t i, size_t j) {
        if (j == i + 1 || (i == 0 && j == n - 1)) return true;
        return !edges.count(undirected(loop[i], loop[j]));
    };
    std::vector<double> cost(n * n, 0);
    std::vector<size_t> split(n * n, 0);
    auto area = [&](size_t i, size_t j, size_t k) {
        return glm::length(glm::cross(m.positions[loop[j]] - m.positions[loop[i]],
                                      m.positions[loop[k]] - m.positions[loop[i]]));
    };
    for (size_t len = 2; len < n; ++len)
        for (size_t i = 0; i + len < n; ++i) {
            const size_t j = i + len;
            double best = 1e300;
            if (!chord_ok(i, j)) {
                cost[i * n + j] = best;
                continue;
            }
            for (size_t k = i + 1; k < j; ++k) {
                const double c = cost[i * n + k] + cost[k * n + j] + area(i, k, j);
                if (c < best) best = c, split[i * n + j] = k;
            }
            cost[i * n + j] = best;
        }
    std::vector<std::array<uint32_t, 3>> tris;
    if (!(cost[n - 1] < 1e300)) return tris;
    std::vector<std::pair<size_t, size_t>> stack = {{0, n - 1}};
    while (!stack.empty()) {
        auto [i, j] = stack.back();
        stack.pop_back();
        if (j < i + 2) continue;
        const size_t k = split[i * n + j];
        // The loop runs along the boundary half-edges (which face the hole in reverse), so
        // the patch triangles take the loop order reversed to match the mesh orientation.
        tris.push_back({loop[j], loop[k], loop[i]});
        stack.push_back({i, k});
        stack.push_back({k, j});
    }
    return tris;
}

} // namespace

PatchResult patch_holes(const Mesh& mesh, const PatchOptions& o)
{
    PatchResult res;
    res.mesh = mesh;
    std::unordered_set<uint64_t> directed, edges;
    auto key = [](uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; };
    for (const auto& t : mesh.triangles)
        for (int i = 0; i < 3; ++i) {
            directed.insert(key(t[i], t[(i + 1) % 3]));
            edges.insert(undirected(t[i], t[(i + 1) % 3]));
        }
    // Fills a loop, keeping `edges` up to date; false when it cannot be filled.
    auto fill = [&](const std::vector<uint32_t>& loop) {
        const auto tris = min_area_fill(res.mesh, loop, edges);
        if (tris.empty()) return false;
        for (const auto& t : tris) {
            res.mesh.triangles.push_back(t);
            for (int i = 0; i < 3; ++i) edges.insert(undirected(t[i], t[(i + 1) % 3]));
        }
        ++res.holes_patched;
        res.largest_patched = std::max(res.largest_patched, loop.size());
        return true;
    };
    // Boundary half-edge a->b (no b->a); the hole loop walks them. Ordered map: deterministic.
    std::map<uint32_t, std::vector<uint32_t>> next;
    for (const auto& t : mesh.triangles)
        for (int i = 0; i < 3; ++i) {
            const uint32_t a = t[i], b = t[(i + 1) % 3];
            if (!directed.count(key(b, a))) next[a].push_back(b);
        }
    for (auto& [v, list] : next) std::sort(list.begin(), list.end());
    while (!next.empty()) {
        const uint32_t start = next.begin()->first;
        std::vector<uint32_t> loop = {start};
        uint32_t cur = start;
        bool closed = false;
        while (true) {
            auto it = next.find(cur);
            if (it == next.end() || it->second.empty()) break;
            const uint32_t nx = it->second.back();
            it->second.pop_back();
            if (it->second.empty()) next.erase(it);
            if (nx == start) {
                closed = true;
                break;
            }
            // A vertex met twice: split off the inner loop so every loop is simple.
            auto seen = std::find(loop.begin(), loop.end(), nx);
            if (seen != loop.end()) {
                std::vector<uint32_t> inner(seen, loop.end());
                loop.erase(seen + 1, loop.end());
                if (inner.size() < 3 || inner.size() > o.max_edges || !fill(inner)) ++res.holes_left;
                cur = nx;
                continue;
            }
            loop.push_back(nx);
            cur = nx;
        }
        if (!closed || loop.size() < 3 || loop.size() > o.max_edges || !fill(loop)) ++res.holes_left;
    }
    return res;
}

} // namespace meshoffset
