// The whole offset on every test shape at d = 5% of the diagonal and the default tolerance
// (1e-3 of the diagonal): closed, 2-manifold, outward, no self-intersection, the expected
// components and genus, Hausdorff and crease error within the tolerance.

#include <cmath>
#include <algorithm>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "check/evaluate.h"
#include "geom/winding.h"
#include "pipeline.h"
#include "shapes.h"
#include "input/validate_mesh.h"

using namespace meshoffset;

namespace {

struct Case {
    const char* shape;
    size_t components;
    long genus;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.shape; }

OffsetOptions options_for(const Mesh& m)
{
    const double diag = bounding_box(m).diagonal();
    return {.distance = 0.05 * diag, .tolerance = 1e-3 * diag, .seed = 1};
}

class PipelineShape : public ::testing::TestWithParam<Case> {};

TEST_P(PipelineShape, ClosedManifoldAndWithinTolerance)
{
    const Case c = GetParam();
    const Mesh in = shapes::by_name(c.shape);
    const OffsetOptions o = options_for(in);
    const OffsetResult r = offset_mesh(in, o);
    ASSERT_TRUE(r.ok()) << r.stats.json();
    const EvalResult e = evaluate_offset(in, r.mesh, {.distance = o.distance});
    EXPECT_EQ(e.boundary_edges, 0u);
    EXPECT_EQ(e.nonmanifold_edges, 0u);
    EXPECT_EQ(e.nonmanifold_vertices, 0u);
    EXPECT_EQ(e.inconsistent_edges, 0u);
    EXPECT_GT(e.volume, 0);
    EXPECT_EQ(e.self_intersections, 0u);
    EXPECT_EQ(e.components, c.components);
    EXPECT_EQ(e.genus, c.genus);
    EXPECT_LE(e.hausdorff(), o.tolerance) << e.json();
    EXPECT_LE(e.crease_error, o.tolerance) << e.json();
}

// two-cubes: the gap (0.15) is below 2d, so the offsets merge into one body.
INSTANTIATE_TEST_SUITE_P(Shapes, PipelineShape,
                         ::testing::Values(Case{"cube", 1, 0}, Case{"l-block", 1, 0}, Case{"staircase", 1, 0},
                                           Case{"slot", 1, 0}, Case{"slot-narrow", 1, 0}, Case{"two-cubes", 1, 0},
                                           Case{"box-with-cavity", 2, 0}, Case{"box-with-hole", 1, 1},
                                           Case{"cylinder", 1, 0}, Case{"icosphere", 1, 0}, Case{"torus", 1, 1},
                                           Case{"washer", 1, 1},
                                           Case{"cube-fans", 1, 0}, Case{"cube-nonuniform", 1, 0}),
                         [](const auto& param_info) {
                             std::string n = param_info.param.shape;
                             for (auto& ch : n) if (ch == '-') ch = '_';
                             return n;
                         });

TEST(Pipeline, CubeVolumeMatchesSteiner)
{
    // Unit cube offset by r: 1 + 6r + 3 pi r^2 + 4/3 pi r^3. The mesh is inscribed in the
    // curved parts, so it may fall short by about the tolerance times the area.
    const double r = 0.1, pi = std::numbers::pi;
    const OffsetResult res = offset_mesh(shapes::cube(), {.distance = r, .tolerance = 1e-3});
    const double exact = 1 + 6 * r + 3 * pi * r * r + 4.0 / 3.0 * pi * r * r * r;
    const double area = 6 + 6 * pi * r + 4 * pi * r * r;
    const double v = validate_mesh(res.mesh).signed_volume;
    EXPECT_LE(v, exact + 1e-3 * area * 0.01);
    EXPECT_GE(v, exact - 1e-3 * area);
}

TEST(Pipeline, SameCreasePointsHoweverTheWorkIsSplit)
{
    // The inner side of a tessellated torus has a crease of the offset at every concave edge:
    // thousands of crease searches, split into chunks that differ between thread counts (and
    // from run to run). A search that carried state from one seed to the next (which triangle
    // made the last point invalid) gave other, equally valid, crease points: homer at 1 % was
    // written differently by two runs.
    const Mesh in = shapes::torus(0.5, 0.2, 96, 48);
    const OffsetOptions o{.distance = 0.05, .tolerance = 1e-3, .seed = 1, .check = false};
    CloudResult one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = make_offset_cloud(in, o);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = make_offset_cloud(in, o);
    }
    EXPECT_GT(one.stats.crease_bisections, 1000u);
    ASSERT_EQ(one.cloud.size(), two.cloud.size());
    EXPECT_TRUE(one.cloud.position == two.cloud.position);
}

