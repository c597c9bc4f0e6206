// Offset cloud stages against closed-form answers (offset-cloud issue, "Tests").

#include <algorithm>
#include <cmath>
#include <random>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "geom/point_triangle.h"
#include "types/topology.h"
#include "index/triangle_tree.h"
#include "io/load_mesh.h"
#include "pipeline.h"
#include "shapes.h"
#include "support/test_util.h"
#include "cloud/assign_normals.h"
#include "cloud/offset_sheets.h"
#include "cloud/poisson_decimate.h"
#include "parallel.h"
#include "cloud/sample_surface.h"
#include "cloud/spacing.h"
#include "cloud/trim_exact.h"
#include "cloud/trim_points.h"

using namespace meshoffset;

namespace {

double brute_distance(const Mesh& m, const glm::dvec3& p)
{
    double best = 1e300;
    for (const auto& t : m.triangles)
        best = std::min(best, closest_point_on_triangle(p, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]).distance2);
    return std::sqrt(best);
}

//! The tree's radius queries at \p p against every triangle of its mesh: the triangles within
//! \p radius, the least squared distance, whether one is closer. Returns that squared distance.
double expect_radius_queries_exact(const TriangleTree& tree, const glm::dvec3& p, double radius)
{
    const Mesh& m = tree.mesh();
    std::vector<uint32_t> within, seen;
    double exact = INFINITY;
    for (uint32_t f = 0; f < m.triangles.size(); ++f) {
        const auto& t = m.triangles[f];
        const double d2 = closest_point_on_triangle(p, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]).distance2;
        exact = std::min(exact, d2);
        if (d2 <= radius * radius) within.push_back(f);
    }
    tree.for_each_within(p, radius, [&](uint32_t f, const ClosestPoint&) { seen.push_back(f); });
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(seen, within) << p.x << " " << p.y << " " << p.z;
    const double d2 = tree.distance2_within(p, radius);
    if (exact <= radius * radius) EXPECT_EQ(d2, exact);
    else EXPECT_TRUE(std::isinf(d2));
    EXPECT_EQ(tree.any_closer(p, radius), exact < radius * radius);
    return exact;
}

//! A cluster of 1 .. kGroup points about the slot block (shapes::slot_block(0.2)) for the
//! grouped tree walks, into \p p; its size. Spreads of 1e-3, \p middle and 0.3 by turns, and
//! every fourth cluster about the slot's mid-plane x = 0.5, half its points on it.
int slot_cluster(std::mt19937& rng, int cluster, double middle, glm::dvec3* p)
{
    std::uniform_real_distribution<double> u(-1, 1);
    const glm::dvec3 centre = cluster % 4 == 0 ? glm::dvec3(0.5, 0.5 + 0.3 * u(rng), 0.6 + 0.1 * u(rng))
                                               : glm::dvec3(0.5 + 0.7 * u(rng), 0.5 + 0.7 * u(rng), 0.5 + 0.7 * u(rng));
    const double spread = cluster % 3 == 0 ? 1e-3 : cluster % 3 == 1 ? middle : 0.3;
    const int n = 1 + cluster % TriangleTree::kGroup;
    for (int i = 0; i < n; ++i) {
        p[i] = centre + spread * glm::dvec3(u(rng), u(rng), u(rng));
        if (cluster % 4 == 0 && i % 2 == 0) p[i].x = 0.5;
    }
    return n;
}

TEST(PointTriangle, ClosedFormCases)
{
    const glm::dvec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    EXPECT_NEAR(closest_point_on_triangle({0.2, 0.2, 3}, a, b, c).distance2, 9, 1e-15);
    EXPECT_EQ(closest_point_on_triangle({0.2, 0.2, 3}, a, b, c).feature, TriangleFeature::face);
    EXPECT_EQ(closest_point_on_triangle({-1, -1, 0}, a, b, c).feature, TriangleFeature::vertex0);
    const auto e = closest_point_on_triangle({0.5, -2, 0}, a, b, c);
    EXPECT_EQ(e.feature, TriangleFeature::edge01);
    EXPECT_NEAR(e.distance2, 4, 1e-15);
    const auto h = closest_point_on_triangle({1, 1, 0}, a, b, c);
    EXPECT_EQ(h.feature, TriangleFeature::edge12);
    EXPECT_NEAR(h.distance2, 0.5, 1e-15);
}

