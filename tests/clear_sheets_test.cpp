// The certificate that parts of a face's sheet are clear of the rest of the mesh (clear_sheets.h)
// against the exact trim, and its distance between triangles against closed forms and brute force.

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "cloud/clear_sheets.h"
#include "cloud/offset_sheets.h"
#include "cloud/sample_surface.h"
#include "cloud/trim_exact.h"
#include "geom/triangle_distance.h"
#include "index/triangle_tree.h"
#include "shapes.h"
#include "types/topology.h"

using namespace meshoffset;
using Tri = std::array<glm::dvec3, 3>;

TEST(TriangleDistance, ClosedFormCases)
{
    const Tri t{glm::dvec3(0, 0, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0)};
    // Parallel, one above the other: the height.
    EXPECT_NEAR(triangle_distance2(t, {glm::dvec3(0.1, 0.1, 0.5), glm::dvec3(0.3, 0.1, 0.5), glm::dvec3(0.1, 0.3, 0.5)}), 0.25, 1e-15);
    // A vertex pointing down at the face.
    EXPECT_NEAR(triangle_distance2(t, {glm::dvec3(0.2, 0.2, 0.3), glm::dvec3(0.2, 0.2, 2), glm::dvec3(1, 1, 2)}), 0.09, 1e-15);
    // Skew edges: x axis against the line y = -1 along z at x = 0.5, z in [-1, 1].
    EXPECT_NEAR(triangle_distance2(t, {glm::dvec3(0.5, -1, -1), glm::dvec3(0.5, -1, 1), glm::dvec3(0.5, -3, 0)}), 1, 1e-15);
    // Crossing through the interior, no corner or edge near: 0.
    EXPECT_EQ(triangle_distance2(t, {glm::dvec3(0.2, 0.2, -1), glm::dvec3(0.25, 0.2, 1), glm::dvec3(-5, -5, 0.1)}), 0.0);
    // Sharing an edge.
    EXPECT_EQ(triangle_distance2(t, {glm::dvec3(0, 0, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 1)}), 0.0);
    // Segments: parallel and overlapping at distance 2, and points.
    EXPECT_NEAR(segment_distance2({0, 0, 0}, {1, 0, 0}, {0.5, 2, 0}, {3, 2, 0}), 4, 1e-15);
    EXPECT_NEAR(segment_distance2({0, 0, 0}, {0, 0, 0}, {3, 4, 0}, {3, 4, 0}), 25, 1e-15);
    EXPECT_NEAR(segment_distance2({-1, 0, 0}, {1, 0, 0}, {0, -1, 1}, {0, 1, 1}), 1, 1e-15);
}

TEST(TriangleDistance, AgreesWithDenseSamplingOfBoth)
{
    // The least distance over dense barycentric grids of both is an upper bound within the grids'
    // resolution of the exact one.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int trial = 0; trial < 60; ++trial) {
        Tri t, s;
        for (auto& p : t) p = glm::dvec3(u(rng), u(rng), u(rng));
        for (auto& p : s) p = glm::dvec3(u(rng), u(rng), u(rng)) + glm::dvec3(0, 0, trial % 3 == 0 ? 0.0 : 1.5);
        const double exact = std::sqrt(triangle_distance2(t, s));
        double sampled = 1e300;
        const int n = 40;
        std::vector<glm::dvec3> pt, ps;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j) {
                const double a = double(i) / n, b = double(j) / n;
                pt.push_back(t[0] + a * (t[1] - t[0]) + b * (t[2] - t[0]));
                ps.push_back(s[0] + a * (s[1] - s[0]) + b * (s[2] - s[0]));
            }
        for (const auto& p : pt)
            for (const auto& q : ps) sampled = std::min(sampled, glm::length(p - q));
        double size = 0;
        for (int k = 0; k < 3; ++k) size = std::max({size, glm::length(t[k] - t[(k + 1) % 3]), glm::length(s[k] - s[(k + 1) % 3])});
        EXPECT_LE(exact, sampled + 1e-12) << trial;
        EXPECT_GE(exact, sampled - 2 * size / n) << trial;
    }
}

