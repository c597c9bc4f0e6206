// Defective input that still bounds a solid is offset, not refused (issue "real-world meshes"):
// shells touching at a vertex or an edge, overlapping and nested shells, duplicated, degenerate
// and flipped faces, cracks and missing triangles. Each is repaired (repair_input), offset, and
// judged by the evaluator against the solid it should be (the winding number's).

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <gtest/gtest.h>

#include "error.h"
#include "check/evaluate.h"
#include "operations.h"
#include "pipeline.h"
#include "input/repair_input.h"
#include "shapes.h"
#include "support/test_util.h"
#include "input/validate_mesh.h"
#include "io/write_mesh.h"
#include "cloud/offset_sheets.h"
#include "cloud/sample_surface.h"
#include "cloud/trim_exact.h"
#include "index/triangle_tree.h"
#include "input/solid.h"
#include "geom/winding.h"
#include "types/topology.h"

using namespace meshoffset;

namespace {

using test::joined;

struct Offset {
    OffsetResult result;
    EvalResult eval;
    double t = 0;
};

//! Repair \p in, offset it by \p d, evaluate against \p truth (the clean solid it stands for).
Offset offset_defective(const Mesh& in, const Mesh& truth, double d)
{
    const RepairResult rr = repair_input(in);
    require_inside(rr);
    Offset o;
    o.t = 1e-3 * bounding_box(truth).diagonal();
    o.result = offset_mesh(rr.mesh, {.distance = d, .tolerance = o.t});
    o.eval = evaluate_offset(truth, o.result.mesh, {.distance = d, .tolerance = o.t});
    return o;
}

void expect_closed_within_t(const Offset& o, size_t components = 1)
{
    ASSERT_TRUE(o.result.ok()) << o.result.stats.json();
    EXPECT_EQ(o.eval.boundary_edges, 0u);
    EXPECT_EQ(o.eval.nonmanifold_edges, 0u);
    EXPECT_EQ(o.eval.nonmanifold_vertices, 0u);
    EXPECT_EQ(o.eval.self_intersections, 0u);
    EXPECT_EQ(o.eval.components, components);
    EXPECT_LE(o.eval.hausdorff(), o.t) << o.eval.json();
    EXPECT_LE(o.eval.crease_error, o.t) << o.eval.json();
}

std::vector<char> cells(int n, std::initializer_list<int> occupied)
{
    std::vector<char> c(n * n * n, 0);
    for (int i : occupied) c[i] = 1;
    return c;
}

TEST(RealWorld, CubesSharingOnlyAVertexOrAnEdge)
{
    const std::vector<double> g = {0, 1, 2};
    // Cells (0,0,0) and (1,1,1): one vertex shared; (0,0,0) and (1,1,0): one edge shared.
    for (const int other : {1 + 2 * (1 + 2 * 1), 1 + 2 * 1}) {
        const Mesh two = shapes::grid_solid(g, g, g, cells(2, {0, other}));
        const MeshReport rep = validate_mesh(two);
        EXPECT_FALSE(rep.manifold());
        const Offset o = offset_defective(two, two, 0.1);
        expect_closed_within_t(o);
    }
}

TEST(RealWorld, OverlappingCubesOffsetAsTheirUnion)
{
    const Mesh a = shapes::cube(), b = shapes::box({0.5, 0.25, 0.3}, {1.5, 1.25, 1.3});
    const Mesh both = joined(a, b);
    const Offset o = offset_defective(both, both, 0.1);
    expect_closed_within_t(o);
    EXPECT_GT(o.result.stats.solid_faces_crossed, 0u);
    EXPECT_GT(o.result.stats.inside_points, 0u);
}

TEST(RealWorld, NestedCubeFacingOutIsInsideTheUnion)
{
    const double d = 0.1;
    const Mesh outer = shapes::cube();
    const Mesh nested = joined(outer, shapes::box({0.3, 0.3, 0.3}, {0.6, 0.6, 0.6}));
    const Offset o = offset_defective(nested, outer, d);
    expect_closed_within_t(o);
    // Steiner: the unit cube grown by d.
    const double steiner = 1 + 6 * d + 3 * std::numbers::pi * d * d + 4.0 / 3 * std::numbers::pi * d * d * d;
    EXPECT_NEAR(o.eval.volume, steiner, (6 + 12 * d) * o.t);
}

TEST(RealWorld, BoxesStackedFaceToFaceOffsetAsOneBlock)
{
    // A small box standing on a large one, its bottom lying on the large one's top (two shells
    // exported as they were modelled, as stacked gears are): the top face has the solid in front
    // of its middle only, and the small box's bottom has it in front everywhere.
    const Mesh lower = shapes::box({0, 0, 0}, {1, 1, 0.5}), upper = shapes::box({0.25, 0.25, 0.5}, {0.75, 0.75, 1});
    const std::vector<double> xy = {0, 0.25, 0.75, 1}, z = {0, 0.5, 1};
    const Mesh block = shapes::grid_solid(xy, xy, z, {1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0});
    const Offset o = offset_defective(joined(lower, upper), block, 0.1);
    expect_closed_within_t(o);
    EXPECT_GT(o.result.stats.inside_points, 0u);
}

TEST(RealWorld, NestedCubeFacingOutIsNoWallOfTheInwardOffset)
{
    // Inward, the nested cube is a wall inside the part with material on both sides: no part of
    // the surface. Within d of the shrunk box it must not trim it (1210 boundary edges when it
    // did), nor grow a shell of its own around it (a second component at smaller d).
    const Mesh outer = shapes::box({-1, -1, -1}, {2, 2, 2});
    const Mesh nested = joined(outer, shapes::cube());
    for (const double d : {0.1, 0.6}) {
        const Offset o = offset_defective(nested, outer, -d);
        expect_closed_within_t(o);
        EXPECT_NEAR(o.eval.volume, std::pow(3 - 2 * d, 3), 24 * o.t) << d; // the box, shrunk by d
    }
}

TEST(RealWorld, NestedCubeFacingInIsACavity)
{
    const Mesh outer = shapes::cube();
    const Mesh cavity = reversed(shapes::box({0.2, 0.2, 0.2}, {0.8, 0.8, 0.8}));
    const Mesh both = joined(outer, cavity);
    const RepairResult rr = repair_input(both);
    EXPECT_EQ(rr.components_flipped, 0u); // a cavity, not an inverted shell
    const Offset o = offset_defective(both, both, 0.1);
    expect_closed_within_t(o, 2);
}

TEST(RealWorld, DuplicatedDegenerateAndFlippedFaces)
{
    const double d = 0.1;
    const Mesh cube = shapes::cube_fans(8);
    {
        Mesh dup = cube;
        dup.triangles.push_back(dup.triangles[5]);
        const RepairResult rr = repair_input(dup);
        EXPECT_EQ(rr.duplicates_dropped, 1u);
        expect_closed_within_t(offset_defective(dup, cube, d));
    }
    {
        // Zero-area slivers: a vertex in the middle of an edge's span, fanned flat.
        Mesh sliver = cube;
        const auto t = sliver.triangles[0];
        const uint32_t mid = uint32_t(sliver.positions.size());
        sliver.positions.push_back(0.5 * (sliver.positions[t[0]] + sliver.positions[t[1]]));
        sliver.triangles.push_back({t[0], mid, t[1]});
        sliver.triangles.push_back({t[1], mid, t[0]});
        const RepairResult rr = repair_input(sliver);
        EXPECT_EQ(rr.degenerate_dropped, 2u);
        expect_closed_within_t(offset_defective(sliver, cube, d));
    }
    {
        Mesh flipped = cube;
        size_t n = 0;
        for (size_t f = 50; f < flipped.triangles.size(); f += 100, ++n) std::swap(flipped.triangles[f][1], flipped.triangles[f][2]);
        const RepairResult rr = repair_input(flipped);
        EXPECT_EQ(rr.faces_flipped, n);
        expect_closed_within_t(offset_defective(flipped, cube, d));
    }
}

TEST(RealWorld, CrackAndMissingTrianglesAreClosed)
{
    const double d = 0.1;
    {
        // A T-junction left open: one face's edge split on one side only.
        Mesh crack = shapes::cube();
        const auto t = crack.triangles[0];
        const uint32_t mid = uint32_t(crack.positions.size());
        crack.positions.push_back(0.5 * (crack.positions[t[0]] + crack.positions[t[1]]));
        crack.triangles[0] = {t[0], mid, t[2]};
        crack.triangles.push_back({mid, t[1], t[2]});
        EXPECT_GT(validate_mesh(crack).boundary_edges, 0u);
        expect_closed_within_t(offset_defective(crack, shapes::cube(), d));
    }
    {
        const Mesh sphere = shapes::icosphere();
        Mesh holes = sphere;
        for (int k = 0; k < 3; ++k) holes.triangles.erase(holes.triangles.begin() + 40 * (k + 1));
        const RepairResult rr = repair_input(holes);
        EXPECT_EQ(rr.holes_filled, 3u);
        expect_closed_within_t(offset_defective(holes, sphere, d));
    }
}

TEST(RealWorld, AnOpenSheetHasNoInside)
{
    Mesh sheet;
    sheet.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
    const RepairResult rr = repair_input(sheet);
    EXPECT_GT(rr.ambiguous_area, 0.9);
    EXPECT_THROW(require_inside(rr), InputError);
}

TEST(RealWorld, CliWarnsOncePerKindAndStrictRefuses)
{
    test::TempDir dir;
    Mesh dup = shapes::cube();
    dup.triangles.push_back(dup.triangles[3]);
    std::swap(dup.triangles[7][1], dup.triangles[7][2]);
    write_mesh(dup, dir.path("dup.off"));
    const test::CliRun r = test::run_cli("offset " + dir.path("dup.off") + " " + dir.path("out.ply") + " -d 0.1");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: 1 duplicate faces dropped"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("warning: 1 faces flipped"), std::string::npos) << r.err;
    const test::CliRun strict = test::run_cli("offset " + dir.path("dup.off") + " " + dir.path("strict.ply") + " -d 0.1 --strict");
    EXPECT_EQ(strict.exit_code, int(ExitCode::input_topology)) << strict.err;
}

} // namespace

