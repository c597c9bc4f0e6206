// The output check and what it rests on: exact orientation, crossing pairs, winding numbers,
// and the check finding defects planted in a good offset.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <set>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "check/check_offset.h"
#include "check/crossing_pairs.h"
#include "check/evaluate.h"
#include "geom/intersect.h"
#include "geom/point_triangle.h"
#include "geom/predicates.h"
#include "geom/fast_winding.h"
#include "geom/fast_angle.h"
#include "geom/winding.h"
#include "index/triangle_tree.h"
#include "pipeline.h"
#include "shapes.h"

using namespace meshoffset;

namespace {

//! The orientation determinant of integer points, exactly (|coordinates| < 2^30).
int orient_int(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d)
{
    auto i = [](double x) { return __int128(int64_t(x)); };
    const __int128 ax = i(a.x) - i(d.x), ay = i(a.y) - i(d.y), az = i(a.z) - i(d.z);
    const __int128 bx = i(b.x) - i(d.x), by = i(b.y) - i(d.y), bz = i(b.z) - i(d.z);
    const __int128 cx = i(c.x) - i(d.x), cy = i(c.y) - i(d.y), cz = i(c.z) - i(d.z);
    const __int128 det = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
    return det > 0 ? 1 : det < 0 ? -1 : 0;
}

TEST(Orient3d, SignsOfThePlaneSides)
{
    const glm::dvec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    EXPECT_EQ(orient3d(a, b, c, {0.2, 0.2, -1}), 1);  // below the CCW plane
    EXPECT_EQ(orient3d(a, b, c, {0.2, 0.2, 1}), -1);
    EXPECT_EQ(orient3d(a, b, c, {5, -3, 0}), 0);
    EXPECT_EQ(orient3d(a, b, c, {0.2, 0.2, -1e-300}), 1); // far below any filter
}

TEST(Orient3d, AgreesWithIntegerArithmeticOnNearlyCoplanarPoints)
{
    // Large, nearly parallel spans and a fourth point within a unit of their plane: the double
    // determinant is noise next to its error bound, so the exact stages decide.
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int64_t> big(-(int64_t(1) << 24), int64_t(1) << 24), small(-3, 3), k(-8, 8), e(-1, 1);
    int zeros = 0, disagreements = 0;
    for (int n = 0; n < 20000; ++n) {
        const glm::dvec3 a(big(rng), big(rng), big(rng));
        const glm::dvec3 u(big(rng), big(rng), big(rng));
        const glm::dvec3 v = 2.0 * u + glm::dvec3(small(rng), small(rng), small(rng));
        const glm::dvec3 b = a + u, c = a + v;
        const glm::dvec3 d = a + double(k(rng)) * u + double(k(rng)) * v + glm::dvec3(0, 0, double(e(rng)));
        const int exact = orient_int(a, b, c, d);
        zeros += exact == 0;
        disagreements += orient3d(a, b, c, d) != exact;
    }
    EXPECT_GT(zeros, 1000);
    EXPECT_EQ(disagreements, 0);
}

TEST(SegmentCrossesTriangle, AgreesWithTheExactSignsOnSegmentsGrazingThePlane)
{
    // Both ends over the triangle, within a few roundings of its plane, on either side: the
    // one-normal shortcut must leave every case it cannot be sure of to the exact signs.
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> coord(-1, 1), inside(0.05, 0.45), off(-4e-16, 4e-16);
    int crossings = 0, disagreements = 0;
    for (int n = 0; n < 20000; ++n) {
        const glm::dvec3 a(coord(rng), coord(rng), coord(rng)), b(coord(rng), coord(rng), coord(rng)),
            c(coord(rng), coord(rng), coord(rng));
        const glm::dvec3 unit = glm::normalize(glm::cross(b - a, c - a));
        auto over = [&] { return a + inside(rng) * (b - a) + inside(rng) * (c - a) + off(rng) * unit; };
        const glm::dvec3 p = over(), q = over();
        const int sp = orient3d(a, b, c, p), sq = orient3d(a, b, c, q);
        bool exact = false;
        if (sp != 0 && sq != 0 && sp != sq) {
            const int s0 = orient3d(p, q, a, b);
            exact = s0 != 0 && orient3d(p, q, b, c) == s0 && orient3d(p, q, c, a) == s0;
        }
        crossings += exact;
        disagreements += segment_crosses_triangle(p, q, a, b, c) != exact;
    }
    EXPECT_GT(crossings, 1000);
    EXPECT_EQ(disagreements, 0);
}

//! Every pair tested by the exact rule, no grid and no flat fans: the oracle for crossing_pairs().
size_t brute_force_pairs(const Mesh& m)
{
    size_t n = 0;
    for (uint32_t i = 0; i < m.triangles.size(); ++i)
        for (uint32_t j = i + 1; j < m.triangles.size(); ++j) n += faces_cross(m.positions, m.triangles[i], m.triangles[j]);
    return n;
}

TEST(CrossingPairs, NoneOnCleanShapes)
{
    for (const char* name : {"cube", "staircase", "torus", "icosphere"})
        EXPECT_EQ(crossing_pairs(shapes::by_name(name)).size(), 0u) << name;
}

TEST(CrossingPairs, AgreesWithEveryPairOnAJitteredTorus)
{
    Mesh m = shapes::torus(0.5, 0.2, 24, 12);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> jitter(-0.06, 0.06);
    for (auto& p : m.positions) p += glm::dvec3(jitter(rng), jitter(rng), jitter(rng));
    const size_t expected = brute_force_pairs(m);
    EXPECT_GT(expected, 0u);
    EXPECT_EQ(crossing_pairs(m).size(), expected);
    // Bins grown by a margin (the check's, for its reference side) hold entries that only the
    // grown boxes reach; the pairs come from the others alone, and must all be found there.
    for (double margin : {0.01, 0.05, 0.2}) {
        const TriangleBins bins = bin_triangles(m, margin);
        EXPECT_FALSE(bins.dense.empty()); // an even surface: binned in a dense array of cells
        EXPECT_EQ(crossing_pairs(m, &bins).size(), expected) << margin;
    }
    // Two copies far apart span a box of mostly empty cells: binned by a sort of the cells'
    // keys instead, with one copy at negative coordinates (keys of another order).
    Mesh two = m;
    for (const auto& p : m.positions) two.positions.push_back(p + glm::dvec3(-40, 25, -60));
    for (const auto& t : m.triangles) {
        const uint32_t n = uint32_t(m.positions.size());
        two.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
    }
    for (double margin : {0.0, 0.05}) {
        const TriangleBins bins = bin_triangles(two, margin);
        EXPECT_TRUE(bins.dense.empty());
        EXPECT_EQ(crossing_pairs(two, &bins).size(), 2 * expected) << margin;
    }
    EXPECT_EQ(brute_force_pairs(two), 2 * expected);
}

TEST(CrossingPairs, AFanFoldedOverItselfIsTestedAndAFlatOneNeedNotBe)
{
    // Pairs sharing a vertex whose fan is flat are not tested. Four faces around the origin,
    // one cycle: turning 170, 170, -40 and 60 degrees the second face's wedge covers part of
    // the fourth's, and the ring's heights make them pierce each other; turning 170, 170, 10
    // and 10 it is flat.
    auto fan = [](const std::array<double, 4>& degrees) {
        Mesh m;
        m.positions = {{0, 0, 0}};
        const std::array<double, 4> z = {0, -0.6, 0.3, 0.3};
        for (int k = 0; k < 4; ++k) {
            const double a = degrees[k] * std::numbers::pi / 180;
            m.positions.push_back({std::cos(a), std::sin(a), z[k]});
        }
        m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
        return m;
    };
    const Mesh folded = fan({0, 170, 340, 300}), flat = fan({0, 170, 340, 350});
    EXPECT_GT(brute_force_pairs(folded), 0u);
    EXPECT_EQ(crossing_pairs(folded).size(), brute_force_pairs(folded));
    EXPECT_EQ(brute_force_pairs(flat), 0u);
    EXPECT_EQ(crossing_pairs(flat).size(), 0u);
}

TEST(CrossingPairs, FindsTwoCrossingTrianglesAndOnesSharingAVertex)
{
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, -0.5}, {0.3, 0.2, 0.5}, {0.2, 0.3, 0.5}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    EXPECT_EQ(crossing_pairs(m).size(), 1u);
    EXPECT_EQ(count_self_intersections(m), 1u);
    // Sharing vertex 0: a fin through the middle of the first triangle, and one that only
    // touches it along a line from the shared corner.
    Mesh v;
    v.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, -0.5}, {0.3, 0.3, 0.5}};
    v.triangles = {{0, 1, 2}, {0, 3, 4}};
    EXPECT_EQ(crossing_pairs(v).size(), 1u);
    // eval counts with its own candidates and the same rule (it skipped shared-vertex pairs,
    // and so missed a hole patch folded back over its neighbour: cheburashka at 2 %).
    EXPECT_EQ(count_self_intersections(v), 1u);
    v.positions[3] = {0.3, 0.3, 0}, v.positions[4] = {0.3, 0.3, 0.5}; // touches, in the plane
    EXPECT_EQ(crossing_pairs(v).size(), 0u);
    EXPECT_EQ(count_self_intersections(v), 0u);
}