TEST(TriangleTree, AgreesWithBruteForce)
{
    const Mesh m = shapes::torus();
    const TriangleTree grid(m);
    for (int i = 0; i < 500; ++i) {
        const glm::dvec3 p(std::sin(i * 1.3) * 0.9, std::cos(i * 0.7) * 0.9, std::sin(i * 2.1) * 0.4);
        const double exact = brute_distance(m, p);
        const double d2 = grid.distance2_within(p, 0.1);
        if (exact <= 0.1) EXPECT_NEAR(std::sqrt(d2), exact, 1e-12);
        else EXPECT_TRUE(std::isinf(d2));
        EXPECT_EQ(grid.any_closer(p, 0.1), exact < 0.1);
        // The check's one-pass query: the same distance, and facing walls as the trim's rule.
        bool opposed = false;
        const ClosestPoint c = grid.closest_within(p, 0.1);
        if (exact <= 0.1) {
            EXPECT_NEAR(std::sqrt(c.distance2), exact, 1e-12);
            EXPECT_NEAR(brute_distance(m, c.point), 0, 1e-12); // a point of M
            EXPECT_NEAR(glm::length(c.point - p), exact, 1e-12);
        } else {
            EXPECT_TRUE(std::isinf(c.distance2));
        }
        const double both = grid.distance2_and_facing(p, 0.1, 0.08, std::cos(0.035), opposed);
        if (exact <= 0.1) EXPECT_NEAR(std::sqrt(both), exact, 1e-12);
        else EXPECT_TRUE(std::isinf(both));
        EXPECT_EQ(opposed, !grid.clear_and_unopposed(p, 0, 0.08, std::cos(0.035)));
    }
}

TEST(TriangleTree, AgreesWithBruteForceOnSliversAmongSpecks)
{
    // Area splits put long slivers high in the tree and specks deep: every query must still
    // see every triangle within its radius.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    Mesh m;
    for (int i = 0; i < 1500; ++i) {
        const glm::dvec3 a(u(rng), u(rng), u(rng));
        const double size = i % 3 == 0 ? 1.5 : i % 3 == 1 ? 0.05 : 1e-3;
        const glm::dvec3 b = a + size * glm::dvec3(u(rng), u(rng), u(rng));
        const glm::dvec3 c = i % 3 == 0 ? a + 0.01 * glm::dvec3(u(rng), u(rng), u(rng)) : a + size * glm::dvec3(u(rng), u(rng), u(rng));
        const uint32_t k = uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), {a, b, c});
        m.triangles.push_back({k, k + 1, k + 2});
    }
    const TriangleTree tree(m);
    for (int i = 0; i < 300; ++i) expect_radius_queries_exact(tree, {u(rng), u(rng), u(rng)}, 0.02 + 0.1 * (i % 5));
}

TEST(TriangleTree, AgreesWithBruteForceAboveAFineSheetAtASlant)
{
    // Small nodes of a fine sphere get boxes in their own frames (thin against their axis-aligned
    // boxes): queries at about the offset distance above it, where those boxes pass nodes over,
    // must still meet every triangle within their radius.
    const Mesh m = shapes::icosphere(5, 1.0);
    const TriangleTree tree(m);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1), h(0.97, 1.03);
    const double d = 0.05;
    size_t met = 0;
    for (int i = 0; i < 400; ++i) {
        const glm::dvec3 dir = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
        const glm::dvec3 p = (1 + d * h(rng)) * dir;
        const double radius = d * (1 + 0.01 * (i % 4));
        const double exact = expect_radius_queries_exact(tree, p, radius);
        met += exact <= radius * radius;
        EXPECT_EQ(tree.clear_and_unopposed(p, radius, radius, std::cos(0.035)), !(exact < radius * radius));
    }
    EXPECT_GT(met, 200u); // most queries reach the sheet
}