TEST(Pipeline, SheetsTrimmedBlockByBlockGiveWhatTheWholeCloudGives)
{
    // Without a prefilter the sheets are made and trimmed in blocks of 2^19 points and only the
    // points that are not deep are kept; a prefilter (here one that fails) needs the whole
    // cloud at once. The trim's groups of 16 must run across the blocks' ends as in one pass.
    const Mesh in = shapes::torus(0.5, 0.2, 96, 48);
    const OffsetOptions o{.distance = 0.05, .tolerance = 1e-3, .seed = 1};
    Hooks whole;
    whole.prefilter = [](const OffsetCloud&, const PrefilterRequest&) {
        PrefilterOutcome none;
        none.error = "no prefilter here";
        return none;
    };
    const CloudResult blocks = make_offset_cloud(in, o), one = make_offset_cloud(in, o, whole);
    EXPECT_GT(blocks.stats.dense_points, size_t(1) << 19); // two blocks at least
    EXPECT_EQ(blocks.stats.dense_points, one.stats.dense_points);
    EXPECT_EQ(blocks.stats.repeat_points, one.stats.repeat_points);
    EXPECT_EQ(blocks.stats.valid_points, one.stats.valid_points);
    EXPECT_EQ(blocks.stats.near_points, one.stats.near_points);
    EXPECT_EQ(blocks.stats.crease_bisections, one.stats.crease_bisections);
    EXPECT_TRUE(blocks.cloud.position == one.cloud.position);
    EXPECT_TRUE(blocks.cloud.normal == one.cloud.normal);
    EXPECT_TRUE(blocks.reference == one.reference);
}

TEST(Pipeline, SameOutputForOneAndTwoThreads)
{
    const Mesh in = shapes::staircase();
    const OffsetOptions o = options_for(in);
    OffsetResult one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = offset_mesh(in, o);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = offset_mesh(in, o);
    }
    ASSERT_EQ(one.mesh.positions.size(), two.mesh.positions.size());
    EXPECT_TRUE(one.mesh.positions == two.mesh.positions);
    EXPECT_TRUE(one.mesh.triangles == two.mesh.triangles);
    // And the seed matters: another seed gives another (equally valid) sampling.
    OffsetOptions o2 = o;
    o2.seed = 2;
    EXPECT_FALSE(offset_mesh(in, o2).mesh.positions == one.mesh.positions);
}

} // namespace

namespace {

TEST(Pipeline, ConcaveBendTighterThanDKeepsTheTolerance)
{
    // A 64-gon hole of radius 0.2 offset by d = R / 1.2: the offset of the hole and of its rim
    // bends with radius R - d = d / 5. At the global spacing this measured 2.7 t.
    const Mesh in = shapes::washer(0.5, 0.2, 0.3, 64);
    const double d = 0.2 * std::cos(std::numbers::pi / 64) / 1.2, t = 1e-3;
    const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    EXPECT_GT(r.stats.refined_faces, 0u);
    const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .tolerance = t});
    EXPECT_LE(e.hausdorff(), t) << e.json();
    EXPECT_EQ(e.genus, 1);
}

} // namespace