TEST(WindingNumber, InsideOutsideAndNestedShells)
{
    const Mesh cube = shapes::cube();
    EXPECT_NEAR(winding_number(cube, {0.5, 0.5, 0.5}), 1.0, 1e-12);
    EXPECT_NEAR(winding_number(cube, {0.1, 0.9, 0.3}), 1.0, 1e-12);
    EXPECT_NEAR(winding_number(cube, {1.5, 0.5, 0.5}), 0.0, 1e-12);
    EXPECT_NEAR(winding_number(reversed(cube), {0.5, 0.5, 0.5}), -1.0, 1e-12);
    // A cube inside a cube, both facing out: 2 inside both.
    Mesh two = cube;
    const Mesh inner = shapes::box({0.3, 0.3, 0.3}, {0.6, 0.6, 0.6});
    const uint32_t base = uint32_t(two.positions.size());
    two.positions.insert(two.positions.end(), inner.positions.begin(), inner.positions.end());
    for (auto t : inner.triangles) two.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    EXPECT_NEAR(winding_number(two, {0.45, 0.45, 0.45}), 2.0, 1e-12);
    EXPECT_NEAR(winding_number(two, {0.8, 0.8, 0.8}), 1.0, 1e-12);
    // A missing face leaves half of the cube's solid angle from its centre... of that face.
    Mesh open = cube;
    open.triangles.pop_back();
    open.triangles.pop_back();
    EXPECT_NEAR(winding_number(open, {0.5, 0.5, 0.5}), 5.0 / 6.0, 1e-12);
}

