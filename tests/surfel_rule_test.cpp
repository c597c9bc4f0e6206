// The prefilter's exact sheet test (render/surfel_rule.h, sheet_in_front) against closed-form
// answers on the unit cube and the L-block, d = 0.1, looking along +z.
#include <gtest/gtest.h>

#include <optional>

#include "shapes.h"
#include "surfel_rule.h"

using namespace meshoffset;
using namespace meshoffset::render;

namespace {

constexpr double kD = 0.1;
const glm::dvec3 kUp(0, 0, 1);

//! Every face, edge and vertex of a mesh as a sheet.
struct AllSheets {
    Mesh mesh;
    MeshTopology topo;
    SheetIds ids;
    SheetGeometries geo;
    explicit AllSheets(Mesh m) : mesh(std::move(m)), topo(build_topology(mesh))
    {
        for (uint32_t f = 0; f < mesh.triangles.size(); ++f) ids.sheet.push_back({SheetKind::plane, f});
        for (uint32_t e = 0; e < topo.edges.size(); ++e) ids.sheet.push_back({SheetKind::cylinder, e});
        for (uint32_t v = 0; v < mesh.positions.size(); ++v) ids.sheet.push_back({SheetKind::sphere, v});
        geo = sheet_geometries(ids, &mesh, &topo);
    }
    //! Largest eps (to 1e-9) at which some sheet of \p kind is in front of p, or none.
    std::optional<double> nearest_exit(SheetKind kind, const glm::dvec3& p, std::optional<size_t> only = {}) const
    {
        auto any = [&](double eps) {
            for (size_t s = 0; s < ids.sheet.size(); ++s)
                if (ids.sheet[s].kind == kind && (!only || *only == s) && sheet_in_front(geo, geo.sheet[s], p, kUp, kD, eps))
                    return true;
            return false;
        };
        if (!any(0)) return std::nullopt;
        double lo = 0, hi = 10;
        while (hi - lo > 1e-10) (any(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
        return lo;
    }
    size_t edge_sheet(const glm::dvec3& a, const glm::dvec3& b) const
    {
        for (uint32_t e = 0; e < topo.edges.size(); ++e) {
            const glm::dvec3 p = mesh.positions[topo.edges[e].v[0]], q = mesh.positions[topo.edges[e].v[1]];
            if ((p == a && q == b) || (p == b && q == a)) return mesh.triangles.size() + e;
        }
        ADD_FAILURE() << "no such edge";
        return 0;
    }
};

TEST(SheetInFront, PlaneAboveAPointInsideTheCube)
{
    const AllSheets cube(shapes::cube());
    const auto t = cube.nearest_exit(SheetKind::plane, {0.5, 0.5, 0.9});
    ASSERT_TRUE(t);
    EXPECT_NEAR(*t, 0.2, 1e-9); // the top face moved to z = 1.1
    // The top face's diagonal passes under p: its (flat) cylinder's extent is where it touches
    // the moved face, at the same height.
    const auto flat = cube.nearest_exit(SheetKind::cylinder, {0.5, 0.5, 0.9});
    ASSERT_TRUE(flat);
    EXPECT_NEAR(*flat, 0.2, 1e-9);
    EXPECT_FALSE(cube.nearest_exit(SheetKind::cylinder, {0.3, 0.6, 0.9}));
    EXPECT_FALSE(cube.nearest_exit(SheetKind::sphere, {0.5, 0.5, 0.9}));
}

TEST(SheetInFront, EdgeCylinderOnlyInsideItsWedge)
{
    const AllSheets cube(shapes::cube());
    const glm::dvec3 p(1.05, 0.5, -0.5); // beside the cube, 0.05 out of the x = 1 face
    EXPECT_FALSE(cube.nearest_exit(SheetKind::plane, p)); // top face: foot off the face; side: parallel
    const auto t = cube.nearest_exit(SheetKind::cylinder, p);
    ASSERT_TRUE(t);
    EXPECT_NEAR(*t, 1.5 + std::sqrt(kD * kD - 0.05 * 0.05), 1e-9); // the top edge x = z = 1
    // The bottom edge's cylinder is met at z = +0.087, above the edge: outside its wedge.
    const size_t bottom = cube.edge_sheet({1, 0, 0}, {1, 1, 0});
    EXPECT_FALSE(cube.nearest_exit(SheetKind::cylinder, p, bottom));
}

TEST(SheetInFront, CornerSphereOnlyInsideItsNormalCone)
{
    const AllSheets cube(shapes::cube());
    const auto t = cube.nearest_exit(SheetKind::sphere, {1.05, 1.05, 0.5});
    ASSERT_TRUE(t);
    EXPECT_NEAR(*t, 0.5 + std::sqrt(kD * kD - 2 * 0.05 * 0.05), 1e-9);
    // Over the top face's edge y = 1 the sphere's exit has m.x < 0: the edge's cylinder holds it.
    EXPECT_FALSE(cube.nearest_exit(SheetKind::sphere, {0.95, 1.05, 0.5}));
    const auto c = cube.nearest_exit(SheetKind::cylinder, {0.95, 1.05, 0.5});
    ASSERT_TRUE(c);
    EXPECT_NEAR(*c, 0.5 + std::sqrt(kD * kD - 0.05 * 0.05), 1e-9);
}

TEST(SheetInFront, ConcaveEdgeHasNoOutwardExtent)
{
    // L-block: concave edge along y at x = z = 0.5; below it, inside the solid.
    const AllSheets l(shapes::l_block());
    const glm::dvec3 p(0.55, 0.5, 0.3);
    EXPECT_FALSE(l.nearest_exit(SheetKind::cylinder, p, l.edge_sheet({0.5, 0, 0.5}, {0.5, 1, 0.5})));
    const auto t = l.nearest_exit(SheetKind::plane, p);
    ASSERT_TRUE(t);
    EXPECT_NEAR(*t, 0.5 + kD - 0.3, 1e-9); // the step z = 0.5 (the top face z = 1 ends at x = 0.5)
}

} // namespace