namespace {

TEST(Pipeline, SlotOfExactlyTwoDIsFilledWithoutGap)
{
    // Paper Fig. 6. The two walls' sheets coincide on the mid-plane, which is inside the
    // Minkowski sum (the solid is on both sides of it), so the offset closes over the slot:
    // one watertight surface with no double wall inside the slot.
    // Three seeds: the corner where the two folds meet (x = 0.5, y = 1, z = 0.8) is left with
    // a handle, or the mid-plane with a wall, by some samplings (the build before crease points
    // were thinned: seeds 2 and 7 of 8 with genus 1, seed 6 14.7 t off).
    const Mesh in = shapes::slot_block(0.2);
    const double d = 0.1, t = 1e-3 * bounding_box(in).diagonal();
    for (const uint64_t seed : {1, 2, 3}) {
        SCOPED_TRACE(seed);
        const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t, .seed = seed});
        ASSERT_TRUE(r.ok()) << r.stats.json();
        const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .tolerance = t});
        EXPECT_EQ(e.self_intersections, 0u);
        EXPECT_EQ(e.components, 1u);
        EXPECT_EQ(e.genus, 0);
        EXPECT_LE(e.crease_error, t) << e.json();
        // The rim cylinders touch along x = 0.5, z = 0.8 (and the end faces' edge cylinders along
        // x = 0.5, y = 0 and 1): a fold whose two sheets must share one row of crease points. Two
        // rows a hair apart, as when the fold's crease points took one sheet's normal each, needed
        // a sliver between every pair of them (68 of them along the top line) and left the cusps
        // out by 1.3 t.
        EXPECT_LE(e.hausdorff(), t) << e.json();
        EXPECT_LE(e.slivers, 10u) << e.json();
        // The slot is closed over: the output encloses the slot's mid-plane, so the segment from
        // deep in the slot straight up leaves the output solid exactly once (odd crossings).
        const glm::dvec3 from(0.5031, 0.5017, 0.55), dir(0, 0, 1); // off the mid-plane, where edges run
        int crossings = 0;
        for (const auto& tri : r.mesh.triangles) {
            const glm::dvec3 a = r.mesh.positions[tri[0]], b = r.mesh.positions[tri[1]], c = r.mesh.positions[tri[2]];
            const glm::dvec3 n = glm::cross(b - a, c - a);
            const double den = glm::dot(n, dir);
            if (den == 0) continue;
            const double s = glm::dot(n, a - from) / den;
            if (s <= 0) continue;
            const glm::dvec3 x = from + s * dir;
            const double w0 = glm::dot(glm::cross(b - a, x - a), n), w1 = glm::dot(glm::cross(c - b, x - b), n),
                         w2 = glm::dot(glm::cross(a - c, x - c), n);
            crossings += (w0 >= 0 && w1 >= 0 && w2 >= 0) ? 1 : 0;
        }
        EXPECT_EQ(crossings % 2, 1);
    }
}

TEST(Pipeline, SlotOfExactlyTwoDIsNeverPassedWithAWallInside)
{
    // Some samplings leave a wall on the slot's mid-plane (seed 6: genus 1, 14.7 t off by eval),
    // every point of it at d from M. Such a mesh must be refused, not written as passing.
    const Mesh in = shapes::slot_block(0.2);
    const double d = 0.1, t = 1e-3 * bounding_box(in).diagonal();
    for (const uint64_t seed : {4, 5, 6, 7, 8}) {
        SCOPED_TRACE(seed);
        const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t, .seed = seed});
        if (!r.ok()) continue;
        const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .tolerance = t});
        EXPECT_EQ(e.genus, 0);
        EXPECT_LE(e.hausdorff(), t) << e.json();
    }
}

TEST(Pipeline, SlotAHairWiderThanTwoDKeepsItsSlit)
{
    // d just below half the width leaves a slit of 2e-3, 2e-4 and 2e-5 (t = 1.6e-3, spacing
    // 0.012): its walls lie far inside the ball's cap, its floor is a strip between two crease
    // lines narrower than any ball triangle, and at its mouth the end faces' edge cylinders
    // leave a groove that triangles at 87 degrees to their vertices once bridged. Three seeds
    // each: what says it is fine is closed, within t, of genus 0, with no crossing. The strip
    // of the 2e-5 slit is closed by hole patching, and where the ball left the slit's mouth
    // joined to it, the loop is not thin and stays open: the result is refused (exit 9), in 2
    // of 24 runs measured (4 widths, 6 seeds), seeds 4 and 6 with d = 0.09999. A seed passes by luck
    // here, in either direction (the build before thinned crease points: 3 of those 24 wrong, one
    // 14.7 t off and passed), so seeds are counted rather than one chosen.
    const Mesh in = shapes::slot_block(0.2);
    const double t = 1e-3 * bounding_box(in).diagonal();
    int refused = 0;
    for (const double d : {0.099, 0.0999, 0.09999})
        for (const uint64_t seed : {1, 2, 3}) {
            const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t, .seed = seed});
            if (!r.ok()) {
                ++refused;
                continue;
            }
            const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .tolerance = t});
            EXPECT_EQ(e.self_intersections, 0u) << d << " seed " << seed;
            EXPECT_EQ(e.components, 1u) << d << " seed " << seed;
            EXPECT_EQ(e.genus, 0) << d << " seed " << seed;
            EXPECT_LE(e.hausdorff(), t) << d << " seed " << seed << " " << e.json();
            EXPECT_LE(e.crease_error, t) << d << " seed " << seed << " " << e.json();
        }
    EXPECT_LE(refused, 1);
}