TEST(TriangleTree, AClearWalkListsWhatForEachWithinMeets)
{
    // The corner search takes the sheets meeting at a point it found valid from the walk that
    // found it so: on a true answer the list must be for_each_within's, triangle for triangle in
    // its order, and the meeting normals and the behind flag what their own walks say.
    const Mesh m = shapes::slot_block(0.2);
    const TriangleTree tree(m);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.3, 1.3), h(0.0499, 0.0501), e(0, 2e-6);
    const double d = 0.05, limit = d - 1e-4, radius = d + 4e-6, cos_limit = std::cos(kMinCreaseAngle);
    std::vector<std::pair<uint32_t, ClosestPoint>> within;
    size_t clear = 0, creases = 0;
    for (int i = 0; i < 3000; ++i) {
        // Points near distance d from the block; every other one on the crease over a concave
        // edge of the slot's floor (x = 0.4 or 0.6, z = 0.3), where two sheets meet.
        glm::dvec3 p(u(rng), u(rng), u(rng));
        if (i % 2) {
            p = {i % 4 == 1 ? 0.4 + d + e(rng) : 0.6 - d - e(rng), 0.5 * (1 + u(rng)) / 1.6, 0.3 + d + e(rng)};
        } else {
            const ClosestPoint c = tree.closest_within(p, 10);
            if (!(c.distance2 > 0)) continue;
            p = c.point + h(rng) * (p - c.point) / std::sqrt(c.distance2);
        }
        bool behind = true;
        if (!tree.clear_and_unopposed(p, limit, radius, cos_limit, nullptr, &behind, &within)) continue;
        ++clear;
        std::vector<std::pair<uint32_t, ClosestPoint>> met;
        tree.for_each_within(p, radius, [&](uint32_t t, const ClosestPoint& cp) { met.push_back({t, cp}); });
        ASSERT_EQ(within.size(), met.size());
        for (size_t k = 0; k < met.size(); ++k) {
            EXPECT_EQ(within[k].first, met[k].first);
            EXPECT_EQ(within[k].second.point, met[k].second.point);
            EXPECT_EQ(within[k].second.distance2, met[k].second.distance2);
        }
        EXPECT_EQ(behind, tree.behind_within(p, radius));
        std::vector<uint32_t> from_list, from_walk;
        const auto listed = meeting_normals(p, within, &from_list);
        const auto walked = meeting_normals(tree, p, radius, &from_walk);
        EXPECT_EQ(listed, walked);
        EXPECT_EQ(from_list, from_walk);
        creases += listed.size() >= 2;
    }
    EXPECT_GT(clear, 500u);
    EXPECT_GT(creases, 500u); // the crease points
}

TEST(CreaseSearch, MeetingSheetsKeptFromItsWalksAreWhatAWalkFinds)
{
    // The corner search reads the sheets meeting at each crease point from the crease search's
    // record instead of walking there again: the record must name the first triangle of each
    // direction that a walk at d + gather meets, and its behind flag, wherever it says it knows.
    const Mesh m = shapes::staircase();
    const MeshTopology topo = build_topology(m);
    const TriangleTree tree(m);
    const double d = 0.1, slack = 1e-6, spacing = 0.01, gather = 4e-6;
    const Samples samples = sample_surface(m, topo, {.spacing = spacing, .seed = 1});
    const OffsetCloud sheets = make_offset_sheets(m, topo, samples, {.distance = d, .spacing = spacing}).cloud;
    const TrimResult trim = trim_exact(tree, sheets, {}, {.distance = d, .slack = slack, .search = 2 * spacing, .gather = gather});
    const TrimPointResult found = find_trim_points(
        m, topo, tree, sheets, trim,
        {.distance = d, .slack = slack, .search = 2 * spacing, .precision = 1e-7, .gather = gather, .thin = 1.0 / 6});
    const TrimPoints& creases = found.points;
    ASSERT_EQ(creases.met.size(), creases.size());
    size_t known = 0, two = 0;
    for (size_t i = 0; i < creases.size(); ++i) {
        const TrimPoints::Met& met = creases.met[i];
        if (met.count == 0) continue;
        ++known;
        std::vector<uint32_t> first;
        bool behind = true;
        const auto dirs = meeting_normals(tree, creases.position[i], d + gather, &first, &behind);
        ASSERT_EQ(dirs.size(), size_t(met.count));
        for (size_t k = 0; k < dirs.size(); ++k) EXPECT_EQ(first[k], met.triangle[k]);
        EXPECT_EQ(bool(met.behind), behind);
        two += met.count == 2;
    }
    EXPECT_GT(known, creases.size() * 9 / 10); // nearly every point was found valid by its last walk
    EXPECT_GT(two, 100u);
}

TEST(TriangleTree, AGroupOfPointsGetsWhatEachGetsAlone)
{
    // The check sends a triangle's test points down the tree together; each must get exactly
    // its own answer, the distance and the facing walls (the slot's mid-plane x = 0.5, its
    // walls 0.2 apart, is at 0.1 from both), whichever other points share its pass.
    const Mesh m = shapes::slot_block(0.2);
    const TriangleTree tree(m);
    std::mt19937 rng(3);
    const double radius = 0.102, facing = 0.1 + 4e-6, cos_limit = std::cos(0.035);
    size_t opposed_seen = 0, inf_seen = 0;
    for (int cluster = 0; cluster < 200; ++cluster) {
        glm::dvec3 p[TriangleTree::kGroup];
        const int n = slot_cluster(rng, cluster, 0.02, p);
        double d2[TriangleTree::kGroup];
        uint8_t opposed[TriangleTree::kGroup];
        tree.distance2_and_facing_group(p, n, radius, facing, cos_limit, d2, opposed);
        for (int i = 0; i < n; ++i) {
            bool alone = false;
            const double e2 = tree.distance2_and_facing(p[i], radius, facing, cos_limit, alone);
            if (std::isinf(e2)) EXPECT_TRUE(std::isinf(d2[i]));
            else EXPECT_EQ(d2[i], e2);
            EXPECT_EQ(bool(opposed[i]), alone);
            opposed_seen += alone, inf_seen += std::isinf(e2);
        }
    }
    EXPECT_GT(opposed_seen, 10u); // the cases the test is about occurred
    EXPECT_GT(inf_seen, 10u);
}