TEST(FastWinding, AgreesWithTheExactSum)
{
    // A finely tessellated torus and a nested pair of boxes, queried all over their boxes.
    Mesh nested = shapes::box({0, 0, 0}, {1, 1, 1});
    const Mesh inner = shapes::torus(0.25, 0.1, 96, 48);
    const uint32_t base = uint32_t(nested.positions.size());
    for (const auto& p : inner.positions) nested.positions.push_back(p + glm::dvec3(0.5, 0.5, 0.5));
    for (auto t : inner.triangles) nested.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    const FastWinding fast(nested);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-0.2, 1.2);
    double worst = 0;
    int twos = 0;
    for (int n = 0; n < 4000; ++n) {
        const glm::dvec3 q(u(rng), u(rng), u(rng));
        const double exact = winding_number(nested, q), approx = fast(q);
        worst = std::max(worst, std::abs(exact - approx));
        twos += exact > 1.5;
    }
    EXPECT_LT(worst, 0.03); // measured 0.019 (order 1 at 3 radii: 0.025); the inside test asks for better than 0.5
    EXPECT_GT(twos, 10); // inside both shells
}

TEST(Winding, FastAngleAndTheFastSolidAngleStayWithinTheirBounds)
{
    // Every direction of the circle, the axes and the octant boundaries among them.
    double worst = 0;
    for (int k = -4000; k <= 4000; ++k) {
        const double phi = std::numbers::pi * k / 4000.0;
        for (const double r : {1e-300, 1e-3, 1.0, 1e8}) {
            const double y = r * std::sin(phi), x = r * std::cos(phi);
            worst = std::max(worst, std::abs(fast_angle(y, x) - std::atan2(y, x)));
        }
    }
    EXPECT_LT(worst, 1e-5);
    EXPECT_EQ(fast_angle(0, 0), 0.0);
    // Triangles seen from all sides: within 1e-5 / 2 pi of the exact solid angle.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    double worst_winding = 0;
    for (int n = 0; n < 20000; ++n) {
        const glm::dvec3 q(u(rng), u(rng), u(rng)), a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
        worst_winding = std::max(worst_winding, std::abs(triangle_winding_fast(q, a, b, c) - triangle_winding(q, a, b, c)));
    }
    EXPECT_LT(worst_winding, 1e-5 / (2 * std::numbers::pi));
}

