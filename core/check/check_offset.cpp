#include "check/check_offset.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "check/crossing_pairs.h"
#include "error.h"
#include "geom/meeting.h"
#include "geom/triangle_samples.h"
#include "geom/winding.h"
#include "index/point_grid.h"
#include "types/topology.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// A component is judged by the winding number at this many of its vertices; they must agree.
constexpr size_t kInsideProbes = 3;
// A triangle with a test point off by more than this fraction of t is sampled again on a
// barycentric grid of this many steps a side. Where the deviation over a triangle is a
// quadratic that vanishes at its corners (a chord of a smooth sheet), its largest value is at
// most 16/15 of the largest at the edge midpoints and centroid (an isosceles triangle with its
// circumcentre inside, in the limit; definite quadratics map to this case affinely, indefinite
// ones peak on an edge). Across a crease it is a tent: the lesser of two affine functions, one
// vanishing at the corner on one sheet, the other at the two on the other; its peak is at most
// twice the larger of its values at the edge midpoints (spot inward by 5 %: 0.83 t by a dense
// grid, 0.51 t at the test points, a crease 13 % along an edge). A grid of 12 steps a side is
// within 0.917 of a tent's peak (the ridge between two rows next to a corner).
// On an inward offset, below that, a triangle with a test point off by more than
// kScreenOfTolerance t gets a grid of kScreenGrid steps first, and the finer one where that grid
// finds more than t/2: there a triangle's peak was up to 3.7x its test points' (cat_01 at 5 %).
constexpr double kCloseOfTolerance = 0.5;
constexpr int kCloseGrid = 12;
constexpr double kScreenOfTolerance = 0.3;
constexpr int kScreenGrid = 6;
constexpr int kLocalSteps = 3;

//! Lower bounds of how far the given points lie from the offset's surface: their distance to
//! the nearest reference point, less how far a point of it may be from the nearest one.
std::vector<double> off_by_at_least(const PointGrid& reference, const std::vector<glm::dvec3>& points, double gap,
                                    double d)
{
    std::vector<double> off(points.size(), 0);
    parallel_for(points.size(), [&](size_t b, size_t e) {
        for (size_t k = b; k < e; ++k) off[k] = std::max(0.0, reference.nearest_within(points[k], 4 * d) - gap);
    }, 16);
    return off;
}