TEST(RealWorld, PointsShareTheWindingNumberOnlyWithinTheirClearance)
{
    // Overlapping and stacked shells: many sheet points inside the union. Asking one point per
    // cell of the clearance must clear exactly the points that asking each one clears.
    const double d = 0.1, slack = 1e-5;
    const Mesh stacked = joined(shapes::box({0, 0, 0}, {1, 1, 0.5}), shapes::box({0.25, 0.25, 0.5}, {0.75, 0.75, 1}));
    const Mesh overlapping = joined(shapes::cube(), shapes::box({0.5, 0.25, 0.3}, {1.5, 1.25, 1.3}));
    for (const Mesh* m : {&stacked, &overlapping}) {
        const MeshTopology topo = build_topology(*m);
        const TriangleTree grid(*m);
        const Samples samples = sample_surface(*m, topo, {.spacing = 0.01, .seed = 1});
        const OffsetCloud sheets = make_offset_sheets(*m, topo, samples, {.distance = d, .spacing = 0.01}).cloud;
        const TrimResult trim = trim_exact(grid, sheets, {}, {.distance = d, .slack = slack, .search = 0.02});
        const Solid solid(*m, topo);
        std::vector<uint8_t> each = trim.valid, shared = trim.valid;
        const size_t n_each = keep_outside(solid, sheets.position, sheets.sheet, each, &trim.closer);
        const size_t n_shared = keep_outside(solid, sheets.position, sheets.sheet, shared, &trim.closer, d - slack);
        EXPECT_GT(n_each, 1000u);
        EXPECT_EQ(n_shared, n_each);
        EXPECT_TRUE(shared == each);
    }
}