//! A good offset of the unit cube, the grid over the cube and the check's reference points.
struct CubeOffset {
    Mesh input = shapes::cube();
    OffsetOptions options{.distance = 0.1, .tolerance = 2e-3};
    CloudResult cloud = make_offset_cloud(input, options);
    OffsetResult offset = offset_mesh(input, options);
    TriangleTree grid{input};
    CheckResult check(const Mesh& m) const
    {
        return check_offset(input, grid, m,
                            {.distance = options.distance, .tolerance = options.tolerance, .reference = &cloud.reference});
    }
};

TEST(CheckOffset, PassesAGoodOffsetAndAgreesWithTheStats)
{
    const CubeOffset c;
    ASSERT_TRUE(c.offset.ok()) << c.offset.stats.json();
    EXPECT_TRUE(c.offset.stats.checked);
    const CheckResult r = c.check(c.offset.mesh);
    EXPECT_TRUE(r.passed(c.options.tolerance)) << r.deviation();
    EXPECT_GT(r.output_deviation, 0); // chords of the edge cylinders and corner spheres
    EXPECT_DOUBLE_EQ(r.output_deviation, c.offset.stats.check_output_deviation);
    EXPECT_EQ(r.components, 1u);
    EXPECT_GT(c.cloud.reference.size(), c.offset.mesh.num_vertices());
}

TEST(CheckOffset, AnEmptyMeshMissesEveryReferencePoint)
{
    const CubeOffset c;
    const CheckResult r = c.check(Mesh{});
    EXPECT_FALSE(r.passed(c.options.tolerance));
    EXPECT_EQ(r.failures.size(), c.cloud.reference.size());
}

TEST(CheckOffset, FindsATriangleThatSagsBetweenItsTestPoints)
{
    // M a speck at the origin: its offset by 1 is the unit sphere. One flat triangle with its
    // corners on the sphere (polar angle 0.2, azimuths 0, 60 and 210 degrees) sags 0.01874 at
    // its corners, edge midpoints and centroid and 0.0199 near its circumcentre, away from all
    // of them. With t = 0.0192 those seven points pass and the triangle does not.
    Mesh speck;
    speck.positions = {{0, 0, 0}, {1e-7, 0, 0}, {0, 1e-7, 0}};
    speck.triangles = {{0, 1, 2}};
    auto on_sphere = [](double azimuth_deg) {
        const double a = 0.2, b = azimuth_deg * std::numbers::pi / 180;
        return glm::dvec3(std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a));
    };
    Mesh m;
    m.positions = {on_sphere(0), on_sphere(60), on_sphere(210)};
    m.triangles = {{0, 1, 2}};
    const TriangleTree grid(speck);
    const double t = 0.0192;
    const CheckResult r = check_offset(speck, grid, m, {.distance = 1, .tolerance = t});
    EXPECT_GT(r.output_deviation, t);
    EXPECT_LT(r.output_deviation, 0.01994);
    EXPECT_FALSE(r.passed(t));
}

TEST(CheckOffset, FindsAVertexMovedByThreeTolerances)
{
    const CubeOffset c;
    Mesh m = c.offset.mesh;
    // A vertex on the top face (z = 1 + d), moved up by 3 t.
    size_t v = 0;
    for (size_t i = 0; i < m.positions.size(); ++i)
        if (std::abs(m.positions[i].z - 1.1) < 1e-6 && std::abs(m.positions[i].x - 0.5) < 0.2 && std::abs(m.positions[i].y - 0.5) < 0.2) v = i;
    ASSERT_NE(v, 0u);
    m.positions[v].z += 3 * c.options.tolerance;
    const CheckResult r = c.check(m);
    EXPECT_FALSE(r.passed(c.options.tolerance));
    EXPECT_NEAR(r.output_deviation, 3 * c.options.tolerance, 1e-6); // the vertex sits at float-rounded 1.1
    EXPECT_LT(glm::length(r.output_where - m.positions[v]), 1e-12);
    EXPECT_FALSE(r.failures.empty());
}