TEST(TriangleTree, TheTrimsGroupedClassIsEachPointsOwn)
{
    // The trim sends blocks of sheet points down the tree together: each gets trim_class()'s
    // class and behind flag alone, and where it is near, a witness closer than the limit (or
    // none, where facing walls made it near). The slot block of walls 0.2 apart: points between
    // the walls (facing), inside the solid (behind), deep, near and valid ones.
    const Mesh m = shapes::slot_block(0.2);
    const TriangleTree tree(m);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    const double deep = 0.06, limit = 0.0999, radius = 0.1 + 4e-6, cos_limit = std::cos(0.035), behind = radius;
    size_t seen[3] = {0, 0, 0}, behind_seen = 0, facing_seen = 0;
    for (int cluster = 0; cluster < 300; ++cluster) {
        glm::dvec3 p[TriangleTree::kGroup];
        const int n = slot_cluster(rng, cluster, 0.05, p);
        // Inside the solid a hair farther than the limit from the wall x = 0: valid by
        // distance, with that wall's back to it.
        for (int i = 0; i < n; i += 2)
            if (cluster % 4 == 1) p[i] = {0.09995, 0.4 + 0.2 * u(rng), 0.4 + 0.2 * u(rng)};
        int cls[TriangleTree::kGroup];
        uint8_t is_behind[TriangleTree::kGroup];
        uint32_t witness[TriangleTree::kGroup];
        tree.trim_class_group(p, n, deep, limit, radius, cos_limit, behind, cls, is_behind, witness);
        for (int i = 0; i < n; ++i) {
            bool alone_behind = false;
            uint32_t alone_witness = TriangleTree::kNoTriangle;
            const int alone = tree.trim_class(p[i], deep, limit, radius, cos_limit, behind, &alone_behind, &alone_witness);
            ASSERT_EQ(cls[i], alone) << cluster << " " << i;
            if (alone == 2) {
                EXPECT_EQ(bool(is_behind[i]), alone_behind);
            }
            if (alone == 1) {
                // Which comes first, a triangle closer than the limit or two facing walls,
                // depends on the order; a witness named is really closer than the limit.
                if (witness[i] != TriangleTree::kNoTriangle) {
                    EXPECT_LT(tree.closest_on(p[i], witness[i]).distance2, limit * limit);
                }
                facing_seen += witness[i] == TriangleTree::kNoTriangle;
            }
            ++seen[alone];
            behind_seen += alone == 2 && alone_behind;
        }
    }
    for (const size_t k : seen) EXPECT_GT(k, 20u); // deep, near and valid all occurred
    EXPECT_GT(behind_seen, 0u);
    EXPECT_GT(facing_seen, 0u);
}

