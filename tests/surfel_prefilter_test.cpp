// The surfel prefilter must never accept a point that exact trimming rejects.

#include <algorithm>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "index/triangle_tree.h"
#include "io/load_mesh.h"
#include "pipeline.h"
#include "shapes.h"
#include "surfel_prefilter.h"
#include "cloud/trim_exact.h"

using namespace meshoffset;

namespace {

struct Profile {
    size_t false_positives = 0, found = 0, valid = 0;
    double recall() const { return valid ? double(found) / double(valid) : 1.0; }
};

Profile profile(const Mesh& m, double d_rel, int views, const std::string& backend)
{
    const double diag = bounding_box(m).diagonal();
    const SheetCloud sc = make_sheet_cloud(m, {.distance = d_rel * diag, .tolerance = 1e-3 * diag});
    const TriangleTree grid(m);
    const TrimResult truth =
        trim_exact(grid, sc.cloud, {}, {.distance = sc.distance, .slack = sc.trim_slack, .search = sc.spacing, .gather = sc.gather});
    const MeshTopology topo = build_topology(m);
    const auto pf = render::run_surfel_prefilter(
        sc.cloud,
        {.distance = sc.distance, .spacing = sc.dense_spacing, .slack = sc.trim_slack, .mesh = &m, .topology = &topo},
        {.backend = backend, .views = views});
    EXPECT_TRUE(pf.outcome.error.empty()) << pf.outcome.error;
    if (!pf.outcome.error.empty()) return {};
    if (backend == "vulkan") {
        EXPECT_EQ(pf.outcome.backend.rfind("vulkan", 0), 0u) << pf.outcome.backend;
    }
    Profile p;
    p.valid = truth.valid_count;
    for (size_t i = 0; i < sc.cloud.size(); ++i)
        if (pf.outcome.surely_valid[i]) (truth.valid[i] ? p.found : p.false_positives)++;
    return p;
}

// Both backends, every shape, two distances. In CI the Vulkan one runs on lavapipe; a missing
// device fails the test (the error check in profile()).
class PrefilterShape : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(PrefilterShape, NoFalsePositivesAtTwoDistances)
{
    const auto& [shape, backend] = GetParam();
    const Mesh m = shapes::by_name(shape);
    for (double d : {0.02, 0.05}) {
        const Profile p = profile(m, d, 6, backend);
        EXPECT_EQ(p.false_positives, 0u) << "d = " << d;
        RecordProperty("recall_" + std::to_string(int(d * 100)), std::to_string(p.recall()));
    }
}

//! The shapes that probe the prefilter's rule; the knotted tube is there for the output check
//! (thin_features_test) and would add two minutes on lavapipe without a case the others lack.
std::vector<std::string> prefilter_shapes()
{
    std::vector<std::string> names = shapes::names();
    std::erase(names, "torus-knot");
    std::erase(names, "golf-ball");
    return names;
}

INSTANTIATE_TEST_SUITE_P(Shapes, PrefilterShape,
                         ::testing::Combine(::testing::ValuesIn(prefilter_shapes()), ::testing::Values("cpu", "vulkan")),
                         [](const auto& param_info) {
                             std::string n = std::get<0>(param_info.param) + "_" + std::get<1>(param_info.param);
                             for (auto& c : n) if (c == '-') c = '_';
                             return n;
                         });

TEST(Prefilter, BundledPartHasNoFalsePositivesWith14Views)
{
    const LoadResult part = load_mesh(std::string(MESHOFFSET_SOURCE_DIR) + "/samples/part.off");
    for (const char* backend : {"cpu", "vulkan"})
        for (double d : {0.02, 0.05}) EXPECT_EQ(profile(part.mesh, d, 14, backend).false_positives, 0u) << backend << " d = " << d;
}

TEST(Prefilter, RecallFloor)
{
    // Regression floor (6 views, d = 5 %): measured 0.9998-0.99994 on the blocks, 0.89 on the
    // slot (its floor is hidden from every axis), 0.954 on the sample part at 2 %. The
    // tangent-disc rule this replaced had 0.87-0.99 and 0.89: a loss at sheet junctions fails it.
    for (const char* backend : {"cpu", "vulkan"}) {
        for (const char* name : {"cube", "l-block", "staircase"})
            EXPECT_GE(profile(shapes::by_name(name), 0.05, 6, backend).recall(), 0.995) << name << " " << backend;
        EXPECT_GE(profile(shapes::by_name("slot"), 0.05, 6, backend).recall(), 0.85) << backend;
    }
    const LoadResult part = load_mesh(std::string(MESHOFFSET_SOURCE_DIR) + "/samples/part.off");
    EXPECT_GE(profile(part.mesh, 0.02, 6, "cpu").recall(), 0.93);
}

TEST(Prefilter, VulkanFindsWhatTheCpuSplatterFinds)
{
    // Same rule in double on both; they may differ where a multiply-add is contracted
    // differently or a device refuses a scan it could not finish (lavapipe's loop limit, which
    // once cut a scan short on the sample part).
    const LoadResult part = load_mesh(std::string(MESHOFFSET_SOURCE_DIR) + "/samples/part.off");
    for (const Mesh& m : {shapes::by_name("staircase"), part.mesh}) {
        const Profile cpu = profile(m, 0.02, 6, "cpu"), gpu = profile(m, 0.02, 6, "vulkan");
        EXPECT_GT(cpu.found, 0u);
        EXPECT_EQ(gpu.false_positives, 0u);
        EXPECT_GE(gpu.found + cpu.found / 1000, cpu.found);
        EXPECT_LE(gpu.found, cpu.found + cpu.found / 1000);
    }
}

TEST(Prefilter, VulkanBandsGiveTheSameAnswer)
{
    // A 2 MiB buffer limit splits each view of the sample part into bands of cell rows (a view
    // lists ~2e5 points, 16 bytes each); the marks must be those of one band per view.
    const LoadResult part = load_mesh(std::string(MESHOFFSET_SOURCE_DIR) + "/samples/part.off");
    const double diag = bounding_box(part.mesh).diagonal();
    const SheetCloud sc = make_sheet_cloud(part.mesh, {.distance = 0.02 * diag, .tolerance = 1e-3 * diag});
    const MeshTopology topo = build_topology(part.mesh);
    const PrefilterRequest request{.distance = sc.distance, .spacing = sc.dense_spacing, .slack = sc.trim_slack,
                                   .mesh = &part.mesh, .topology = &topo};
    const auto whole = render::run_surfel_prefilter(sc.cloud, request, {.backend = "vulkan"});
    const auto banded = render::run_surfel_prefilter(sc.cloud, request, {.backend = "vulkan", .max_buffer_bytes = 2 << 20});
    ASSERT_TRUE(whole.outcome.error.empty()) << whole.outcome.error;
    ASSERT_TRUE(banded.outcome.error.empty()) << banded.outcome.error;
    EXPECT_GT(std::count(whole.outcome.surely_valid.begin(), whole.outcome.surely_valid.end(), 1), 100000);
    EXPECT_TRUE(whole.outcome.surely_valid == banded.outcome.surely_valid);
}

TEST(Prefilter, LongScansAreFinishedOrRefused)
{
    // Two stacked triangles, d = 0.1, seen from +z. A point p on the lower one's sheet has the
    // upper sheet 0.5 in front of it, but the entry that says so comes after 70000 entries of
    // p's own sheet over the same cell (a column along z; their normals barely face +z, so +z
    // lists them without judging them, and +x, which judges them, sees them spread out).
    // lavapipe ends a shader's loops after 65535 iterations in all and runs on: a scan that did
    // not check it had finished accepted such points (2 false positives on cheese).
    Mesh m;
    m.positions = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {0, 0, 0.5}, {1, 0, 0.5}, {0, 1, 0.5}};
    m.triangles = {{0, 1, 2}, {3, 4, 5}};
    const MeshTopology topo = build_topology(m);
    const double d = 0.1;
    const glm::dvec3 up(0, 0, 1), grazing = glm::normalize(glm::dvec3(1, 0, 0.01));
    OffsetCloud cloud;
    for (int i = 0; i < 70000; ++i) {
        // At or before p's cell in +z's scan order (image a = y, b = -x), spread along z.
        const glm::dvec3 q(0.25 + 1e-6 * (i % 7), 0.25 - 1e-6 * (i % 5), 0.6 - 0.003 * i);
        cloud.base.push_back(q - d * up), cloud.normal.push_back(grazing), cloud.position.push_back(q);
        cloud.sheet.push_back({SheetKind::plane, 1});
    }
    const size_t p = cloud.size();
    cloud.push({0.25, 0.25, 0.5}, up, d, {SheetKind::plane, 1});
    const size_t above = cloud.size();
    cloud.push({0.25, 0.25, 1.0}, up, d, {SheetKind::plane, 0});
    const PrefilterRequest request{.distance = d, .spacing = 0.01, .slack = 1e-4, .mesh = &m, .topology = &topo};
    for (const char* backend : {"cpu", "vulkan"}) {
        const auto pf = render::run_surfel_prefilter(cloud, request, {.backend = backend});
        ASSERT_TRUE(pf.outcome.error.empty()) << pf.outcome.error;
        EXPECT_EQ(pf.outcome.surely_valid[p], 0) << backend;
        if (std::string(backend) == "cpu") {
            EXPECT_EQ(pf.outcome.surely_valid[above], 1);
        }
    }
}