TEST(Pipeline, SlitNarrowerThanTheTrimSlackLeavesNoPointInsideTheSolid)
{
    // A slit of width 1.5e-4 cut 0.5 deep, with t = 0.02: each wall's sheet crosses the other
    // wall within the trim slack (t/100 = 2e-4) and runs d deep into the other prong, where its
    // points are valid by distance (d - 1.5e-4 from M) but inside the solid. The slit is wider
    // than the solid's probe in front of each face (1e-4 of its longest edge), so every face is
    // on the boundary and only a per-point test finds them; before it, they made a shell inside
    // the solid, the check dropped it and failed on its missing reference points (cheburashka.obj
    // at 1 %: 40 t). The slit is thinner than t, so the offset is the block's.
    const Mesh in = shapes::slot_block(1.5e-4);
    const double d = 0.1, t = 0.02;
    const CloudResult c = make_offset_cloud(in, {.distance = d, .tolerance = t});
    EXPECT_GT(c.stats.inside_points, 0u) << c.stats.json();
    for (const auto* pts : {&c.cloud.position, &c.reference}) {
        size_t inside = 0;
        for (const auto& p : *pts) inside += winding_number(in, p) >= 0.5;
        EXPECT_EQ(inside, 0u);
    }
    const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    EXPECT_EQ(r.stats.inside_shells_dropped, 0u);
    EXPECT_EQ(r.stats.components, 1u);
    const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .tolerance = t});
    EXPECT_LE(e.hausdorff(), t) << e.json();
    EXPECT_EQ(e.self_intersections, 0u);
}

TEST(Pipeline, NarrowerSlotMergesWithCreasePointsAlongTheMeetingLine)
{
    // Width 0.19 < 2d: the rim cylinders (radius d about x = 0.4 and x = 0.59 at z = 0.8) meet
    // at x = 0.495, z = 0.8 + sqrt(d^2 - 0.095^2), all along y.
    const Mesh in = shapes::slot_block(0.19);
    const double d = 0.1, t = 1e-3;
    const CloudResult c = make_offset_cloud(in, {.distance = d, .tolerance = t});
    const double z = 0.8 + std::sqrt(d * d - 0.095 * 0.095);
    std::vector<double> ys;
    for (size_t i = 0; i < c.cloud.size(); ++i) {
        const glm::dvec3 p = c.cloud.position[i];
        if (c.cloud.is_crease[i] && std::abs(p.x - 0.495) < t && std::abs(p.z - z) < t) ys.push_back(p.y);
    }
    ASSERT_GT(ys.size(), 10u);
    std::sort(ys.begin(), ys.end());
    EXPECT_LT(ys.front(), c.stats.spacing);
    EXPECT_GT(ys.back(), 1 - c.stats.spacing);
    for (size_t i = 1; i < ys.size(); ++i) EXPECT_LE(ys[i] - ys[i - 1], c.stats.spacing);
}

//! A unit block whose top is two faces falling to a valley along y at x = 0.5, z = 1, each
//! tilted by half of \p turn: at the valley the surface turns by `turn`, and so does the
//! offset's crease above it, at z = 1 + d / cos(turn / 2).
Mesh valley_block(double turn)
{
    const double h = 0.5 * std::tan(0.5 * turn);
    const glm::dvec2 profile[5] = {{0, 0}, {1, 0}, {1, 1 + h}, {0.5, 1}, {0, 1 + h}}; // (x, z), counter-clockwise
    Mesh m;
    for (int y = 0; y < 2; ++y)
        for (const glm::dvec2& p : profile) m.positions.push_back({p.x, double(y), p.y});
    for (uint32_t k = 0; k < 5; ++k) {
        const uint32_t j = (k + 1) % 5;
        m.triangles.push_back({k, k + 5, j + 5});
        m.triangles.push_back({k, j + 5, j});
    }
    for (const uint32_t k : {4u, 0u, 1u}) {
        const uint32_t j = k == 4 ? 0 : k + 1; // fans from the valley vertex 3
        m.triangles.push_back({3, k, j});
        m.triangles.push_back({8, j + 5, k + 5});
    }
    return m;
}

