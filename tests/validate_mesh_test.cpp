#include <numbers>

#include <gtest/gtest.h>

#include "shapes.h"
#include "input/validate_mesh.h"
#include "types/topology.h"

using namespace meshoffset;

namespace {

struct Expected {
    const char* name;
    size_t components;
    long genus;
    double volume; // < 0: not checked
};

void PrintTo(const Expected& e, std::ostream* os) { *os << e.name; }

class ShapeReport : public ::testing::TestWithParam<Expected> {};

TEST_P(ShapeReport, IsClosedManifoldWithKnownTopology)
{
    const Expected e = GetParam();
    const MeshReport r = validate_mesh(shapes::by_name(e.name));
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.nonmanifold_edges, 0u);
    EXPECT_EQ(r.nonmanifold_vertices, 0u);
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    EXPECT_EQ(r.components, e.components);
    EXPECT_EQ(r.genus, e.genus);
    EXPECT_GT(r.signed_volume, 0);
    if (e.volume >= 0) {
        EXPECT_NEAR(r.signed_volume, e.volume, 1e-9);
    }
    // Euler: sum over components of 2 - 2g.
    EXPECT_EQ(r.euler, long(2 * e.components) - 2 * e.genus);
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, ShapeReport,
    ::testing::Values(Expected{"cube", 1, 0, 1.0}, Expected{"box-with-hole", 1, 1, 0.4 * (1 - 0.16)},
                      Expected{"l-block", 1, 0, 0.75}, Expected{"staircase", 1, 0, 17 * 0.027},
                      Expected{"slot", 1, 0, 1.0 * (1.0 * 0.3 + 0.8 * 0.5)},
                      Expected{"slot-narrow", 1, 0, 0.99 * 0.3 + 0.8 * 0.5}, Expected{"two-cubes", 2, 0, 2.0},
                      // the cavity is a second, inward-facing shell: two components, both genus 0
                      Expected{"box-with-cavity", 2, 0, 1.0 - 1.0 / 27}, Expected{"cylinder", 1, 0, -1},
                      Expected{"icosphere", 1, 0, -1}, Expected{"torus", 1, 1, -1}, Expected{"washer", 1, 1, -1},
                      Expected{"cube-fans", 1, 0, 1.0},
                      Expected{"cube-nonuniform", 1, 0, 1.0}),
    [](const auto& param_info) {
        std::string n = param_info.param.name;
        for (auto& c : n) if (c == '-') c = '_';
        return n;
    });

TEST(ValidateMesh, CurvedShapesApproachTheirClosedFormVolumes)
{
    constexpr double pi = std::numbers::pi;
    // Inscribed polyhedra are a little smaller than the smooth solid.
    const double cyl = validate_mesh(shapes::cylinder(48, 0.5, 1.0)).signed_volume;
    EXPECT_LT(cyl, pi * 0.25);
    EXPECT_GT(cyl, 0.99 * pi * 0.25);
    const double sph = validate_mesh(shapes::icosphere(3, 0.5)).signed_volume;
    EXPECT_LT(sph, 4.0 / 3.0 * pi * 0.125);
    EXPECT_GT(sph, 0.98 * 4.0 / 3.0 * pi * 0.125);
    const double tor = validate_mesh(shapes::torus(0.5, 0.2, 48, 24)).signed_volume;
    EXPECT_LT(tor, 2 * pi * pi * 0.5 * 0.04);
    EXPECT_GT(tor, 0.98 * 2 * pi * pi * 0.5 * 0.04);
}

TEST(ValidateMesh, CountsOpenAndNonManifoldDefects)
{
    Mesh open = shapes::cube();
    open.triangles.pop_back();
    const MeshReport ro = validate_mesh(open);
    EXPECT_EQ(ro.boundary_edges, 3u);
    EXPECT_EQ(ro.genus, -1);

    // Two cubes sharing one edge: that edge has four faces.
    Mesh two = shapes::grid_solid({0, 1, 2}, {0, 1}, {0, 1, 2}, {1, 0, 0, 1});
    const MeshReport rt = validate_mesh(two);
    EXPECT_EQ(rt.nonmanifold_edges, 1u);
    EXPECT_EQ(rt.boundary_edges, 0u);

    // Two cubes sharing only a corner vertex: a non-manifold vertex, every edge fine.
    Mesh corner = shapes::grid_solid({0, 1, 2}, {0, 1, 2}, {0, 1, 2}, {1, 0, 0, 0, 0, 0, 0, 1});
    const MeshReport rc = validate_mesh(corner);
    EXPECT_EQ(rc.nonmanifold_vertices, 1u);
    EXPECT_EQ(rc.nonmanifold_edges, 0u);

    Mesh flipped_one = shapes::cube();
    std::swap(flipped_one.triangles[0][1], flipped_one.triangles[0][2]);
    EXPECT_EQ(validate_mesh(flipped_one).inconsistent_edges, 3u);

    Mesh nan = shapes::cube();
    nan.positions[3].y = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(validate_mesh(nan).nonfinite_vertices, 1u);
}

TEST(SurfaceCounts, AgreeWithValidateMeshOnCleanAndDefectiveMeshes)
{
    std::vector<std::pair<std::string, Mesh>> meshes;
    for (const char* name : {"cube", "box-with-hole", "two-cubes", "box-with-cavity", "torus", "cube-fans"})
        meshes.emplace_back(name, shapes::by_name(name));
    Mesh open = shapes::cube();
    open.triangles.pop_back();
    meshes.emplace_back("open", open);
    meshes.emplace_back("edge of four", shapes::grid_solid({0, 1, 2}, {0, 1}, {0, 1, 2}, {1, 0, 0, 1}));
    meshes.emplace_back("pinched corner", shapes::grid_solid({0, 1, 2}, {0, 1, 2}, {0, 1, 2}, {1, 0, 0, 0, 0, 0, 0, 1}));
    Mesh degenerate = shapes::cube();
    degenerate.triangles.push_back({0, 0, 1}); // a repeated index: edge 0-1 twice more
    degenerate.triangles.push_back({2, 2, 2}); // no edge at all: a component of its own
    meshes.emplace_back("repeated indices", degenerate);
    Mesh sheet = shapes::cube();
    sheet.triangles.resize(6); // three faces of the cube: one open sheet, a long boundary
    meshes.emplace_back("sheet", sheet);
    Mesh apart = shapes::cube();
    for (int k = 0; k < 2; ++k) apart.triangles.erase(apart.triangles.begin()); // a hole of four edges
    meshes.emplace_back("hole", apart);
    for (const auto& [name, m] : meshes) {
        const MeshReport r = validate_mesh(m);
        const SurfaceCounts c = surface_counts(m);
        EXPECT_EQ(c.boundary_edges, r.boundary_edges) << name;
        EXPECT_EQ(c.nonmanifold_edges, r.nonmanifold_edges) << name;
        EXPECT_EQ(c.nonmanifold_vertices, r.nonmanifold_vertices) << name;
        EXPECT_EQ(c.components, r.components) << name;
    }
    // The defects are there to be counted: each kind at least once above.
    EXPECT_EQ(surface_counts(meshes[7].second).nonmanifold_edges, 1u);
    EXPECT_EQ(surface_counts(meshes[8].second).nonmanifold_vertices, 1u);
    EXPECT_EQ(surface_counts(meshes[6].second).boundary_edges, 3u);
    EXPECT_EQ(surface_counts(meshes[9].second).components, 2u);
}

} // namespace