TEST(Cloud, CubePointsLieOnTheOffsetAndCoverIt)
{
    const Mesh cube = shapes::cube();
    const double d = 0.1, t = 1e-3;
    const CloudResult res = make_offset_cloud(cube, {.distance = d, .tolerance = t});
    const double r = res.stats.spacing;
    ASSERT_GT(res.cloud.size(), 1000u);
    for (size_t i = 0; i < res.cloud.size(); ++i)
        ASSERT_NEAR(brute_distance(cube, res.cloud.position[i]), d, 1e-6 * d + kTrimSlackOfTolerance * t);
    // Exact reference sampling of the true offset: faces, quarter cylinders, sphere octants,
    // written as the closest point of the cube plus d along the outward direction.
    double worst = 0;
    for (int i = 0; i < 4000; ++i) {
        glm::dvec3 dir(std::sin(i * 12.9898) * 43758.5453, std::sin(i * 78.233) * 12543.2, std::sin(i * 3.71) * 9876.5);
        dir = glm::normalize(dir - glm::floor(dir) - glm::dvec3(0.5));
        const glm::dvec3 q(std::fmod(std::abs(std::sin(i * 1.1)) * 7, 1.0), std::fmod(std::abs(std::sin(i * 2.3)) * 7, 1.0),
                           std::fmod(std::abs(std::sin(i * 3.7)) * 7, 1.0));
        // Push q to the cube surface along dir's dominant axes, then out by d: a point of O.
        glm::dvec3 foot = q;
        for (int a = 0; a < 3; ++a)
            if (std::abs(dir[a]) > 0.3) foot[a] = dir[a] > 0 ? 1 : 0;
        glm::dvec3 out(0);
        for (int a = 0; a < 3; ++a) out[a] = foot[a] >= 1 ? 1 : foot[a] <= 0 ? -1 : 0;
        if (glm::length(out) == 0) continue;
        const glm::dvec3 ref = foot + d * glm::normalize(out * glm::abs(dir));
        double best = 1e300;
        for (const auto& p : res.cloud.position) best = std::min(best, glm::length(p - ref));
        worst = std::max(worst, best);
    }
    EXPECT_LE(worst, 1.5 * r);
    // Poisson: no two kept points of the same wall closer than r (crease points may be r/3).
    size_t close = 0;
    for (size_t i = 0; i < res.cloud.size(); ++i)
        for (size_t j = i + 1; j < res.cloud.size(); ++j) {
            const double lim = res.cloud.is_crease[i] && res.cloud.is_crease[j] ? r / 3 : r;
            if (glm::length(res.cloud.position[i] - res.cloud.position[j]) < lim * 0.999 &&
                glm::dot(res.cloud.normal[i], res.cloud.normal[j]) > 0)
                ++close;
        }
    EXPECT_EQ(close, 0u);
}

TEST(Cloud, RepeatsLieNextToAPointTheirSampleKeeps)
{
    // A fine sphere (nearly tangent sheets at every vertex and edge sample) and a cube (sheets
    // at right angles, and coplanar faces whose points coincide at their shared samples).
    for (const Mesh& m : {shapes::icosphere(5), shapes::cube()}) {
        const double d = 0.1, spacing = 0.01, repeat = 0.5;
        const MeshTopology topo = build_topology(m);
        const Samples samples = sample_surface(m, topo, {.spacing = spacing, .seed = 1});
        const SheetResult all = make_offset_sheets(m, topo, samples, {.distance = d, .spacing = spacing});
        const SheetResult marked = make_offset_sheets(m, topo, samples, {.distance = d, .spacing = spacing, .repeat = repeat});
        ASSERT_EQ(all.repeats, 0u);
        ASSERT_EQ(marked.cloud.position, all.cloud.position); // marking leaves the cloud as it is
        ASSERT_EQ(marked.repeat.size(), marked.cloud.size());
        size_t repeats = 0;
        for (size_t i = 0; i < marked.cloud.size(); ++i) {
            if (!marked.repeat[i]) continue;
            ++repeats;
            // The point kept for it: the same sample (the same base), emitted before it.
            bool kept_near = false;
            for (size_t j = i; j-- > 0 && marked.cloud.base[j] == marked.cloud.base[i] && !kept_near;)
                kept_near = !marked.repeat[j] && glm::length(marked.cloud.position[j] - marked.cloud.position[i]) < repeat * spacing;
            ASSERT_TRUE(kept_near) << "point " << i;
        }
        EXPECT_EQ(repeats, marked.repeats);
        size_t kept_cylinder = 0, all_cylinder = 0;
        for (size_t i = 0; i < marked.cloud.size(); ++i)
            if (marked.cloud.sheet[i].kind == SheetKind::cylinder) ++all_cylinder, kept_cylinder += !marked.repeat[i];
        if (m.triangles.size() == 12) {
            // The cube's repeats are its face diagonals' points (coplanar faces); its edges'
            // arcs, at right angles to the faces, are all kept.
            EXPECT_GT(marked.repeats, 0u);
            EXPECT_EQ(kept_cylinder, all_cylinder);
        } else {
            // The sphere's vertex and edge samples: about six faces a vertex, their normals two
            // degrees apart; most of the cloud repeats.
            EXPECT_GT(marked.repeats, marked.cloud.size() / 2);
        }
        ValidMask none;
        OffsetCloud dropped = marked.cloud;
        drop_points(dropped, marked.repeat, none);
        EXPECT_EQ(dropped.size(), marked.cloud.size() - marked.repeats);
    }
}