TEST(RealWorld, ClosedShellsThatCrossNothingAreJudgedAsEachFaceWouldBe)
{
    // Closed, oriented shells that cross nothing take one reading a shell (none for a single
    // one): the answer for every face must be the exact winding number's just in front of it
    // (and, for the complement, just behind it: the part's material on both sides is a wall
    // inside the part).
    const Mesh outer = shapes::box({-1, -1, -1}, {2, 2, 2}), inner = shapes::cube(), far = shapes::box({5, 5, 5}, {6, 6, 6});
    struct Case {
        Mesh mesh;
        bool complement;
        size_t off; // faces with the solid in front
    };
    const std::vector<Case> cases = {
        {inner, false, 0},
        {reversed(inner), true, 0},
        {joined(outer, inner), false, inner.triangles.size()},           // nested, facing out: inside the union
        {joined(outer, reversed(inner)), false, 0},                      // a cavity
        {joined(inner, far), false, 0},                                  // apart
        {reversed(joined(outer, inner)), true, inner.triangles.size()},  // its complement: a wall inside the part
        {reversed(joined(outer, reversed(inner))), true, 0},             // the complement of a hollow box
    };
    for (const Case& c : cases) {
        const MeshTopology topo = build_topology(c.mesh);
        const Solid solid(c.mesh, topo, {.complement = c.complement});
        size_t off = 0;
        for (uint32_t f = 0; f < c.mesh.triangles.size(); ++f) {
            const auto& t = c.mesh.triangles[f];
            const glm::dvec3 a = c.mesh.positions[t[0]], b = c.mesh.positions[t[1]], e = c.mesh.positions[t[2]];
            const glm::dvec3 n = glm::normalize(glm::cross(b - a, e - a));
            const double front = winding_number(c.mesh, (a + b + e) / 3.0 + 1e-4 * n);
            const double behind = winding_number(c.mesh, (a + b + e) / 3.0 - 1e-4 * n);
            const bool wall = solid.inside_at(front) || (c.complement && !solid.inside_at(behind));
            const OnBoundary want = wall ? OnBoundary::no : OnBoundary::yes;
            EXPECT_EQ(solid.sheet({SheetKind::plane, f}), want) << "face " << f;
            off += want == OnBoundary::no;
        }
        EXPECT_EQ(off, c.off);
        EXPECT_EQ(solid.faces_off, c.off);
        EXPECT_EQ(solid.faces_crossed, 0u);
    }
}