//! Output side: |dist(p, M) - d| at the test points of every triangle; the largest and the
//! failures into r. Test points within t of d that lie between facing walls (gather > 0) go
//! into \p interior with their deviation, for the reference points to bound.
struct Interior {
    std::vector<glm::dvec3> at;
    std::vector<double> deviation;
};
void output_side(const TriangleTree& grid, const Mesh& m, double d, double t, double gather, bool screen_all,
                 CheckResult& r, Interior& interior)
{
    const size_t nv = m.positions.size(), nt = m.triangles.size();
    const double cos_facing = std::cos(kMinCreaseAngle);
    std::vector<double> dev(nv + 4 * nt, 0);
    std::vector<glm::dvec3> at(nv + 4 * nt);
    std::vector<uint8_t> between(nv + 4 * nt, 0);
    // |dist(p, M) - d| of the points at[k] for the n slots k of \p slot, a few near one
    // another at a time (one pass down the tree for all of them).
    auto deviations = [&](const size_t* slot, size_t n) {
        constexpr int kGroup = TriangleTree::kGroup;
        for (size_t first = 0; first < n; first += kGroup) {
            const int g = int(std::min<size_t>(kGroup, n - first));
            glm::dvec3 p[kGroup];
            double d2[kGroup];
            uint8_t opposed[kGroup];
            for (int i = 0; i < g; ++i) p[i] = at[slot[first + i]];
            grid.distance2_and_facing_group(p, g, d + 2 * t, gather > 0 ? d + gather : 0, cos_facing, d2, opposed);
            for (int i = 0; i < g; ++i) {
                const size_t k = slot[first + i];
                if (!std::isfinite(d2[i])) d2[i] = grid.distance2_within(p[i], 2 * d);
                if (!std::isfinite(d2[i])) {
                    dev[k] = d;
                    continue;
                }
                const double excess = std::sqrt(d2[i]) - d;
                between[k] = opposed[i] && excess >= -t;
                dev[k] = std::abs(excess);
            }
        }
    };
    // Each vertex once, with the first triangle that has it; each edge midpoint once, from the
    // triangle that runs the edge from its lower index (both do where a mesh is inconsistent,
    // which only repeats work). A triangle's points go down the tree together.
    std::vector<uint32_t> owner(nv, UINT32_MAX);
    for (uint32_t f = nt; f-- > 0;)
        for (uint32_t v : m.triangles[f]) owner[v] = f;
    for (size_t v = 0; v < nv; ++v) at[v] = m.positions[v];
    parallel_for(nt, [&](size_t b, size_t e) {
        size_t slot[TriangleTree::kGroup + 7];
        size_t n = 0;
        for (size_t f = b; f < e; ++f) {
            const auto& tri = m.triangles[f];
            const size_t base = nv + 4 * f;
            at[base] = (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0, slot[n++] = base;
            for (int k = 0; k < 3; ++k) {
                const uint32_t a = tri[k], c = tri[(k + 1) % 3];
                if (owner[a] == f) slot[n++] = a;
                if (a > c) continue;
                at[base + 1 + k] = 0.5 * (m.positions[a] + m.positions[c]), slot[n++] = base + 1 + k;
            }
            if (n >= size_t(TriangleTree::kGroup) || f + 1 == e) deviations(slot, n), n = 0;
        }
    }, 16);
    std::vector<size_t> lone; // vertices of no triangle (a mesh that was not welded)
    for (size_t v = 0; v < nv; ++v)
        if (owner[v] == UINT32_MAX) lone.push_back(v);
    deviations(lone.data(), lone.size());
    // Between its test points a triangle may stray further (cheburashka at 2 %: 0.99 t at them,
    // 1.08 t inside for eval's dense samples). Where one comes near t, finer grids decide.
    std::vector<uint32_t> screen, close;
    for (uint32_t f = 0; f < nt; ++f) {
        const size_t base = nv + 4 * f;
        double worst = std::max({dev[base], dev[base + 1], dev[base + 2], dev[base + 3]});
        for (uint32_t v : m.triangles[f]) worst = std::max(worst, dev[v]);
        if (worst > kCloseOfTolerance * t) close.push_back(f);
        else if (screen_all && worst > kScreenOfTolerance * t) screen.push_back(f);
    }
    // Grids of `steps` on the given triangles, appended; per triangle where its worst point is
    // (in dev) and that point's barycentric step (i towards b, j towards c).
    struct Worst {
        size_t at;
        int i, j;
    };
    auto grids = [&](const std::vector<uint32_t>& tris, int steps) {
        const size_t per = grid_points(steps), first = dev.size();
        dev.resize(first + per * tris.size(), 0), at.resize(dev.size()), between.resize(dev.size(), 0);
        std::vector<Worst> worst(tris.size());
        parallel_for(tris.size(), [&](size_t b, size_t e) {
            std::vector<size_t> slots(per);
            std::vector<std::pair<int, int>> steps_of(per);
            for (size_t c = b; c < e; ++c) {
                const auto& tri = m.triangles[tris[c]];
                const size_t k0 = first + per * c;
                size_t k = k0;
                for_grid_points(m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]], steps,
                                [&](const glm::dvec3& p, int i, int j) {
                                    at[k] = p, slots[k - k0] = k, steps_of[k - k0] = {i, j};
                                    ++k;
                                    return true;
                                });
                deviations(slots.data(), per);
                Worst w{k0, 0, 0};
                for (size_t q = 0; q < per; ++q)
                    if (dev[k0 + q] > dev[w.at]) w = {k0 + q, steps_of[q].first, steps_of[q].second};
                worst[c] = w;
            }
        }, 16);
        return worst;
    };
    const size_t first_grid = dev.size();
    const std::vector<Worst> screened = grids(screen, kScreenGrid);
    for (size_t c = 0; c < screen.size(); ++c)
        if (dev[screened[c].at] > kCloseOfTolerance * t) close.push_back(screen[c]);
    const std::vector<Worst> fine = grids(close, kCloseGrid);
    // Around the fine grid's worst point, kLocalSteps steps to each of its rows' spacing: a
    // peak sharper than the grid (cat_01 inward by 5 %: 1.03 t by a grid of 30, below t on the
    // grid of 12, 0.45 t at the test points) is found there.
    constexpr int kSide = 2 * kLocalSteps + 1;
    const size_t first_local = dev.size();
    dev.resize(first_local + size_t(kSide * kSide) * close.size(), 0), at.resize(dev.size()), between.resize(dev.size(), 0);
    parallel_for(close.size(), [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) {
            const glm::dvec3 A = m.positions[m.triangles[close[c]][0]], B = m.positions[m.triangles[close[c]][1]],
                             C = m.positions[m.triangles[close[c]][2]];
            size_t k = first_local + size_t(kSide * kSide) * c, slots[kSide * kSide], n = 0;
            for (int a = -kLocalSteps; a <= kLocalSteps; ++a)
                for (int q = -kLocalSteps; q <= kLocalSteps; ++q, ++k) {
                    const double u = (fine[c].i + double(a) / kLocalSteps) / kCloseGrid;
                    const double v = (fine[c].j + double(q) / kLocalSteps) / kCloseGrid;
                    at[k] = at[fine[c].at];
                    if (u < 0 || v < 0 || u + v > 1) continue; // dev 0 at the worst grid point's place
                    at[k] = A + u * (B - A) + v * (C - A), slots[n++] = k;
                }
            deviations(slots, n);
        }
    }, 16);
    for (size_t i = 0; i < dev.size(); ++i) {
        if (between[i]) interior.at.push_back(at[i]), interior.deviation.push_back(dev[i]);
        if (dev[i] > r.output_deviation) r.output_deviation = dev[i], r.output_where = at[i];
        if (i < first_grid && dev[i] > t) r.failures.push_back(at[i]), r.off_output.push_back(at[i]);
    }
    // A triangle's grids count as one failure, at their worst point: the repair rounds go on
    // while the failures at least halve, and a grid would count up to 91 (the feeder body
    // inward by 1 %: 576 failures where there had been 104, and no second round).
    for (size_t c = 0; c < close.size(); ++c) {
        size_t w = fine[c].at;
        for (size_t k = first_local + size_t(kSide * kSide) * c; k < first_local + size_t(kSide * kSide) * (c + 1); ++k)
            if (dev[k] > dev[w]) w = k;
        if (dev[w] > t) r.failures.push_back(at[w]), r.off_output.push_back(at[w]);
    }
}