TEST(Cloud, PointsInvalidByTheirOwnFacesAreInvalidForTheTrim)
{
    // Clean parts (convex and concave edges and corners, round caps wider than their vertices'
    // normal cones), where nothing is flagged, and two cubes touching at one corner, whose shared
    // vertex gets a full sphere.
    Mesh corner = test::joined(shapes::cube(), shapes::box({1, 1, 1}, {2, 2, 2}));
    weld_exact(corner);
    for (const Mesh& m : {shapes::cube(), shapes::l_block(), shapes::staircase(), shapes::torus(), corner}) {
        const double d = 0.1, spacing = 0.01, slack = 1e-9 * d;
        const MeshTopology topo = build_topology(m);
        const TriangleTree tree(m);
        const Samples samples = sample_surface(m, topo, {.spacing = spacing, .seed = 1});
        const OffsetCloud sheets = make_offset_sheets(m, topo, samples, {.distance = d, .spacing = spacing}).cloud;
        const TrimOptions o{.distance = d, .slack = slack, .search = 2 * spacing, .gather = 4e-6};
        const TrimResult trim = trim_exact(tree, sheets, {}, o);
        const std::vector<uint8_t> own = invalid_by_own_faces(m, topo, generous_vertices(m, topo), sheets, o);
        ASSERT_EQ(own.size(), sheets.size());
        size_t flagged = 0, full_sphere = 0, full_sphere_flagged = 0;
        for (size_t i = 0; i < sheets.size(); ++i) {
            flagged += own[i];
            // The same distance to the same triangle as the trim's: never a valid point.
            if (own[i]) ASSERT_NE(trim.state[i], TrimState::valid) << "point " << i;
            if (own[i]) EXPECT_NE(sheets.sheet[i].kind, SheetKind::plane);
            // Brute force: a flagged point is nearer than d - slack to M.
            if (own[i] && i % 97 == 0) EXPECT_LT(brute_distance(m, sheets.position[i]), d - slack);
            const SheetRef sh = sheets.sheet[i];
            if (sh.kind == SheetKind::sphere && m.positions[sh.entity] == glm::dvec3(1, 1, 1) && m.triangles.size() == 24)
                ++full_sphere, full_sphere_flagged += own[i];
        }
        if (m.triangles.size() == 24) {
            // The sphere at the shared corner: each cube's corner cone there points into the
            // other cube, and every other direction passes a face at that corner nearer than d.
            ASSERT_GT(full_sphere, 1000u);
            EXPECT_GT(double(full_sphere_flagged), 0.95 * double(full_sphere));
        } else {
            // Round caps and arcs (one fan at every vertex, two faces at every edge) are left
            // alone, their points past the normal cone included.
            EXPECT_EQ(flagged, 0u);
        }
    }
}

TEST(Cloud, LBlockCreasePointsLieOnTheExactCrease)
{
    // The L-block's concave edge runs along y at x = z = 0.5; the faces x = 0.5 (normal +x)
    // and z = 0.5 (normal +z) move to x = 0.5 + d and z = 0.5 + d: the crease line.
    const Mesh m = shapes::l_block();
    const double d = 0.1, t = 1e-3;
    const CloudResult res = make_offset_cloud(m, {.distance = d, .tolerance = t});
    std::vector<double> ys;
    for (size_t i = 0; i < res.cloud.size(); ++i) {
        if (res.cloud.is_crease[i] == 0) continue;
        const glm::dvec3 p = res.cloud.position[i];
        if (p.y < 0.05 || p.y > 0.95) continue; // away from the block's ends
        EXPECT_NEAR(p.x, 0.5 + d, t / 10);
        EXPECT_NEAR(p.z, 0.5 + d, t / 10);
        const glm::dvec3 bis = glm::normalize(glm::dvec3(1, 0, 1));
        EXPECT_GT(glm::dot(res.cloud.normal[i], bis), std::cos(std::numbers::pi / 180));
        ys.push_back(p.y);
    }
    ASSERT_GT(ys.size(), 10u);
    std::sort(ys.begin(), ys.end());
    double gap = 0;
    for (size_t i = 1; i < ys.size(); ++i) gap = std::max(gap, ys[i] - ys[i - 1]);
    EXPECT_LE(gap, res.stats.spacing);
}

TEST(Cloud, StaircaseCornerHasACornerPoint)
{
    // Cells of 0.3 with i + j + k <= 3: the empty cell (2,1,1) has material on its -x, -y and -z
    // sides, so the faces x = 0.6, y = 0.3, z = 0.3 (normals +x, +y, +z) meet at an inside
    // corner; the offset's corner is where they meet after moving by d.
    const Mesh m = shapes::staircase();
    const double d = 0.05, t = 1e-3;
    const CloudResult res = make_offset_cloud(m, {.distance = d, .tolerance = t});
    const glm::dvec3 corner(0.6 + d, 0.3 + d, 0.3 + d);
    double best = 1e300;
    for (size_t i = 0; i < res.cloud.size(); ++i)
        if (res.cloud.is_crease[i]) best = std::min(best, glm::length(res.cloud.position[i] - corner));
    EXPECT_LE(best, t);
}

