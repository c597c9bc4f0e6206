// Beyond the paper: inward (negative) offsets and hollowing, against closed-form answers.

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "error.h"

#include "evaluate.h"
#include "load_mesh.h"
#include "pipeline.h"
#include "shapes.h"
#include "support/test_util.h"
#include "validate_mesh.h"
#include "write_mesh.h"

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
