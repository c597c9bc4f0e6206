// Interior ball pivoting on small clouds with a known triangulation.

#include <cmath>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include "mesh/ball_pivot_interior.h"
#include "random.h"
#include "input/validate_mesh.h"

using namespace meshoffset;

namespace {

//! A jittered grid on the plane z = height, n x n points of spacing h, all with one normal.
void add_wall(OrientedCloud& c, int n, double h, double height, double normal_z, uint64_t seed)
{
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const uint64_t k = uint64_t(i * n + j);
            const double jx = 0.3 * h * (hash01(seed, 2 * k) - 0.5);
            const double jy = 0.3 * h * (hash01(seed, 2 * k + 1) - 0.5);
            c.push({i * h + jx, j * h + jy, height}, {0, 0, normal_z}, 0, h);
        }
}

} // namespace

TEST(BallPivot, BothWallsOfASlitNarrowerThanTheBallCapAreTriangulated)
{
    // Two walls of a slit 1e-4 wide, facing each other (the empty slit between them, the solid
    // beyond each). The ball resting on three points of one wall stands out of it by about
    // rc^2 / (2 rho) = 4e-3, far across the slit, so the other wall's points lie inside it;
    // they face back at it across the outside and must not block it.
    const int n = 20;
    const double h = 0.05, gap = 1e-4;
    OrientedCloud c;
    add_wall(c, n, h, 0, 1, 1);     // solid below
    add_wall(c, n, h, gap, -1, 2);  // solid above
    const BallPivotResult r = ball_pivot_interior(c, {.radius = 1.6 * h, .max_radius = 2.4 * h, .passes = 2});
    size_t per_wall[2] = {0, 0}, spanning = 0;
    for (const auto& t : r.mesh.triangles) {
        const bool a = t[0] < size_t(n * n), b = t[1] < size_t(n * n), cc = t[2] < size_t(n * n);
        if (a == b && b == cc) ++per_wall[a ? 0 : 1];
        else ++spanning;
    }
    const size_t full = 2 * (n - 1) * (n - 1); // triangles of one wall's grid
    EXPECT_EQ(spanning, 0u);
    EXPECT_GE(per_wall[0], full * 95 / 100);
    EXPECT_GE(per_wall[1], full * 95 / 100);
    // Each wall is oriented along its own normal.
    for (const auto& t : r.mesh.triangles) {
        const glm::dvec3 nrm = glm::cross(r.mesh.positions[t[1]] - r.mesh.positions[t[0]],
                                          r.mesh.positions[t[2]] - r.mesh.positions[t[0]]);
        EXPECT_GT(nrm.z * c.normal[t[0]].z, 0);
    }
}
