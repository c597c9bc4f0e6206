#include "check/check_offset.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

#include "check/crossing_pairs.h"
#include "geom/triangle_samples.h"
#include "geom/winding.h"
#include "types/topology.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// A component is judged by the winding number at this many of its vertices; they must agree.
constexpr size_t kInsideProbes = 3;
// A triangle with a test point off by more than this fraction of t is sampled again on a
// barycentric grid of this many steps a side.
constexpr double kCloseOfTolerance = 0.75;
constexpr int kCloseGrid = 6;


} // namespace

CheckResult check_offset(const Mesh& input, const TriangleTree& grid, const Mesh& m, const CheckOptions& o)
{
    CheckResult r;
    const double d = o.distance, t = o.tolerance;

    // Output side: test points of every triangle. Each vertex once; each edge midpoint once
    // from the triangle that runs the edge from its lower index (both do where a mesh is
    // inconsistent, which only repeats work).
    const size_t nv = m.positions.size(), nt = m.triangles.size();
    auto deviation = [&](const glm::dvec3& p) {
        double d2 = grid.distance2_within(p, d + 2 * t);
        if (!std::isfinite(d2)) d2 = grid.distance2_within(p, 2 * d);
        return std::isfinite(d2) ? std::abs(std::sqrt(d2) - d) : d;
    };
    std::vector<double> dev(nv + 4 * nt, 0);
    std::vector<glm::dvec3> at(nv + 4 * nt);
    parallel_for(nv, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) at[i] = m.positions[i], dev[i] = deviation(at[i]);
    });
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t f = b; f < e; ++f) {
            const auto& tri = m.triangles[f];
            const size_t base = nv + 4 * f;
            at[base] = (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0;
            dev[base] = deviation(at[base]);
            for (int k = 0; k < 3; ++k) {
                const uint32_t a = tri[k], c = tri[(k + 1) % 3];
                if (a > c) continue;
                at[base + 1 + k] = 0.5 * (m.positions[a] + m.positions[c]);
                dev[base + 1 + k] = deviation(at[base + 1 + k]);
            }
        }
    });
    // Between its test points a triangle may stray further (cheburashka at 2 %: 0.99 t at them,
    // 1.08 t inside for eval's dense samples). Where one comes near t, a finer grid decides.
    std::vector<uint32_t> close;
    for (uint32_t f = 0; f < nt; ++f) {
        const size_t base = nv + 4 * f;
        double worst = std::max({dev[base], dev[base + 1], dev[base + 2], dev[base + 3]});
        for (uint32_t v : m.triangles[f]) worst = std::max(worst, dev[v]);
        if (worst > kCloseOfTolerance * t) close.push_back(f);
    }
    constexpr size_t kGridPoints = grid_points(kCloseGrid);
    dev.resize(nv + 4 * nt + kGridPoints * close.size(), 0), at.resize(dev.size());
    parallel_for(close.size(), [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) {
            const auto& tri = m.triangles[close[c]];
            size_t k = nv + 4 * nt + kGridPoints * c;
            for_grid_points(m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]], kCloseGrid, [&](const glm::dvec3& p) {
                at[k] = p, dev[k] = deviation(p), ++k;
                return true;
            });
        }
    }, 16);
    for (size_t i = 0; i < dev.size(); ++i) {
        if (dev[i] > r.output_deviation) r.output_deviation = dev[i], r.output_where = at[i];
        if (dev[i] > t) r.failures.push_back(at[i]);
    }

    // Inside the solid: a component whose points all keep their distance to M near d never
    // crosses M, so it lies wholly inside or wholly outside; a few of its vertices decide.
    r.component_of = face_components(m, r.components);
    std::vector<std::vector<uint32_t>> probes(r.components);
    for (size_t f = 0; f < nt; ++f) {
        auto& p = probes[r.component_of[f]];
        if (p.size() < kInsideProbes) p.push_back(m.triangles[f][(p.size() % 3)]);
    }
    std::vector<uint8_t> inside(r.components, 0);
    parallel_for(r.components, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) {
            size_t votes = 0;
            for (uint32_t v : probes[c]) {
                const double w = winding_number(input, m.positions[v]);
                votes += o.complement ? w > -0.5 : w >= 0.5;
            }
            inside[c] = votes * 2 > probes[c].size();
        }
    }, 1);
    for (uint32_t c = 0; c < r.components; ++c)
        if (inside[c]) r.inside_components.push_back(c);

    // Reference side: every point of the true offset within t of the mesh.
    if (o.reference && !o.reference->empty() && nt == 0) {
        // Nothing where the offset is: every reference point is missing.
        r.reference_deviation = 4 * d, r.reference_where = o.reference->front();
        r.failures.insert(r.failures.end(), o.reference->begin(), o.reference->end());
    } else if (o.reference && !o.reference->empty()) {
        const TriangleTree out_grid(m);
        const auto& ref = *o.reference;
        std::vector<double> gap(ref.size(), 0);
        parallel_for(ref.size(), [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                // Within t is all that is asked (one triangle found ends the search); how far
                // only where it is not.
                if (out_grid.any_closer(ref[i], t)) continue;
                if (o.reference_normal && grid.any_closer(ref[i] + t * (*o.reference_normal)[i], d)) continue;
                double d2 = INFINITY;
                for (double reach = 4 * t; !std::isfinite(d2) && reach < 4 * d; reach *= 4)
                    d2 = out_grid.distance2_within(ref[i], reach);
                gap[i] = std::isfinite(d2) ? std::sqrt(d2) : 4 * d;
            }
        });
        for (size_t i = 0; i < ref.size(); ++i) {
            if (gap[i] > r.reference_deviation) r.reference_deviation = gap[i], r.reference_where = ref[i];
            if (gap[i] > t) r.failures.push_back(ref[i]);
        }
    }

    const auto pairs = crossing_pairs(m);
    r.crossing_pairs = pairs.size();
    for (const auto& [i, j] : pairs)
        for (uint32_t f : {i, j}) {
            const auto& tri = m.triangles[f];
            r.failures.push_back((m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0);
        }
    return r;
}

Mesh without_components(const Mesh& m, const std::vector<uint32_t>& component_of, const std::vector<uint32_t>& drop)
{
    Mesh out;
    out.positions = m.positions;
    for (size_t f = 0; f < m.triangles.size(); ++f)
        if (!std::binary_search(drop.begin(), drop.end(), component_of[f])) out.triangles.push_back(m.triangles[f]);
    weld_unreferenced(out);
    return out;
}

} // namespace meshoffset