TEST(CheckOffset, FindsCrossingTrianglesAShellInsideAndAMissingRegion)
{
    const CubeOffset c;
    const double t = c.options.tolerance;
    // Two small triangles crossing each other on the top face, both within t of it.
    {
        Mesh m = c.offset.mesh;
        const uint32_t b = uint32_t(m.positions.size());
        const double z = 1.1;
        m.positions.insert(m.positions.end(), {{0.40, 0.40, z}, {0.44, 0.40, z}, {0.40, 0.44, z},
                                               {0.41, 0.41, z - 0.5 * t}, {0.43, 0.41, z + 0.5 * t}, {0.41, 0.43, z + 0.5 * t}});
        m.triangles.push_back({b, b + 1, b + 2});
        m.triangles.push_back({b + 3, b + 4, b + 5});
        const CheckResult r = c.check(m);
        EXPECT_GE(r.crossing_pairs, 1u);
        EXPECT_FALSE(r.passed(t));
    }
    // A closed shell inside the solid, at distance d from the cube's faces: a cube offset
    // outward, then reversed and shrunk into the part... simply a small box inside it.
    {
        Mesh m = c.offset.mesh;
        const Mesh inner = shapes::box({0.45, 0.45, 0.45}, {0.55, 0.55, 0.55});
        const uint32_t b = uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), inner.positions.begin(), inner.positions.end());
        for (auto tri : inner.triangles) m.triangles.push_back({tri[0] + b, tri[1] + b, tri[2] + b});
        const CheckResult r = c.check(m);
        ASSERT_EQ(r.inside_components.size(), 1u);
        EXPECT_FALSE(r.passed(t));
        const Mesh dropped = without_components(m, r.component_of, r.inside_components);
        EXPECT_EQ(dropped.num_triangles(), c.offset.mesh.num_triangles());
    }
    // The top face's triangles pushed down by 2 t over a patch: the reference points there are
    // farther than t from the mesh, and so are the moved vertices from the offset.
    {
        Mesh m = c.offset.mesh;
        for (auto& p : m.positions)
            if (std::abs(p.z - 1.1) < 1e-6 && glm::length(glm::dvec3(p.x - 0.5, p.y - 0.5, 0)) < 0.2) p.z -= 2 * t;
        const CheckResult r = c.check(m);
        EXPECT_GT(r.reference_deviation, t);
        EXPECT_FALSE(r.passed(t));
    }
}

TEST(CheckOffset, TheReferenceSideAgreesWithEveryTriangle)
{
    // A dent in the top face, 1.6 t deep at its centre and 0 at its rim: the reference points
    // over it are as far from the mesh as their depth, through t and beyond. The check's cells
    // must find the same points farther than t, and the same largest distance, as a plain
    // distance to every triangle.
    const CubeOffset c;
    const double t = c.options.tolerance;
    Mesh m = c.offset.mesh;
    for (auto& p : m.positions) {
        const double r = glm::length(glm::dvec3(p.x - 0.5, p.y - 0.5, 0));
        if (std::abs(p.z - 1.1) < 1e-6 && r < 0.3) p.z -= 1.6 * t * (1 - r / 0.3);
    }
    const CheckResult r = c.check(m);
    size_t far = 0;
    double worst = 0;
    std::set<std::array<double, 3>> failed;
    for (const auto& p : r.failures) failed.insert({p.x, p.y, p.z});
    std::vector<uint32_t> top; // every triangle that may come within t of a point asked
    for (uint32_t f = 0; f < m.triangles.size(); ++f) {
        const glm::dvec3 p = m.positions[m.triangles[f][0]];
        if (p.z > 1.0 && std::abs(p.x - 0.5) < 0.4 && std::abs(p.y - 0.5) < 0.4) top.push_back(f);
    }
    size_t found = 0;
    for (const auto& p : c.cloud.reference) {
        if (p.z < 1.09 || std::abs(p.x - 0.5) > 0.32 || std::abs(p.y - 0.5) > 0.32) continue;
        double d2 = INFINITY;
        for (uint32_t f : top) {
            const auto& tri = m.triangles[f];
            d2 = std::min(d2, closest_point_on_triangle(p, m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]]).distance2);
        }
        const double dist = std::sqrt(d2);
        if (dist > t) ++far, worst = std::max(worst, dist);
        found += failed.count({p.x, p.y, p.z});
    }
    EXPECT_GT(far, 20u);
    EXPECT_EQ(found, far) << far;
    EXPECT_EQ(r.missed_reference.size(), far); // only points over the dent are missed
    EXPECT_NEAR(r.reference_deviation, worst, 1e-12);
}