TEST(MeetingNormal, TheAxisOfTheNarrowestConeAtACornerTheMeanAtACrease)
{
    auto least_cos = [](const std::vector<glm::dvec3>& dirs, const glm::dvec3& n) {
        double c = 1;
        for (const auto& u : dirs) c = std::min(c, glm::dot(u, glm::normalize(n)));
        return c;
    };
    // Three square sheets: the cone's axis is their mean, at 54.7 degrees from each.
    const std::vector<glm::dvec3> box = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const glm::dvec3 n = meeting_normal(box);
    EXPECT_NEAR(glm::length(n), std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(least_cos(box, n), 1 / std::sqrt(3.0), 1e-12);
    // A knife 5 degrees wide ending on a floor: the mean (2 sin 2.5 deg, 0, 1) is 0.2 degrees
    // from square to the knife's sides; the narrowest cone's axis is sin 2.5 deg from them.
    const double a = 2.5 * std::numbers::pi / 180;
    const std::vector<glm::dvec3> knife = {{std::sin(a), std::cos(a), 0}, {std::sin(a), -std::cos(a), 0}, {0, 0, 1}};
    const glm::dvec3 mean = knife[0] + knife[1] + knife[2];
    const glm::dvec3 k = meeting_normal(knife);
    EXPECT_NEAR(glm::length(k), glm::length(mean), 1e-12);
    EXPECT_LT(least_cos(knife, mean), 0.004);
    EXPECT_NEAR(least_cos(knife, k), std::sin(a) / std::sqrt(1 + std::sin(a) * std::sin(a)), 1e-9);
    // Two sheets: their mean, as it was.
    const std::vector<glm::dvec3> crease = {knife[0], knife[2]};
    EXPECT_EQ(meeting_normal(crease), knife[0] + knife[2]);
    // Sheets facing each other: no direction, left to the caller's length test.
    const std::vector<glm::dvec3> fold = {{1, 0, 0}, {-1, 0, 0}, {0, 1e-5, 0}};
    EXPECT_LT(glm::length(meeting_normal(fold)), kMinMeanNormal * 3);
}

TEST(Cloud, HoleNarrowerThanDHasACornerAtEachDimplesTip)
{
    // A 24-gon hole of apothem a < d closes over: the rim edges' cylinders meet on the axis at
    // sqrt(d^2 - a^2) from each face, all 24 at one point. The creases between neighbours end
    // there in sheets too narrow for the dense samples, a spacing or two short of it.
    const double R = 0.03, d = R / 0.72, t = 8e-4;
    const Mesh m = shapes::washer(0.5, R, 0.2, 24);
    const CloudResult res = make_offset_cloud(m, {.distance = d, .tolerance = t});
    const double a = R * std::cos(std::numbers::pi / 24), h = std::sqrt(d * d - a * a);
    for (const glm::dvec3 tip : {glm::dvec3(0, 0, 0.2 + h), glm::dvec3(0, 0, -h)}) {
        double best = 1e300;
        for (size_t i = 0; i < res.cloud.size(); ++i)
            if (res.cloud.is_crease[i] == 2) best = std::min(best, glm::length(res.cloud.position[i] - tip));
        EXPECT_LE(best, t / 10) << "tip " << tip.z;
    }
}

TEST(Cloud, PointsMovedOntoTheOffsetAlongTheirClosestDirection)
{
    // L-block, d = 0.1: over the top face z = 1 (x < 0.5), past the convex edge x = 1 at z = 0.5,
    // and between the walls of the concave edge at x = z = 0.5, where moving away from one wall
    // to d leaves the point within d of the other: not on the offset, left out.
    const Mesh m = shapes::l_block();
    const TriangleTree grid(m);
    const double d = 0.1;
    const TrimOptions rule{.distance = d, .slack = 1e-6, .search = 0.01, .gather = 1e-6};
    const std::vector<glm::dvec3> in = {{0.25, 0.5, 1.13}, {0.25, 0.5, 1.04}, {1.1, 0.5, 0.6}, {0.55, 0.5, 0.55}};
    const OffsetPoints out = onto_offset(grid, in, rule);
    ASSERT_EQ(out.position.size(), 3u);
    EXPECT_NEAR(glm::length(out.position[0] - glm::dvec3(0.25, 0.5, 1.1)), 0, 1e-12);
    EXPECT_NEAR(glm::length(out.position[1] - glm::dvec3(0.25, 0.5, 1.1)), 0, 1e-12);
    EXPECT_NEAR(out.normal[0].z, 1, 1e-12);
    const glm::dvec3 corner_dir = glm::normalize(glm::dvec3(0.1, 0, 0.1));
    EXPECT_NEAR(glm::length(out.position[2] - (glm::dvec3(1, 0.5, 0.5) + d * corner_dir)), 0, 1e-12);
    for (const auto& p : out.position) EXPECT_NEAR(brute_distance(m, p), d, 1e-12);
}

TEST(Cloud, BadlyTessellatedCubeSpacingMatchesTheRegularOne)
{
    auto spacing_stats = [](const Mesh& m) {
        const CloudResult res = make_offset_cloud(m, {.distance = 0.1, .tolerance = 2e-3});
        std::vector<double> nn(res.cloud.size(), 1e300);
        for (size_t i = 0; i < res.cloud.size(); ++i)
            for (size_t j = 0; j < res.cloud.size(); ++j)
                if (i != j) nn[i] = std::min(nn[i], glm::length(res.cloud.position[i] - res.cloud.position[j]));
        std::sort(nn.begin(), nn.end());
        return std::pair{nn[nn.size() / 2], nn[nn.size() * 99 / 100]};
    };
    const auto regular = spacing_stats(shapes::cube());
    for (const Mesh& bad : {shapes::cube_fans(), shapes::cube_nonuniform()}) {
        const auto s = spacing_stats(bad);
        EXPECT_NEAR(s.first, regular.first, 0.1 * regular.first);
        EXPECT_NEAR(s.second, regular.second, 0.1 * regular.second);
    }
}

} // namespace

