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

TEST(BallPivot, ASmallerBallWhereThePointsAreFinerEntersAFinThatTheBallSpans)
{
    // The plane z = 0 with a fin 0.1 wide and 0.1 high standing on it along y (the solid below
    // the plane and inside the fin), every point 0.025 from its neighbours. A ball of radius
    // 0.08 does not fit into the fin and rolls across its foot; half of it fits.
    const double h = 0.025, w = 0.1, top = 0.1, x0 = 0.5 - 0.5 * w, x1 = 0.5 + 0.5 * w;
    const int ny = 16;
    OrientedCloud c;
    uint64_t k = 0;
    auto jitter = [&] { return 0.3 * h * (hash01(7, k++) - 0.5); };
    const glm::dvec3 up(0, 0, 1);
    for (int j = 0; j < ny; ++j) {
        const double y = j * h;
        for (int i = 0; i * h <= 0.5 + 1e-9; ++i) {
            const double x = 0.25 + i * h;
            if (x > x0 - 0.5 * h && x < x1 + 0.5 * h) continue; // the fin's foot and its two walls
            c.push({x + jitter(), y + jitter(), 0}, up, 0, h);
        }
        for (const double wx : {x0, x1}) {
            const glm::dvec3 side(wx < 0.5 ? -1 : 1, 0, 0);
            const int rows = int(std::lround(top / h));
            for (int r = 0; r <= rows; ++r) {
                const bool edge = r == 0 || r == rows;
                c.push({wx, y + jitter(), r * h + (edge ? 0 : jitter())}, edge ? glm::normalize(side + up) : side,
                       edge ? 1 : 0, h);
            }
        }
        for (double x = x0 + h; x < x1 - 0.5 * h; x += h) c.push({x + jitter(), y + jitter(), top}, up, 0, h);
    }
    auto across_foot = [&](const BallPivotResult& r) {
        size_t n = 0;
        for (const auto& t : r.mesh.triangles) {
            const glm::dvec3 m = (r.mesh.positions[t[0]] + r.mesh.positions[t[1]] + r.mesh.positions[t[2]]) / 3.0;
            n += m.x > x0 + 0.5 * h && m.x < x1 - 0.5 * h && m.z < 0.5 * top && m.y > 2 * h && m.y < (ny - 3) * h;
        }
        return n;
    };
    auto on_walls = [&](const BallPivotResult& r) {
        size_t n = 0;
        for (const auto& t : r.mesh.triangles) {
            bool all = true;
            for (uint32_t v : t) all &= r.mesh.positions[v].x == x0 || r.mesh.positions[v].x == x1;
            n += all;
        }
        return n;
    };
    const BallPivotResult big = ball_pivot_interior(c, {.radius = 0.08, .passes = 1});
    EXPECT_GT(across_foot(big), 10u);
    const std::vector<double> half(c.size(), 0.5);
    const BallPivotResult small = ball_pivot_interior(c, {.radius = 0.08, .passes = 1, .scale = &half});
    EXPECT_EQ(across_foot(small), 0u);
    EXPECT_GT(on_walls(small), size_t(2 * ny * top / h)); // both walls meshed, about 2 (top / h) (ny - 1) each
}