//! The walls (\p caps false) or the caps (fans from \p c) of the prism over polygon \p poly of
//! the (x, z) plane, y from 0 to 1. Walls and caps of one polygon bound a region whose winding
//! number at (x, y, z) is the polygon's at (x, z), whatever the polygon crosses.
Mesh prism_part(const std::vector<glm::dvec2>& poly, bool caps, glm::dvec2 c = {})
{
    Mesh m;
    const uint32_t n = uint32_t(poly.size());
    for (double y : {0.0, 1.0})
        for (const auto& p : poly) m.positions.push_back({p.x, y, p.y});
    m.positions.push_back({c.x, 0, c.y});
    m.positions.push_back({c.x, 1, c.y});
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t j = (i + 1) % n;
        if (caps) {
            m.triangles.push_back({2 * n, i, j});
            m.triangles.push_back({2 * n + 1, n + j, n + i});
        } else {
            m.triangles.push_back({i, n + j, j});
            m.triangles.push_back({i, n + i, n + j});
        }
    }
    weld_unreferenced(m);
    return m;
}

TEST(RealWorld, AFoldedOverLoopIsOffsetOnBothSides)
{
    // The top of a unit square prism runs left and, at x = 0.75, loops over itself clockwise
    // (through X up to A, across to B, down through X again): inside the loop the winding number
    // is -1, so its walls have the outside on both sides (cat_01.stl's seams are such folds),
    // and the two walls through X cross there, each a normal face below X and such a face above
    // it. The loop is thinner than 2d: the offset is that of the prism with the loop's triangle
    // filled, the union of two clean prisms touching along an edge. (Coordinates in halves and
    // quarters: X lies exactly on both walls. The caps are tiled without overlaps: a cap that
    // lays pairs of opposite triangles over the outside has faces there like any.)
    const double d = 0.1;
    const glm::dvec2 x(0.5, 1.125), a(0.25, 1.25), b(1.0, 1.375), c(0.5, 0.5), lc = (x + a + b) / 3.0;
    const std::vector<glm::dvec2> body = {{0, 0}, {1, 0}, {1, 1}, {0.75, 1}, x, {0.25, 1}, {0, 1}};
    const Mesh folded = joined(joined(prism_part({{0, 0}, {1, 0}, {1, 1}, {0.75, 1}, a, b, {0.25, 1}, {0, 1}}, false),
                                      prism_part(body, true, c)),
                               prism_part({x, a, b}, true, lc));
    const Mesh truth = joined(joined(prism_part(body, false), prism_part(body, true, c)),
                              joined(prism_part({x, b, a}, false), prism_part({x, b, a}, true, lc)));
    const RepairResult rr = repair_input(folded);
    EXPECT_EQ(rr.components_flipped + rr.faces_flipped, 0u);
    EXPECT_GT(rr.fins_doubled, 0u);
    const Offset o = offset_defective(folded, truth, d);
    expect_closed_within_t(o);
}

TEST(RealWorld, InfoSaysHowShellsMeet)
{
    // Each of these is closed and 2-manifold shell by shell, and none is a clean part: info
    // says how the shells cross, lie on each other or nest.
    const Mesh overlapping = joined(shapes::cube(), shapes::box({0.5, 0.25, 0.3}, {1.5, 1.25, 1.3}));
    const Mesh stacked = joined(shapes::box({0, 0, 0}, {1, 1, 0.5}), shapes::box({0.25, 0.25, 0.5}, {0.75, 0.75, 1}));
    const Mesh nested = joined(shapes::cube(), shapes::box({0.3, 0.3, 0.3}, {0.6, 0.6, 0.6}));
    const Reading a = how_read(overlapping, validate_mesh(overlapping));
    EXPECT_GT(a.crossing_pairs, 0u);
    EXPECT_EQ(a.shells_inside, 0u);
    const Reading b = how_read(stacked, validate_mesh(stacked));
    EXPECT_EQ(b.crossing_pairs, 0u);
    EXPECT_GT(b.stacked_pairs, 0u);
    const Reading c = how_read(nested, validate_mesh(nested));
    EXPECT_EQ(c.crossing_pairs + c.stacked_pairs, 0u);
    EXPECT_EQ(c.shells_inside, 1u);
    for (const Reading* r : {&a, &b, &c}) EXPECT_EQ(r->verdict.find("clean"), std::string::npos) << r->verdict;
    const Mesh cube = shapes::cube();
    const Reading d = how_read(cube, validate_mesh(cube));
    EXPECT_EQ(d.crossing_pairs + d.stacked_pairs + d.shells_inside, 0u);
    EXPECT_EQ(d.verdict, "a clean closed 2-manifold");
}