//! Inside the solid: a component whose points all keep their distance to M near d never
//! crosses M, so it lies wholly inside or wholly outside; a few of its vertices decide.
void inside_side(const Mesh& input, const Mesh& m, bool complement, CheckResult& r)
{
    r.component_of = face_components(m, r.components);
    std::vector<std::vector<uint32_t>> probes(r.components);
    for (size_t f = 0; f < m.triangles.size(); ++f) {
        auto& p = probes[r.component_of[f]];
        if (p.size() < kInsideProbes) p.push_back(m.triangles[f][(p.size() % 3)]);
    }
    std::vector<uint8_t> inside(r.components, 0);
    parallel_for(r.components, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) {
            size_t votes = 0;
            for (uint32_t v : probes[c]) {
                const double w = winding_number(input, m.positions[v]);
                votes += complement ? w > -0.5 : w >= 0.5;
            }
            inside[c] = votes * 2 > probes[c].size();
        }
    }, 1);
    for (uint32_t c = 0; c < r.components; ++c)
        if (inside[c]) r.inside_components.push_back(c);
}

//! The reference points farther than t from every triangle, by index: each against the
//! triangles that come within t of its cell (\p bins, grown by t), the one the point before
//! found first.
std::vector<uint32_t> far_points(const Mesh& m, const TriangleBins& bins, const std::vector<glm::dvec3>& points, double t)
{
    MO_ASSERT(bins.margin >= t);
    const size_t n = points.size(), cells = bins.cells();
    const auto &lo = bins.lo, &hi = bins.hi;
    const double t2 = t * t;
    std::vector<uint8_t> near(n, 0);
    // In the order given (sheet by sheet: a point is mostly beside the one before), each against
    // its cell's triangles, the one the point before found first.
    parallel_for(n, [&](size_t b, size_t e) {
        auto within_t = [&](const glm::dvec3& p, uint32_t f) {
            if (p.x < lo[f].x - t || p.y < lo[f].y - t || p.z < lo[f].z - t || p.x > hi[f].x + t || p.y > hi[f].y + t ||
                p.z > hi[f].z + t)
                return false;
            const auto& tri = m.triangles[f];
            return closest_point_on_triangle(p, m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]]).distance2 < t2;
        };
        uint32_t hit = UINT32_MAX;
        for (size_t k = b; k < e; ++k) {
            const glm::dvec3& p = points[k];
            if (hit != UINT32_MAX && within_t(p, hit)) {
                near[k] = 1;
                continue;
            }
            const size_t r = bins.run_at(p);
            if (r == cells) continue;
            // The cell's core entries (triangles whose own box touches it) are the likelier
            // hits: they come last in its run, so they are tried first.
            for (size_t at = bins.runs[r + 1]; at-- > bins.runs[r];) {
                const uint32_t f = uint32_t(bins.entries[at].second);
                if (f != hit && within_t(p, f)) {
                    near[k] = 1, hit = f;
                    break;
                }
            }
        }
    }, 256);
    std::vector<uint32_t> far;
    for (size_t k = 0; k < n; ++k)
        if (!near[k]) far.push_back(uint32_t(k));
    return far;
}

} // namespace

