#include <cmath>
#include <filesystem>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "error.h"
#include "io/load_mesh.h"
#include "shapes.h"
#include "support/test_util.h"
#include "io/write_mesh.h"

using namespace meshoffset;

namespace {

// Largest distance from a vertex of a to the nearest vertex of b (brute force oracle).
double vertex_hausdorff(const Mesh& a, const Mesh& b)
{
    double worst = 0;
    for (const auto& p : a.positions) {
        double best = 1e300;
        for (const auto& q : b.positions) best = std::min(best, glm::length(p - q));
        worst = std::max(worst, best);
    }
    return worst;
}

struct Format {
    const char* ext;
    bool binary;
    double precision; // binary STL holds floats; every other format doubles
};

void PrintTo(const Format& f, std::ostream* os) { *os << f.ext << (f.binary ? " binary" : " ascii"); }

class RoundTrip : public ::testing::TestWithParam<Format> {};

TEST_P(RoundTrip, PreservesGeometryAndTopology)
{
    const Format f = GetParam();
    test::TempDir dir;
    Mesh m = shapes::torus(); // curved, so every coordinate carries many digits
    for (auto& p : m.positions) p += glm::dvec3(12.3456789, -7.0, 0.1);
    const std::string path = dir.path(std::string("t.") + f.ext);
    write_mesh(m, path, {.binary = f.binary});
    const LoadResult back = load_mesh(path);
    EXPECT_EQ(back.mesh.num_vertices(), m.num_vertices());
    EXPECT_EQ(back.mesh.num_triangles(), m.num_triangles());
    EXPECT_LE(vertex_hausdorff(m, back.mesh), f.precision);
    EXPECT_LE(vertex_hausdorff(back.mesh, m), f.precision);
    EXPECT_TRUE(back.report.closed());
    EXPECT_TRUE(back.report.manifold());
    EXPECT_EQ(back.report.genus, 1);
    EXPECT_FALSE(back.flipped);
    EXPECT_EQ(dir.files().size(), 1u) << "temporary file left behind";
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(Format{"off", false, 0}, Format{"obj", false, 0},
                                           Format{"ply", true, 0}, Format{"ply", false, 0},
                                           Format{"stl", true, 1e-5}, Format{"stl", false, 0}),
                         [](const auto& param_info) {
                             return std::string(param_info.param.ext) + (param_info.param.binary ? "_binary" : "_ascii");
                         });

TEST(LoadMesh, StlSoupIsWelded)
{
    // STL stores every triangle with its own three corners; after loading they are shared.
    test::TempDir dir;
    const Mesh cube = shapes::cube();
    write_mesh(cube, dir.path("c.stl"), {.binary = true});
    const LoadResult r = load_mesh(dir.path("c.stl"));
    EXPECT_EQ(r.mesh.num_vertices(), 8u);
    EXPECT_EQ(r.report.euler, 2);
    EXPECT_NEAR(r.report.signed_volume, 1.0, 1e-6);
}

TEST(LoadMesh, InvertedMeshIsFlippedOutward)
{
    test::TempDir dir;
    Mesh m = shapes::cube();
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    write_mesh(m, dir.path("inv.off"));
    const LoadResult r = load_mesh(dir.path("inv.off"));
    EXPECT_TRUE(r.flipped);
    EXPECT_NEAR(r.report.signed_volume, 1.0, 1e-12);
}

TEST(LoadMesh, QuadsAreTriangulated)
{
    test::TempDir dir;
    test::write_file(dir.path("q.off"), "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                        "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n");
    const LoadResult r = load_mesh(dir.path("q.off"));
    EXPECT_EQ(r.mesh.num_triangles(), 12u);
    EXPECT_NEAR(r.report.signed_volume, 1.0, 1e-12);
    EXPECT_TRUE(r.report.closed());
}

TEST(LoadMesh, BadFilesThrowWithTheirCodes)
{
    test::TempDir dir;
    auto code_of = [](const std::string& p) {
        try {
            load_mesh(p);
        } catch (const InputError& e) {
            return e.code();
        }
        return ExitCode::ok;
    };
    EXPECT_EQ(code_of(dir.path("missing.off")), ExitCode::input_missing);
    test::write_file(dir.path("empty.stl"), "");
    EXPECT_EQ(code_of(dir.path("empty.stl")), ExitCode::input_corrupt);
    test::write_file(dir.path("m.xyz"), "1 2 3\n");
    EXPECT_EQ(code_of(dir.path("m.xyz")), ExitCode::input_corrupt);
    test::write_file(dir.path("junk.off"), "this is not a mesh\n");
    EXPECT_EQ(code_of(dir.path("junk.off")), ExitCode::input_corrupt);
    test::write_file(dir.path("trunc.off"), "OFF\n8 12 0\n0 0 0\n1 0 0\n");
    EXPECT_EQ(code_of(dir.path("trunc.off")), ExitCode::input_corrupt);
}

TEST(WriteMesh, RefusesBadOutputPaths)
{
    test::TempDir dir;
    write_mesh(shapes::cube(), dir.path("in.off"));
    auto code_of = [](const std::string& out, const std::string& in) {
        try {
            check_output_path(out, in);
        } catch (const InputError& e) {
            return e.code();
        }
        return ExitCode::ok;
    };
    EXPECT_EQ(code_of(dir.path("in.off"), dir.path("in.off")), ExitCode::output_path);
    EXPECT_EQ(code_of(dir.path("sub/../in.off"), dir.path("in.off")), ExitCode::output_path);
    EXPECT_EQ(code_of(dir.path("nodir/out.off"), dir.path("in.off")), ExitCode::output_path);
    EXPECT_EQ(code_of(dir.path("out.txt"), dir.path("in.off")), ExitCode::output_path);
    EXPECT_EQ(code_of(dir.path("out.stl"), dir.path("in.off")), ExitCode::ok);
}

} // namespace

namespace {

TEST(WriteMesh, NonManifoldFacesKeepTheirCorners)
{
    // A fan of fins on one edge (non-manifold) is written as it is, each face on its corners
    // (OpenMesh's writer, used before, put such faces on copies of their vertices, read freed
    // memory doing it, and rounded every coordinate to a float).
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}};
    for (int i = 0; i < 200; ++i) {
        const double a = 0.03 * i;
        m.positions.push_back({0.5, std::cos(a), std::sin(a)});
        m.triangles.push_back({0, 1, uint32_t(m.positions.size() - 1)});
    }
    test::TempDir dir;
    write_mesh(m, dir.path("fins.off"));
    const LoadResult back = load_mesh(dir.path("fins.off"));
    ASSERT_EQ(back.mesh.num_triangles(), m.num_triangles());
    for (size_t t = 0; t < m.num_triangles(); ++t)
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(back.mesh.positions[back.mesh.triangles[t][k]], m.positions[m.triangles[t][k]])
                << "triangle " << t;
}

} // namespace
