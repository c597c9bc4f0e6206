// Paper §3.2, Algorithm 1 (in its sequential dart-throwing form: the same result as drawing
// random points and removing their neighbourhoods, in a fixed seeded order).
#include "poisson_decimate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "error.h"
#include "random.h"

namespace meshoffset {

PoissonResult poisson_decimate(const OrientedCloud& in, const PoissonOptions& o)
{
    if (!(o.spacing > 0)) throw InputError(ExitCode::bad_distance, "Poisson spacing must be > 0");
    const double r = o.spacing, rc = o.crease_spacing > 0 ? o.crease_spacing : o.spacing / 3;
    const size_t n = in.size();
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::vector<uint64_t> key(n);
    // Corners first, then creases, then sheet points; random within each class.
    for (size_t i = 0; i < n; ++i) key[i] = (uint64_t(2 - std::min<uint8_t>(in.is_crease[i], 2)) << 62) | (hash64(o.seed, i) >> 2);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key[a] < key[b]; });

    auto cell_of = [&](const glm::dvec3& p) {
        return glm::ivec3(int(std::floor(p.x / r)), int(std::floor(p.y / r)), int(std::floor(p.z / r)));
    };
    auto hash_cell = [](const glm::ivec3& c) {
        return (uint64_t(uint32_t(c.x)) * 73856093ull) ^ (uint64_t(uint32_t(c.y)) * 19349663ull) ^
               (uint64_t(uint32_t(c.z)) * 83492791ull);
    };
    struct Cell {
        glm::ivec3 c;
        std::vector<uint32_t> kept;
    };
    std::unordered_map<uint64_t, std::vector<Cell>> grid;
    auto find_cell = [&](const glm::ivec3& c, bool create) -> Cell* {
        auto& bucket = grid[hash_cell(c)];
        for (auto& cell : bucket)
            if (cell.c == c) return &cell;
        if (!create) return nullptr;
        bucket.push_back({c, {}});
        return &bucket.back();
    };

    PoissonResult res;
    for (uint32_t i : order) {
        const glm::dvec3 p = in.position[i];
        const glm::ivec3 c = cell_of(p);
        bool blocked = false;
        for (int dz = -1; dz <= 1 && !blocked; ++dz)
            for (int dy = -1; dy <= 1 && !blocked; ++dy)
                for (int dx = -1; dx <= 1 && !blocked; ++dx) {
                    const auto it = grid.find(hash_cell(c + glm::ivec3(dx, dy, dz)));
                    if (it == grid.end()) continue;
                    for (const auto& cell : it->second) {
                        if (cell.c != c + glm::ivec3(dx, dy, dz)) continue;
                        for (uint32_t j : cell.kept) {
                            const double lim = in.is_crease[i] && in.is_crease[j] ? rc : r;
                            const glm::dvec3 v = in.position[j] - p;
                            if (glm::dot(v, v) < lim * lim && glm::dot(in.normal[i], in.normal[j]) > o.min_normal_dot) {
                                blocked = true;
                                break;
                            }
                        }
                    }
                }
        if (blocked) {
            ++res.removed;
            continue;
        }
        find_cell(c, true)->kept.push_back(i);
        res.cloud.push(p, in.normal[i], in.is_crease[i]);
    }
    return res;
}

} // namespace meshoffset