TEST(TriangleTree, AnyNearTriangleAgreesWithBruteForce)
{
    const Mesh m = shapes::staircase();
    const TriangleTree tree(m);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.2, 1.2), e(-0.15, 0.15);
    size_t near = 0, far = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const glm::dvec3 c(u(rng), u(rng), u(rng));
        const Tri s{c, c + glm::dvec3(e(rng), e(rng), e(rng)), c + glm::dvec3(e(rng), e(rng), e(rng))};
        const double radius = 0.02 + 0.2 * std::abs(e(rng));
        const uint32_t except = uint32_t(trial) % uint32_t(m.triangles.size());
        bool brute = false;
        for (uint32_t f = 0; f < m.triangles.size() && !brute; ++f) {
            if (f == except) continue;
            const auto& t = m.triangles[f];
            brute = triangle_distance2(s, {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]}) < radius * radius;
        }
        EXPECT_EQ(tree.any_near_triangle(s, radius, except), brute) << trial;
        (brute ? near : far) += 1;
    }
    EXPECT_GT(near, 50u);
    EXPECT_GT(far, 50u);
}

namespace {

//! Every plane point the certificate calls clear is one the exact trim finds valid, with nothing
//! behind it; returns the share of plane points called clear.
double expect_clear_points_valid(const Mesh& m, double d, double spacing)
{
    const MeshTopology topo = build_topology(m);
    const TriangleTree tree(m);
    const double slack = 1e-4 * d, gather = 4e-5 * d;
    const Samples samples = sample_surface(m, topo, {.spacing = spacing, .seed = 1});
    const OffsetCloud sheets = make_offset_sheets(m, topo, samples, {.distance = d, .spacing = spacing}).cloud;
    const TrimResult trim = trim_exact(tree, sheets, {}, {.distance = d, .slack = slack, .search = 2 * spacing, .gather = gather});
    const std::vector<glm::dvec3> normals = face_normals(m);
    const ClearSheets clear = clear_sheets(m, tree, {.distance = d, .gather = gather, .spacing = spacing, .normals = &normals});
    size_t plane = 0, clear_points = 0, wrong = 0;
    for (size_t i = 0; i < sheets.size(); ++i) {
        if (sheets.sheet[i].kind != SheetKind::plane) continue;
        ++plane;
        if (!clear.contains(m, sheets.sheet[i].entity, sheets.base[i])) continue;
        ++clear_points;
        wrong += !trim.valid[i] || trim.closer[i];
    }
    EXPECT_EQ(wrong, 0u);
    return double(clear_points) / double(std::max<size_t>(plane, 1));
}

} // namespace

TEST(ClearSheets, EveryPointCalledClearIsValidForTheTrim)
{
    // A cube: faces clear but for the band along their edges.
    EXPECT_GT(expect_clear_points_valid(shapes::cube(), 0.1, 0.02), 0.8);
    // Concave edges and corners: the sheets trimmed within them are not clear.
    EXPECT_GT(expect_clear_points_valid(shapes::staircase(), 0.05, 0.01), 0.3);
    EXPECT_GT(expect_clear_points_valid(shapes::l_block(), 0.1, 0.01), 0.3);
    // A slot exactly 2d wide (walls facing each other at d) and just wider; two cubes a little
    // closer and a little farther than 2d.
    EXPECT_GT(expect_clear_points_valid(shapes::slot_block(0.2), 0.1, 0.01), 0.2);
    EXPECT_GT(expect_clear_points_valid(shapes::slot_block(0.2002), 0.1, 0.01), 0.2);
    EXPECT_GT(expect_clear_points_valid(shapes::two_cubes(0.199), 0.1, 0.02), 0.2);
    EXPECT_GT(expect_clear_points_valid(shapes::two_cubes(0.201), 0.1, 0.02), 0.2);
    // Cavity (a sheet facing into it), a hole, and faces of every size.
    EXPECT_GT(expect_clear_points_valid(shapes::box_with_cavity(), 0.05, 0.01), 0.2);
    EXPECT_GT(expect_clear_points_valid(shapes::box_with_hole(), 0.05, 0.01), 0.2);
    expect_clear_points_valid(shapes::cube_nonuniform(), 0.05, 0.01);
    // Two overlapping boxes whose tops and bottoms lie in one plane: each one's faces lie at
    // exactly d under the other's sheet there, in front of the other's plane.
    Mesh two = shapes::box({0, 0, 0}, {1, 1, 0.3});
    const Mesh other = shapes::box({0.5, 0.2, 0}, {1.5, 0.8, 0.3});
    const uint32_t first = uint32_t(two.positions.size());
    two.positions.insert(two.positions.end(), other.positions.begin(), other.positions.end());
    for (auto t : other.triangles) two.triangles.push_back({t[0] + first, t[1] + first, t[2] + first});
    EXPECT_GT(expect_clear_points_valid(two, 0.1, 0.01), 0.3);
}