TEST(CheckOffset, ACornerPointIsNotLetOffByANormalThatPointsBackIntoTheSolid)
{
    // A reference point 2 t from the cube's offset (inside it, over the top face) whose normal
    // points down: the offset solid is within t in front of it, as in front of a point on a
    // slit thinner than t, which may be closed. As a corner point it counts: the mean of three
    // sheets' directions can point back into the solid where the outside is wide open.
    const CubeOffset c;
    const double t = c.options.tolerance, d = c.options.distance;
    const std::vector<glm::dvec3> reference = {{0.5, 0.5, 1 + d - 2 * t}}, normal = {{0, 0, -1}};
    const std::vector<uint8_t> sheet_point = {0}, corner = {1};
    CheckOptions o{.distance = d, .tolerance = t, .reference = &reference, .reference_normal = &normal,
                   .reference_corner = &sheet_point};
    const CheckResult let_off = check_offset(c.input, c.grid, c.offset.mesh, o);
    EXPECT_EQ(let_off.reference_deviation, 0);
    o.reference_corner = &corner;
    const CheckResult r = check_offset(c.input, c.grid, c.offset.mesh, o);
    EXPECT_FALSE(r.passed(t));
    EXPECT_NEAR(r.reference_deviation, 2 * t, 0.5 * t);
}

TEST(CheckOffset, ATriangleAcrossACreaseIsSampledWhereItsEdgeMidpointsAreHalfAsFar)
{
    // An inside corner: floor z = 0 and wall x = 0, the outside where both are positive; the
    // offset's sheets z = d and x = d meet at a crease. A triangle from a floor point 1.6 t past
    // the crease to two wall points 20 t up cuts through the outside: along its edges the
    // deviation is min(x, z) - d, a tent peaking at 1.6 * 20 / 21.6 t = 1.48 t, 0.8 t at the
    // midpoints, 0.53 t at the centroid, 0 at the corners.
    const double d = 0.1, t = 1e-3, L = 1;
    Mesh corner;
    corner.positions = {{0, -L, 0}, {L, -L, 0}, {L, L, 0}, {0, L, 0}, {0, -L, L}, {0, L, L}};
    corner.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
    const TriangleTree grid(corner);
    Mesh cut;
    cut.positions = {{d + 1.6 * t, 0, d}, {d, -0.01, d + 20 * t}, {d, 0.01, d + 20 * t}};
    cut.triangles = {{0, 1, 2}};
    const CheckResult r = check_offset(corner, grid, cut, {.distance = d, .tolerance = t});
    EXPECT_FALSE(r.passed(t));
    EXPECT_GT(r.output_deviation, 0.9 * 1.48 * t);
    EXPECT_LE(r.output_deviation, 1.48 * t + 1e-12);
}

TEST(CheckOffset, FindsAWallOnTheMidPlaneOfASlotExactlyTwoDWide)
{
    // Every point of the slot's mid-plane x = 0.5 is at d from both walls, so the output side's
    // |dist - d| sees nothing wrong with a wall there; it lies inside the offset solid (the
    // solid on both sides of it), as the trim's rule says: walls facing each other at d. The
    // reference points (on the true offset, here the top face's offset z = 0.9) bound how far.
    const Mesh in = shapes::slot_block(0.2);
    const TriangleTree grid(in);
    const double d = 0.1, t = 1e-3;
    Mesh wall;
    wall.positions = {{0.5, 0.3, 0.6}, {0.5, 0.7, 0.6}, {0.5, 0.7, 0.75}, {0.5, 0.3, 0.75}};
    wall.triangles = {{0, 1, 2}, {0, 2, 3}};
    std::vector<glm::dvec3> reference, normal;
    for (int i = 0; i <= 10; ++i)
        for (int j = 0; j <= 10; ++j) reference.push_back({0.1 * i, 0.1 * j, 0.9}), normal.push_back({0, 0, 1});
    CheckOptions o{.distance = d, .tolerance = t, .reference = &reference, .reference_normal = &normal};
    const CheckResult blind = check_offset(in, grid, wall, o);
    EXPECT_LE(blind.output_deviation, 1e-12); // the distances alone do not see it
    o.gather = 4e-6, o.reference_gap = 0.05;
    const CheckResult r = check_offset(in, grid, wall, o);
    EXPECT_FALSE(r.passed(t));
    EXPECT_GT(r.interior_points, 0u);
    // Its lower edge is 0.3 below the nearest reference points; less the gap.
    EXPECT_NEAR(r.output_deviation, 0.3 - 0.05, 1e-9);
    EXPECT_NEAR(r.output_where.z, 0.6, 1e-12);
}

} // namespace