TEST(Pipeline, AShallowCreaseIsMeshedStraightAcrossAndASharpOneKeepsItsPoints)
{
    const double d = 0.1, t = 1e-3;
    auto valley_points = [&](const CloudResult& c, double turn) {
        const double z = 1 + d / std::cos(0.5 * turn);
        std::vector<double> ys;
        for (size_t i = 0; i < c.cloud.size(); ++i) {
            const glm::dvec3 p = c.cloud.position[i];
            if (c.cloud.is_crease[i] && std::abs(p.x - 0.5) < t && std::abs(p.z - z) < t) ys.push_back(p.y);
        }
        std::sort(ys.begin(), ys.end());
        return ys;
    };
    {
        // 2.6 degrees, above the 2 at which sheets count as one (kMinCreaseAngle), so the
        // evaluation measures the crease; a chord across it of 3 r is within 3 r * turn / 4.
        const double turn = 0.045;
        const Mesh in = valley_block(turn);
        const CloudResult c = make_offset_cloud(in, {.distance = d, .tolerance = t});
        EXPECT_GT(c.stats.shallow_seeds, 100u);
        // Away from its ends, where the end faces' rim cylinders meet it.
        for (const double y : valley_points(c, turn)) EXPECT_TRUE(y < 0.1 || y > 0.9) << y;
        const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t});
        ASSERT_TRUE(r.ok()) << r.stats.json();
        const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d});
        EXPECT_GT(e.crease_samples, 100u);
        EXPECT_LE(e.crease_error, 0.75 * r.stats.spacing * turn) << e.json();
        EXPECT_LE(e.hausdorff(), t) << e.json();
        EXPECT_EQ(e.self_intersections, 0u);
    }
    {
        const double turn = 0.4;
        const CloudResult c = make_offset_cloud(valley_block(turn), {.distance = d, .tolerance = t});
        const std::vector<double> ys = valley_points(c, turn);
        ASSERT_GT(ys.size(), 10u);
        EXPECT_LT(ys.front(), c.stats.spacing);
        EXPECT_GT(ys.back(), 1 - c.stats.spacing);
        for (size_t i = 1; i < ys.size(); ++i) EXPECT_LE(ys[i] - ys[i - 1], c.stats.spacing);
    }
}

} // namespace

TEST(Evaluate, FindsASurfaceInsideTheSolidWhereItsDistanceToMIsNearD)
{
    // Two cubes 0.15 apart at d = 0.075 + 2e-4: the offsets overlap by 4e-4 and the gap is
    // filled. A membrane in the middle of the gap is only 2e-4 closer to M than d, so
    // |dist(p, M) - d| calls it accurate, yet it lies deep inside the offset solid, about 0.3
    // from the true surface: the reference samples must catch it. (An output hole patch
    // bridging a tunnel of elephant's offset was such a surface.)
    const Mesh in = shapes::two_cubes(0.15);
    const double d = 0.075 + 2e-4;
    Mesh membrane;
    const double x0 = 1.075 - 1e-4, x1 = 1.075 + 1e-4;
    for (double x : {x0, x1})
        for (double y : {0.25, 0.75})
            for (double z : {0.25, 0.75}) membrane.positions.push_back({x, y, z});
    // A thin closed box: vertex index = 4 ix + 2 iy + iz.
    membrane.triangles = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                          {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
    ASSERT_EQ(validate_mesh(membrane).boundary_edges, 0u);
    const EvalResult e = evaluate_offset(in, membrane, {.distance = d});
    EXPECT_GT(e.out_to_true, 0.05) << e.json();
    EXPECT_GT(e.worst_output.y, 0.25 - 1e-9);
    EXPECT_LT(e.worst_output.y, 0.75 + 1e-9);
}
