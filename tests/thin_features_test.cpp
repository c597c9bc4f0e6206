// Features of the offset that the input's curvature does not announce (issue "every offset
// within its tolerance"): a hole of radius a little above d offsets to a narrow tube; two
// bodies whose offsets pass at a narrow gap; a knotted tube whose strands' offsets meet.
// Each offset must come out closed, within t (by the independent evaluator), free of crossing
// triangles, and be reported as checked.

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "check/evaluate.h"
#include "geom/point_triangle.h"
#include "pipeline.h"
#include "shapes.h"

using namespace meshoffset;

namespace {

//! \param eval_spacing the evaluator's sample spacing (0: its default, 2.5e-3 of the diagonal)
void expect_good_offset(const Mesh& in, double d, double t, size_t components, double eval_spacing = 0)
{
    const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    EXPECT_TRUE(r.stats.checked);
    EXPECT_LE(r.stats.check_deviation, t);
    const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .spacing = eval_spacing, .tolerance = t});
    EXPECT_EQ(e.boundary_edges, 0u);
    EXPECT_EQ(e.nonmanifold_edges, 0u);
    EXPECT_EQ(e.self_intersections, 0u);
    EXPECT_EQ(e.components, components);
    EXPECT_GT(e.volume, 0);
    EXPECT_LE(e.hausdorff(), t) << e.json();
    // The check measures the output side as the evaluator does (dense samples there, test
    // points of every triangle here): the two agree to a fraction of t.
    EXPECT_NEAR(r.stats.check_output_deviation, e.out_to_true, 0.25 * t) << e.json();
}

class HoleJustWiderThanD : public ::testing::TestWithParam<double> {};

TEST_P(HoleJustWiderThanD, OffsetsToATubeWithinTolerance)
{
    // A ring (a plate with a round hole of radius R = 0.2) offset by d = R / (1 + e): the hole
    // becomes a tube of radius about e d through the offset.
    const double e = GetParam();
    const Mesh in = shapes::washer(0.5, 0.2, 0.3, 64);
    const double d = 0.2 / (1 + e), t = 1e-3 * bounding_box(in).diagonal();
    expect_good_offset(in, d, t, 1);
}

INSTANTIATE_TEST_SUITE_P(Relative, HoleJustWiderThanD, ::testing::Values(0.5, 0.1, 0.02, 0.005));

TEST(HoleNarrowerThanD, ConeTipOfTheDimpleWithinToleranceWithoutARefinementRound)
{
    // d = R / 0.72 closes a 24-gon hole over: on each face the offsets of the rim edges dip to a
    // cone's tip on the axis, where 24 sheets meet (cheese at 5 %). Without a point at the tip
    // the mesh cuts it off by 1.5-1.9 t, and neither the check's samples nor the evaluator's hit
    // the tip itself; refining the part's spacing (a repair round) does not put a point there.
    const double R = 0.03, d = R / 0.72, t = 8e-4;
    const Mesh in = shapes::washer(0.5, R, 0.2, 24);
    const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    EXPECT_EQ(r.stats.repair_rounds, 0u);
    const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .tolerance = t});
    EXPECT_EQ(e.boundary_edges, 0u);
    EXPECT_EQ(e.self_intersections, 0u);
    EXPECT_LE(e.hausdorff(), t) << e.json();
    EXPECT_NEAR(r.stats.check_output_deviation, e.out_to_true, 0.25 * t) << e.json();
    // The tips themselves, which the evaluator's samples need not hit: within t of the mesh.
    // The rim edges are at the apothem from the axis.
    const double a = R * std::cos(std::numbers::pi / 24), h = std::sqrt(d * d - a * a);
    for (const glm::dvec3 tip : {glm::dvec3(0, 0, 0.2 + h), glm::dvec3(0, 0, -h)}) {
        double nearest2 = INFINITY;
        for (const auto& f : r.mesh.triangles)
            nearest2 = std::min(nearest2, closest_point_on_triangle(tip, r.mesh.positions[f[0]], r.mesh.positions[f[1]],
                                                                    r.mesh.positions[f[2]]).distance2);
        EXPECT_LE(std::sqrt(nearest2), t) << "tip " << tip.z;
    }
}

//! Two parallel 48-gon prisms, vertex facing vertex, whose offsets by d pass at \p gap.
Mesh two_cylinders(double radius, double d, double gap)
{
    const Mesh one = shapes::cylinder(48, radius, 1.0);
    Mesh m = one;
    const double axis = 2 * (radius + d) + gap;
    const uint32_t base = uint32_t(m.positions.size());
    for (const auto& p : one.positions) m.positions.push_back(p + glm::dvec3(axis, 0, 0));
    for (auto t : one.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    return m;
}

class OffsetsPassAtAGap : public ::testing::TestWithParam<double> {};

TEST_P(OffsetsPassAtAGap, BothBodiesStaySeparateOrCloseWithinTolerance)
{
    const double radius = 0.3, d = 0.1;
    const double t = 1e-3 * bounding_box(two_cylinders(radius, d, 0)).diagonal();
    const double gap = GetParam() * t;
    // A gap narrower than t may be closed over (within t either way); wider ones stay open.
    const Mesh in = two_cylinders(radius, d, gap);
    const OffsetResult r = offset_mesh(in, {.distance = d, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    const EvalResult e = evaluate_offset(in, r.mesh, {.distance = d, .tolerance = t});
    EXPECT_EQ(e.boundary_edges, 0u);
    EXPECT_EQ(e.self_intersections, 0u);
    EXPECT_LE(e.hausdorff(), t) << e.json();
    if (GetParam() >= 1) {
        EXPECT_EQ(e.components, 2u) << "a gap of " << GetParam() << " t was bridged";
    }
}

INSTANTIATE_TEST_SUITE_P(OfTolerance, OffsetsPassAtAGap, ::testing::Values(0.5, 2.0, 10.0));

class KnottedTube : public ::testing::TestWithParam<double> {};

TEST_P(KnottedTube, StrandsMeetAtSharpCreasesWithoutCrossings)
{
    // At twice the default tolerance, and the evaluator at twice its spacing: the crease
    // searches along the strands' meeting curves make the defaults cost two minutes here
    // (bench/results/check.md has the knot at the defaults).
    const Mesh in = shapes::torus_knot();
    const double diag = bounding_box(in).diagonal();
    expect_good_offset(in, GetParam() * diag, 2e-3 * diag, 1, 5e-3 * diag);
}

INSTANTIATE_TEST_SUITE_P(OfDiagonal, KnottedTube, ::testing::Values(0.05, 0.10));

} // namespace
