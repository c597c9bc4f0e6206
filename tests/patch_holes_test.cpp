#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "check/crossing_pairs.h"
#include "mesh/patch_holes.h"
#include "shapes.h"
#include "input/validate_mesh.h"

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

namespace {

//! A flat sheet (z = 0): two bands of quads along x, y in [-1, 0] and [w, 1 + w], joined by
//! one quad at each end (x in [-1, 0] and [n, n + 1]), so that a strip hole of width w and
//! length n lies inside the sheet; its loop has 2 n + 2 edges.
Mesh sheet_with_strip_hole(int n, double w)
{
    Mesh m;
    const double ys[4] = {-1, 0, w, 1 + w};
    for (double y : ys)
        for (int c = 0; c <= n + 2; ++c) m.positions.push_back({double(c - 1), y, 0});
    auto at = [&](int row, int c) { return uint32_t(row * (n + 3) + c); };
    auto quad = [&](int row, int c) {
        m.triangles.push_back({at(row, c), at(row, c + 1), at(row + 1, c + 1)});
        m.triangles.push_back({at(row, c), at(row + 1, c + 1), at(row + 1, c)});
    };
    for (int c = 0; c <= n + 1; ++c) quad(0, c), quad(2, c);
    quad(1, 0), quad(1, n + 1);
    return m;
}

} // namespace

TEST(PatchHoles, ClosesALongStripThinnerThanTheLimitOnly)
{
    // A 152-edge loop, far over max_edges: closed only as a thin strip, and only when its patch
    // stays within `thin` of the loop (the strip is 1e-3 wide, 75 long).
    const Mesh m = sheet_with_strip_hole(75, 1e-3);
    const size_t open = validate_mesh(m).boundary_edges;
    ASSERT_EQ(open, 4u * 75 + 12); // the sheet's own rim and the loop
    const PatchResult none = patch_holes(m);
    EXPECT_EQ(none.holes_patched, 0u);
    const PatchResult too_thin = patch_holes(m, {.thin = 1e-4});
    EXPECT_EQ(too_thin.holes_patched, 0u);
    const PatchResult strip = patch_holes(m, {.thin = 1e-2});
    EXPECT_EQ(strip.holes_patched, 1u);
    EXPECT_EQ(strip.largest_patched, 152u);
    const MeshReport rep = validate_mesh(strip.mesh);
    EXPECT_EQ(rep.nonmanifold_edges, 0u);
    EXPECT_EQ(rep.inconsistent_edges, 0u);
    EXPECT_EQ(rep.boundary_edges, open - 152);
    // The patch is flat with the sheet and covers exactly the strip: area 75 * 1e-3.
    double area = 0;
    for (size_t i = m.triangles.size(); i < strip.mesh.triangles.size(); ++i) {
        const auto& t = strip.mesh.triangles[i];
        const glm::dvec3 nrm = glm::cross(strip.mesh.positions[t[1]] - strip.mesh.positions[t[0]],
                                          strip.mesh.positions[t[2]] - strip.mesh.positions[t[0]]);
        EXPECT_GT(nrm.z, 0);
        area += 0.5 * glm::length(nrm);
    }
    EXPECT_NEAR(area, 75 * 1e-3, 1e-9);
}

TEST(PatchHoles, LeavesAWideLongLoopOpenWhateverTheThinLimit)
{
    // A 100-edge cap hole of radius 0.5: its patch is far from the loop in the middle.
    Mesh m = shapes::cylinder(100, 0.5, 1.0);
    std::vector<std::array<uint32_t, 3>> kept;
    for (size_t i = 0; i < m.triangles.size(); ++i)
        if (i % 4 != 3) kept.push_back(m.triangles[i]);
    m.triangles = kept;
    ASSERT_EQ(validate_mesh(m).boundary_edges, 100u);
    const PatchResult r = patch_holes(m, {.thin = 0.05});
    EXPECT_EQ(r.holes_patched, 0u);
    EXPECT_EQ(validate_mesh(r.mesh).boundary_edges, 100u);
}

//! An icosphere (radius 0.5, edges ~0.07) without the faces around a vertex and its five
//! neighbours: a hole whose loop has 10 edges.
static Mesh icosphere_with_hole()
{
    Mesh m = shapes::icosphere(3, 0.5);
    const glm::dvec3 pole = m.positions[0];
    std::vector<std::array<uint32_t, 3>> kept;
    for (const auto& t : m.triangles) {
        bool near = false;
        for (uint32_t v : t) near |= glm::length(m.positions[v] - pole) < 0.1;
        if (!near) kept.push_back(t);
    }
    m.triangles = kept;
    return m;
}

