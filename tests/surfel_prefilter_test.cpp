// The surfel prefilter must never accept a point that exact trimming rejects.

#include <gtest/gtest.h>

#include "index/triangle_grid.h"
#include "load_mesh.h"
#include "pipeline.h"
#include "shapes.h"
#include "surfel_prefilter.h"
#include "trim_exact.h"

using namespace meshoffset;

namespace {

struct Profile {
    size_t false_positives = 0, found = 0, valid = 0;
    double recall() const { return valid ? double(found) / double(valid) : 1.0; }
};

Profile profile(const Mesh& m, double d_rel, int views)
{
    const double diag = bounding_box(m).diagonal();
    const SheetCloud sc = make_sheet_cloud(m, {.distance = d_rel * diag, .tolerance = 1e-3 * diag});
    const TriangleGrid grid(m, sc.distance);
    const TrimResult truth =
        trim_exact(grid, sc.cloud, {}, {.distance = sc.distance, .slack = sc.trim_slack, .search = sc.spacing, .gather = sc.gather});
    const auto pf = render::run_surfel_prefilter(
        sc.cloud, {.distance = sc.distance, .spacing = sc.dense_spacing, .slack = sc.trim_slack}, {.views = views});
    EXPECT_TRUE(pf.outcome.error.empty()) << pf.outcome.error;
    Profile p;
    p.valid = truth.valid_count;
    for (size_t i = 0; i < sc.cloud.size(); ++i)
        if (pf.outcome.surely_valid[i]) (truth.valid[i] ? p.found : p.false_positives)++;
    return p;
}

class PrefilterShape : public ::testing::TestWithParam<std::string> {};

TEST_P(PrefilterShape, NoFalsePositivesAtTwoDistances)
{
    const Mesh m = shapes::by_name(GetParam());
    for (double d : {0.02, 0.05}) {
        const Profile p = profile(m, d, 6);
        EXPECT_EQ(p.false_positives, 0u) << "d = " << d;
        RecordProperty("recall_" + std::to_string(int(d * 100)), std::to_string(p.recall()));
    }
}

INSTANTIATE_TEST_SUITE_P(Shapes, PrefilterShape, ::testing::ValuesIn(shapes::names()), [](const auto& param_info) {
    std::string n = param_info.param;
    for (auto& c : n) if (c == '-') c = '_';
    return n;
});

TEST(Prefilter, BundledPartHasNoFalsePositivesWith14Views)
{
    const LoadResult part = load_mesh(std::string(MESHOFFSET_SOURCE_DIR) + "/samples/part.off");
    for (double d : {0.02, 0.05}) EXPECT_EQ(profile(part.mesh, d, 14).false_positives, 0u);
}

TEST(Prefilter, RecallFloorOnAxisAlignedBlocks)
{
    // Regression floor where the conservative rule has room: flat faces square to the views.
    // (Curved, finely tessellated parts get little recall: see the profile benchmark.)
    for (const char* name : {"cube", "l-block", "staircase", "slot"}) EXPECT_GE(profile(shapes::by_name(name), 0.05, 6).recall(), 0.7) << name;
}

} // namespace