TEST(ClearSheets, NothingClearWhereAnotherSheetLiesWithinD)
{
    // Two cubes 1.5 d apart: the facing faces' sheets are within d of the other cube everywhere.
    const Mesh m = shapes::two_cubes(0.15);
    const TriangleTree tree(m);
    const std::vector<glm::dvec3> normals = face_normals(m);
    const ClearSheets clear = clear_sheets(m, tree, {.distance = 0.1, .gather = 4e-6, .spacing = 0.01, .normals = &normals});
    for (uint32_t f = 0; f < m.triangles.size(); ++f) {
        if (std::abs(normals[f].x) < 0.5) continue;
        const auto& t = m.triangles[f];
        const glm::dvec3 centre = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
        const bool facing = centre.x > 0.9 && centre.x < 1.3; // x = 1 and x = 1.15
        if (facing) EXPECT_FALSE(clear.contains(m, f, centre)) << f;
        else EXPECT_TRUE(clear.contains(m, f, centre)) << f;
    }
}

TEST(ClearSheets, ClearPartsAreSampledCoarserAndTheRestAsBefore)
{
    // A cube at d = 0.1, dense spacing 0.01: most of each face is clear. Its samples there are
    // half as dense (sqrt(2) times the spacing), elsewhere exactly the dense ones of before.
    const Mesh m = shapes::cube();
    const MeshTopology topo = build_topology(m);
    const TriangleTree tree(m);
    const std::vector<glm::dvec3> normals = face_normals(m);
    const double spacing = 0.01;
    const ClearSheets clear = clear_sheets(m, tree, {.distance = 0.1, .gather = 4e-6, .spacing = spacing, .normals = &normals});
    const Samples dense = sample_surface(m, topo, {.spacing = spacing, .seed = 1});
    const Samples mixed = sample_surface(m, topo, {.spacing = spacing, .clear = &clear, .clear_coarsening = std::sqrt(2.0), .seed = 1});
    size_t dense_clear = 0, dense_rest = 0, mixed_clear = 0, mixed_rest = 0;
    std::vector<glm::dvec3> rest_before, rest_after;
    for (int pass = 0; pass < 2; ++pass) {
        const Samples& s = pass ? mixed : dense;
        for (size_t i = 0; i < s.size(); ++i) {
            if (s.feature[i].kind != FeatureKind::face) continue;
            const bool in = clear.contains(m, s.feature[i].entity, s.position[i]);
            (pass ? (in ? mixed_clear : mixed_rest) : (in ? dense_clear : dense_rest)) += 1;
            if (!in) (pass ? rest_after : rest_before).push_back(s.position[i]);
        }
    }
    EXPECT_GT(dense_clear, 3 * dense_rest);
    EXPECT_NEAR(double(mixed_clear), 0.5 * double(dense_clear), 0.03 * double(dense_clear));
    EXPECT_TRUE(rest_after == rest_before);
}