TEST(PatchHoles, RefinesAStrayingFillOntoTheSurface)
{
    // A hole of an icosphere (radius 0.5, edges ~0.07): the faces around a vertex and its five
    // neighbours, a loop of 10 edges whose flat fill lies more than 2.5e-3 inside the sphere.
    // With a projection onto the sphere the fill is split until its samples are within 2e-3 of it (the
    // sphere's own faces stray 1.2e-3); the mesh stays closed and manifold.
    const Mesh m = icosphere_with_hole();
    const size_t loop = validate_mesh(m).boundary_edges;
    ASSERT_EQ(loop, 10u);
    auto off = [](const glm::dvec3& p) { return std::abs(glm::length(p) - 0.5); };
    auto onto = [](const glm::dvec3& p) { return 0.5 * glm::normalize(p); };
    const PatchResult flat = patch_holes(m, {.deviation = off});
    const PatchResult fine = patch_holes(m, {.deviation = off, .project = onto, .max_deviation = 2e-3});
    ASSERT_EQ(flat.holes_patched, 1u);
    ASSERT_EQ(fine.holes_patched, 1u);
    EXPECT_EQ(flat.refined, 0u);
    EXPECT_GT(fine.refined, 0u);
    for (const PatchResult* r : {&flat, &fine}) {
        const MeshReport rep = validate_mesh(r->mesh);
        EXPECT_EQ(rep.boundary_edges, 0u);
        EXPECT_EQ(rep.nonmanifold_edges, 0u);
        EXPECT_EQ(rep.inconsistent_edges, 0u);
    }
    auto worst = [&](const Mesh& mesh) {
        double w = 0;
        for (size_t i = m.triangles.size(); i < mesh.triangles.size(); ++i) {
            const auto& t = mesh.triangles[i];
            w = std::max(w, off((mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0));
        }
        return w;
    };
    EXPECT_GT(worst(flat.mesh), 2.5e-3);
    EXPECT_LT(worst(fine.mesh), 2e-3);
}

TEST(PatchHoles, AFanAroundTheProjectedCentreHugsACurvedHole)
{
    // The icosphere hole above, patched without refinement: of the fills, the fan around the
    // loop's centre moved onto the sphere strays least (4.3e-3 at its centroids: the sag of
    // triangles that size). With its centre on the loop's plane a flat fill wins, at 0.012.
    const Mesh m = icosphere_with_hole();
    auto off = [](const glm::dvec3& p) { return std::abs(glm::length(p) - 0.5); };
    auto onto = [](const glm::dvec3& p) { return 0.5 * glm::normalize(p); };
    const PatchResult r = patch_holes(m, {.deviation = off, .project = onto});
    ASSERT_EQ(r.holes_patched, 1u);
    EXPECT_EQ(r.refined, 0u);
    const MeshReport rep = validate_mesh(r.mesh);
    EXPECT_EQ(rep.boundary_edges, 0u);
    EXPECT_EQ(rep.nonmanifold_edges, 0u);
    double worst = 0;
    for (size_t i = m.triangles.size(); i < r.mesh.triangles.size(); ++i) {
        const auto& t = r.mesh.triangles[i];
        worst = std::max(worst, off((r.mesh.positions[t[0]] + r.mesh.positions[t[1]] + r.mesh.positions[t[2]]) / 3.0));
    }
    EXPECT_EQ(r.mesh.triangles.size() - m.triangles.size(), 10u); // the fan: one per loop edge
    EXPECT_LT(worst, 6e-3);
}

namespace {

TEST(PatchHoles, ASplitThatWouldCrossTheSurroundingsIsNotMade)
{
    // A sheet on z = 0 with a one-quad hole, over a second sheet (a single quad, whose own
    // 4-edge loop is closed too) on z = -0.01: two sheets of an offset close together. The
    // hole's fill strays (the deviation asks for 3e-3 more there), and the projection puts each
    // split point through the lower sheet: every split would make its halves cross it, so none
    // is made and nothing crosses.
    Mesh m;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) m.positions.push_back({double(i), double(j), 0.0});
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            if (i == 1 && j == 1) continue;
            const uint32_t a = uint32_t(4 * j + i);
            m.triangles.push_back({a, a + 1, a + 5});
            m.triangles.push_back({a, a + 5, a + 4});
        }
    const auto base = uint32_t(m.positions.size());
    for (const glm::dvec3 p : {glm::dvec3(-1, -1, -0.01), glm::dvec3(4, -1, -0.01), glm::dvec3(4, 4, -0.01), glm::dvec3(-1, 4, -0.01)})
        m.positions.push_back(p);
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
    auto off = [](const glm::dvec3& p) { return p.x > 1 && p.x < 2 && p.y > 1 && p.y < 2 && p.z > -0.005 ? 3e-3 : 0.0; };
    auto through = [](const glm::dvec3& p) { return p - glm::dvec3(0, 0, 0.02); };
    const PatchResult r = patch_holes(m, {.max_edges = 4, .deviation = off, .project = through, .max_deviation = 1e-3});
    ASSERT_EQ(r.holes_patched, 2u);
    EXPECT_EQ(r.refined, 0u);
    EXPECT_TRUE(crossing_pairs(r.mesh).empty());
}

} // namespace

TEST(PatchHoles, AFaceAndItsReverseCancel)
{
    // A cube with one face doubled the other way round (twice, in two rotations) and one face
    // repeated the same way: each reverse takes one face out with it; a plain duplicate stays.
    Mesh m = shapes::cube();
    const size_t n = m.triangles.size();
    const auto f0 = m.triangles[0], f1 = m.triangles[1];
    m.triangles.push_back({f0[2], f0[1], f0[0]});
    m.triangles.push_back({f1[1], f1[0], f1[2]});
    m.triangles.push_back({f1[2], f1[0], f1[1]}); // f1 once more, same way: no reverse left for it
    EXPECT_EQ(cancel_opposite_faces(m), 2u);
    ASSERT_EQ(m.triangles.size(), n - 1);
    // f0 and its reverse are gone; of f1's three copies (two of them one way) one is left.
    size_t f1_left = 0;
    for (const auto& t : m.triangles) {
        EXPECT_NE(t, f0);
        f1_left += t == f1 || t == std::array<uint32_t, 3>{f1[2], f1[0], f1[1]};
    }
    EXPECT_EQ(f1_left, 1u);
}
