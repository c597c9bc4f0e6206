// Beyond the paper: inward (negative) offsets and hollowing, against closed-form answers.

#include <cmath>
#include <numbers>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "error.h"

#include "check/evaluate.h"
#include "io/load_mesh.h"
#include "pipeline.h"
#include "shapes.h"
#include "support/test_util.h"
#include "input/two_sided.h"
#include "input/validate_mesh.h"
#include "io/write_mesh.h"

using namespace meshoffset;

namespace {

TEST(Inward, CubeShrinksWithSharpEdgesAndTheRightVolume)
{
    const Mesh cube = shapes::cube();
    const double D = 0.1, t = 1e-3 * bounding_box(cube).diagonal();
    const OffsetResult r = offset_mesh(cube, {.distance = -D, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    const EvalResult e = evaluate_offset(cube, r.mesh, {.distance = -D, .tolerance = t});
    EXPECT_LE(e.hausdorff(), t) << e.json();
    EXPECT_LE(e.crease_error, t) << e.json();
    EXPECT_EQ(e.self_intersections, 0u);
    EXPECT_EQ(e.components, 1u);
    // (1 - 2D)^3, within the tolerance times the area.
    const double side = 1 - 2 * D;
    EXPECT_NEAR(e.volume, side * side * side, 6 * side * side * t) << e.json();
    const Box box = bounding_box(r.mesh);
    EXPECT_NEAR(box.lo.x, D, t);
    EXPECT_NEAR(box.hi.z, 1 - D, t);
}

TEST(Inward, ThinBarVanishesAndThePartSplits)
{
    // Two 0.4 cubes joined by a 0.1 x 0.1 bar: eroded by 0.08 the bar is gone.
    std::vector<char> occupied(27, 0);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) occupied[i + 3 * (j + 3 * k)] = i != 1 || (j == 1 && k == 1);
    const std::vector<double> xs{0, 0.4, 0.6, 1.0}, yz{0, 0.45, 0.55, 1.0};
    const Mesh dumbbell = shapes::grid_solid(xs, yz, yz, occupied);
    const double t = 1e-3 * bounding_box(dumbbell).diagonal();
    const OffsetResult r = offset_mesh(dumbbell, {.distance = -0.08, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    EXPECT_EQ(r.stats.components, 2u);
    const EvalResult e = evaluate_offset(dumbbell, r.mesh, {.distance = -0.08, .tolerance = t});
    EXPECT_LE(e.hausdorff(), t) << e.json();
    EXPECT_EQ(e.self_intersections, 0u);
}

TEST(Inward, SlabThinnerThanTwiceTheDistanceVanishesWithAMessage)
{
    test::TempDir dir;
    write_mesh(shapes::box({0, 0, 0}, {1, 1, 0.1}), dir.path("slab.off"));
    const test::CliRun r = test::run_cli("offset " + dir.path("slab.off") + " " + dir.path("out.ply") + " -d -0.06");
    EXPECT_EQ(r.exit_code, int(ExitCode::bad_distance)) << r.err;
    EXPECT_NE(r.err.find("nothing is left"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path("out.ply")));
}

TEST(Hollow, CubeHasTwoShellsAndTheWallVolume)
{
    test::TempDir dir;
    write_mesh(shapes::cube(), dir.path("cube.off"));
    const test::CliRun r = test::run_cli("hollow " + dir.path("cube.off") + " " + dir.path("shell.ply") + " --wall 0.1 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const LoadResult shell = load_mesh(dir.path("shell.ply"));
    EXPECT_EQ(shell.report.components, 2u);
    EXPECT_EQ(shell.report.boundary_edges, 0u);
    EXPECT_EQ(shell.report.nonmanifold_edges, 0u);
    EXPECT_EQ(shell.report.inconsistent_edges, 0u);
    const double t = 1e-3 * std::sqrt(3.0);
    EXPECT_NEAR(shell.report.signed_volume, 1 - 0.8 * 0.8 * 0.8, 6 * (1 + 0.64) * t);
    EXPECT_EQ(count_self_intersections(shell.mesh), 0u);
    // A wall too thick for the part is refused, and nothing is written.
    const test::CliRun thick = test::run_cli("hollow " + dir.path("cube.off") + " " + dir.path("x.ply") + " --wall 0.6 -q");
    EXPECT_EQ(thick.exit_code, int(ExitCode::bad_distance)) << thick.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path("x.ply")));
}

} // namespace

namespace {

//! An n x n grid sheet over [0, 1]^2 at z = 0, optionally bent up along x = 1 (then 2n x n).
Mesh grid_sheet(int n, bool bent)
{
    Mesh m;
    const int nx = bent ? 2 * n : n;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= nx; ++i) {
            const double x = double(i) / n, y = double(j) / n;
            m.positions.push_back(x <= 1 ? glm::dvec3(x, y, 0) : glm::dvec3(1 + 0.6 * (x - 1), y, 0.8 * (x - 1)));
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < nx; ++i) {
            const uint32_t a = uint32_t(j * (nx + 1) + i), b = a + 1, c = a + uint32_t(nx + 1), d = c + 1;
            m.triangles.push_back({a, b, d});
            m.triangles.push_back({a, d, c});
        }
    return m;
}

TEST(Thicken, FlatSquareHasTheSteinerVolume)
{
    // A flat convex sheet of area A and perimeter P thickened by D: 2AD + (pi/2)PD^2 + (4/3)pi D^3.
    const Mesh sheet = grid_sheet(4, false);
    const double D = 0.1, t = 1e-3 * bounding_box(sheet).diagonal();
    const OffsetResult r = offset_mesh(make_two_sided(sheet), {.distance = D, .tolerance = t});
    ASSERT_TRUE(r.ok()) << r.stats.json();
    const double want = 2 * D + std::numbers::pi / 2 * 4 * D * D + 4.0 / 3 * std::numbers::pi * D * D * D;
    const MeshReport rep = validate_mesh(r.mesh);
    const double area = 2 + 4 * std::numbers::pi * D + 4 * std::numbers::pi * D * D; // of the thickened surface
    EXPECT_NEAR(rep.signed_volume, want, area * t);
    EXPECT_EQ(rep.components, 1u);
    EXPECT_EQ(rep.genus, 0);
    const EvalResult e = evaluate_offset(make_two_sided(sheet), r.mesh, {.distance = D, .tolerance = t});
    EXPECT_LE(e.hausdorff(), t) << e.json();
    EXPECT_EQ(e.self_intersections, 0u);
}

TEST(Thicken, BentSheetThroughTheCli)
{
    test::TempDir dir;
    write_mesh(grid_sheet(6, true), dir.path("bent.off"));
    // offset refuses an open sheet and names thicken; thicken refuses a closed mesh.
    const test::CliRun off = test::run_cli("offset " + dir.path("bent.off") + " " + dir.path("x.ply") + " -d 0.08");
    EXPECT_EQ(off.exit_code, int(ExitCode::input_topology));
    EXPECT_NE(off.err.find("meshoffset thicken"), std::string::npos) << off.err;
    write_mesh(shapes::cube(), dir.path("cube.off"));
    EXPECT_EQ(test::run_cli("thicken " + dir.path("cube.off") + " " + dir.path("x.ply") + " -d 0.1").exit_code,
              int(ExitCode::input_topology));
    const test::CliRun r = test::run_cli("thicken " + dir.path("bent.off") + " " + dir.path("t.ply") + " -d 0.08 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const test::CliRun e = test::run_cli("eval " + dir.path("bent.off") + " " + dir.path("t.ply") + " -d 0.08 --json");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const double t = 1e-3 * std::sqrt(1.6 * 1.6 + 1 + 0.8 * 0.8);
    const auto j = nlohmann::json::parse(e.out);
    const auto value = [&](const std::string& key) { return j.at(key).get<double>(); };
    EXPECT_LE(value("hausdorff"), t) << e.out;
    EXPECT_LE(value("crease_error"), t) << e.out;
    EXPECT_EQ(value("self_intersections"), 0) << e.out;
    EXPECT_EQ(value("boundary_edges"), 0) << e.out;
}

} // namespace

namespace {

TEST(Thicken, TwoSidedSurfaceIsClosedAndManifoldWhereFacesHaveSeveralChords)
{
    // A 3 x 3 grid sheet without its centre cell: next to the hole, faces have two or three
    // edges between boundary vertices, each split once, from both faces.
    Mesh sheet = grid_sheet(3, false);
    std::vector<std::array<uint32_t, 3>> kept;
    for (size_t f = 0; f < sheet.triangles.size(); ++f)
        if (f / 2 != 4) kept.push_back(sheet.triangles[f]); // cell (1, 1) is faces 8 and 9
    sheet.triangles = kept;
    const MeshReport in = validate_mesh(sheet);
    ASSERT_GT(in.boundary_edges, 0u);
    const MeshReport r = validate_mesh(make_two_sided(sheet));
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.nonmanifold_edges, 0u);
    EXPECT_EQ(r.nonmanifold_vertices, 0u);
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    EXPECT_NEAR(r.signed_volume, 0, 1e-12);
}

} // namespace
