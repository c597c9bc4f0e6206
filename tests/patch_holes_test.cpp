#include <gtest/gtest.h>

#include "patch_holes.h"
#include "shapes.h"
#include "validate_mesh.h"

using namespace meshoffset;

TEST(PatchHoles, ClosesAMissingQuadWithOutwardTriangles)
{
    Mesh m = shapes::cube();
    m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 2); // one whole face
    ASSERT_EQ(validate_mesh(m).boundary_edges, 4u);
    const PatchResult r = patch_holes(m);
    EXPECT_EQ(r.holes_patched, 1u);
    EXPECT_EQ(r.largest_patched, 4u);
    const MeshReport rep = validate_mesh(r.mesh);
    EXPECT_EQ(rep.boundary_edges, 0u);
    EXPECT_EQ(rep.nonmanifold_edges, 0u);
    EXPECT_EQ(rep.inconsistent_edges, 0u);
    EXPECT_NEAR(rep.signed_volume, 1.0, 1e-12);
}

TEST(PatchHoles, LeavesLoopsAboveTheLimitOpen)
{
    Mesh m = shapes::cylinder(48);
    // Drop the top cap: a 48-edge loop.
    std::vector<std::array<uint32_t, 3>> kept;
    for (size_t i = 0; i < m.triangles.size(); ++i)
        if (i % 4 != 3) kept.push_back(m.triangles[i]);
    m.triangles = kept;
    const PatchResult small = patch_holes(m, {.max_edges = 16});
    EXPECT_EQ(small.holes_patched, 0u);
    EXPECT_EQ(small.holes_left, 1u);
    const PatchResult big = patch_holes(m, {.max_edges = 64});
    EXPECT_EQ(big.holes_patched, 1u);
    EXPECT_EQ(validate_mesh(big.mesh).boundary_edges, 0u);
    EXPECT_EQ(validate_mesh(big.mesh).nonmanifold_edges, 0u);
}

TEST(PatchHoles, SplitsAPinchVertexIntoOnePerFan)
{
    // Two tetrahedra sharing one apex: a vertex with two fans.
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, -1}, {-1, 1, -1}, {-1, -1, -1}, {1, 0, 1}, {-1, -1, 1}, {-1, 1, 1}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}, {0, 4, 5}, {0, 5, 6}, {0, 6, 4}, {4, 6, 5}};
    ASSERT_EQ(validate_mesh(m).nonmanifold_vertices, 1u);
    EXPECT_EQ(split_pinched_vertices(m), 1u);
    const MeshReport r = validate_mesh(m);
    EXPECT_EQ(r.nonmanifold_vertices, 0u);
    EXPECT_EQ(r.boundary_edges, 0u);
    EXPECT_EQ(r.components, 2u);
}