CheckResult check_offset(const Mesh& input, const TriangleTree& grid, const Mesh& m, const CheckOptions& o)
{
    CheckResult r;
    const double d = o.distance, t = o.tolerance;
    const size_t nt = m.triangles.size();
    const std::vector<glm::dvec3> none;
    const auto& ref = o.reference ? *o.reference : none;

    Interior interior;
    // Only inward (the complement's offset) has the deviation over a triangle been seen beyond
    // twice its test points' (outward at most 1.6x over every triangle of part at 1 %, rotor and
    // homer at 2 %, gears at 10 %); screening outward too cost the check 1.3-2x at 5 and 10 %.
    output_side(grid, m, d, t, ref.empty() ? 0 : o.gather, o.complement, r, interior);
    inside_side(input, m, o.complement, r);
    // One binning of the triangles for the reference side and the crossing pairs.
    const TriangleBins bins = bin_triangles(m, t);
    const auto pairs = crossing_pairs(m, &bins);
    std::vector<uint32_t> far;
    if (!ref.empty() && nt > 0) {
        far = far_points(m, bins, ref, t);
        // A test point inside the offset solid (a wall on a slot's mid-plane) keeps its distance
        // d to M; how far it is from the surface, the reference points bound from below.
        const std::vector<double> off =
            interior.at.empty() ? std::vector<double>{} : off_by_at_least(PointGrid(ref, bins.cell), interior.at, o.reference_gap, d);
        for (size_t k = 0; k < off.size(); ++k) {
            const double dev = interior.deviation[k];
            if (off[k] <= std::max(t, dev)) continue;
            ++r.interior_points;
            if (off[k] > r.output_deviation) r.output_deviation = off[k], r.output_where = interior.at[k];
            if (dev <= t) r.failures.push_back(interior.at[k]); // else it failed already
        }
    }

    // Reference side: every point of the true offset within t of the mesh.
    if (!ref.empty() && nt == 0) {
        // Nothing where the offset is: every reference point is missing.
        r.reference_deviation = 4 * d, r.reference_where = ref.front();
        r.failures.insert(r.failures.end(), ref.begin(), ref.end());
    } else if (!far.empty()) {
        // How far, where a point is not within t, and whether the offset solid comes back
        // within t in front of it (a slit or tube thinner than t, which may be closed).
        const TriangleTree out_grid(m);
        std::vector<double> gap(far.size(), 0);
        parallel_for(far.size(), [&](size_t b, size_t e) {
            for (size_t k = b; k < e; ++k) {
                const glm::dvec3& p = ref[far[k]];
                const bool corner = o.reference_corner && (*o.reference_corner)[far[k]];
                if (o.reference_normal && !corner && grid.any_closer(p + t * (*o.reference_normal)[far[k]], d)) continue;
                double d2 = INFINITY;
                for (double reach = 4 * t; !std::isfinite(d2) && reach < 4 * d; reach *= 4) d2 = out_grid.distance2_within(p, reach);
                gap[k] = std::isfinite(d2) ? std::sqrt(d2) : 4 * d;
            }
        }, 16);
        for (size_t k = 0; k < far.size(); ++k) {
            if (gap[k] > r.reference_deviation) r.reference_deviation = gap[k], r.reference_where = ref[far[k]];
            if (gap[k] > t) r.failures.push_back(ref[far[k]]), r.missed_reference.push_back(far[k]);
        }
    }

    r.crossing_pairs = pairs.size();
    for (const auto& [i, j] : pairs) r.crossing_faces.push_back(i), r.crossing_faces.push_back(j);
    std::sort(r.crossing_faces.begin(), r.crossing_faces.end());
    r.crossing_faces.erase(std::unique(r.crossing_faces.begin(), r.crossing_faces.end()), r.crossing_faces.end());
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