TEST(Prefilter, OffsetIsTheSameWithAndWithoutIt)
{
    const Mesh m = shapes::by_name("l-block");
    const double diag = bounding_box(m).diagonal();
    const OffsetOptions o{.distance = 0.05 * diag, .tolerance = 1e-3 * diag};
    const OffsetResult plain = offset_mesh(m, o);
    for (const char* backend : {"cpu", "vulkan"}) {
        const OffsetResult pre = offset_mesh(m, o, {.prefilter = render::make_surfel_prefilter({.backend = backend})});
        EXPECT_GT(pre.stats.prefilter_valid, 0u) << backend;
        EXPECT_EQ(pre.stats.prefilter.find("none"), std::string::npos) << pre.stats.prefilter;
        ASSERT_EQ(pre.mesh.num_vertices(), plain.mesh.num_vertices()) << backend;
        ASSERT_EQ(pre.mesh.num_triangles(), plain.mesh.num_triangles()) << backend;
        for (size_t i = 0; i < plain.mesh.num_vertices(); ++i) ASSERT_EQ(pre.mesh.positions[i], plain.mesh.positions[i]);
        for (size_t i = 0; i < plain.mesh.num_triangles(); ++i) ASSERT_EQ(pre.mesh.triangles[i], plain.mesh.triangles[i]);
    }
}

} // namespace