TEST(Poisson, KeepsAMaximalSpacedSetTheSameAtAnyThreadCount)
{
    // Two facing walls 0.02 apart (their points never block each other), a refined patch, crease
    // and corner points, and a copy of part of it 2^21 cells away, where cell keys wrap.
    const double r = 0.05;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    OrientedCloud in;
    for (int k = 0; k < 20000; ++k) {
        const double x = u(rng), y = u(rng);
        const bool upper = k % 2 == 1;
        const uint8_t crease = k % 17 == 0 ? 2 : k % 5 == 0 ? 1 : 0;
        const double spacing = x < 0.3 && y < 0.3 ? r / 2 : r;
        in.push({x, y, upper ? 0.02 : 0.0}, {0, 0, upper ? -1.0 : 1.0}, crease, spacing);
    }
    for (int k = 0; k < 2000; ++k) {
        glm::dvec3 p = in.position[k];
        p.x += std::ldexp(r, 21);
        in.push(p, in.normal[k], in.is_crease[k], in.spacing[k]);
    }
    PoissonResult one, two;
    {
        const ThreadLimit limit(1, "--threads");
        one = poisson_decimate(in, {.spacing = r, .seed = 3});
    }
    {
        const ThreadLimit limit(2, "--threads");
        two = poisson_decimate(in, {.spacing = r, .seed = 3});
    }
    EXPECT_EQ(one.source, two.source);
    ASSERT_GT(one.source.size(), 100u);
    EXPECT_EQ(one.source.size() + one.removed, in.size());
    auto limit = [&](uint32_t i, uint32_t j) {
        const double lim = std::min(in.spacing[i], in.spacing[j]);
        return in.is_crease[i] && in.is_crease[j] ? lim / 3 : lim;
    };
    auto blocks = [&](uint32_t i, uint32_t j) {
        return glm::length(in.position[i] - in.position[j]) < limit(i, j) && glm::dot(in.normal[i], in.normal[j]) > 0;
    };
    std::vector<uint8_t> kept(in.size(), 0);
    for (uint32_t i : one.source) kept[i] = 1;
    size_t too_close = 0, unblocked = 0;
    for (size_t a = 0; a < one.source.size(); ++a)
        for (size_t b = a + 1; b < one.source.size(); ++b) too_close += blocks(one.source[a], one.source[b]);
    for (uint32_t i = 0; i < in.size(); ++i) {
        if (kept[i]) continue;
        bool blocked = false;
        for (uint32_t j : one.source) blocked = blocked || blocks(i, j);
        unblocked += !blocked;
    }
    EXPECT_EQ(too_close, 0u);
    EXPECT_EQ(unblocked, 0u); // every point left out has a kept one within its spacing
    // The far copy shares its cell keys with the original part: its points are judged by their
    // own distances all the same, and some are kept.
    size_t far = 0;
    for (uint32_t i : one.source) far += in.position[i].x > 1e3;
    EXPECT_GT(far, 0u);
}

