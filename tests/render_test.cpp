// Offscreen renders on the Vulkan device (lavapipe in CI; a missing device fails, never skips).

#include <cstring>

#include <gtest/gtest.h>
#include <png.h>

#include "mesh_image.h"
#include "pipeline.h"
#include "shapes.h"
#include "support/test_util.h"
#include "io/write_mesh.h"

using namespace meshoffset;

namespace {

bool is_background(const uint8_t* p) { return p[0] > 250 && p[1] > 250 && p[2] > 250; }

//! Decode a PNG file's bytes to RGBA8 with libpng.
std::vector<uint8_t> decode_png(const std::string& bytes, uint32_t& w, uint32_t& h)
{
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    EXPECT_TRUE(png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) << image.message;
    image.format = PNG_FORMAT_RGBA;
    std::vector<uint8_t> rgba(PNG_IMAGE_SIZE(image));
    EXPECT_TRUE(png_image_finish_read(&image, nullptr, rgba.data(), 0, nullptr)) << image.message;
    w = image.width, h = image.height;
    return rgba;
}

TEST(MeshImage, CubeOffsetSilhouetteHasItsSize)
{
    const OffsetResult off = offset_mesh(shapes::cube(), {.distance = 0.1, .tolerance = 2e-3});
    render::ImageOptions o;
    o.width = 400, o.height = 400, o.view = "z";
    const render::ImageOutcome img = render::render_mesh_image(off.mesh, o);
    ASSERT_TRUE(img.ok) << img.error;
    // Seen along z the offset covers [-0.1, 1.1]^2: its middle row is 1.2 units wide.
    const uint32_t y = 200;
    int first = -1, last = -1;
    for (uint32_t x = 0; x < 400; ++x)
        if (!is_background(&img.rgba[(y * 400 + x) * 4])) {
            if (first < 0) first = int(x);
            last = int(x);
        }
    ASSERT_GE(first, 0);
    EXPECT_NEAR(last - first + 1, 1.2 * img.pixels_per_unit, 2.0);
}

TEST(MeshImage, ErrorMapOfAnExactOffsetIsTheLowColour)
{
    // A patch of the cube's top face moved up by d is exactly on the offset everywhere.
    test::TempDir dir;
    write_mesh(shapes::cube(), dir.path("cube.off"));
    Mesh patch;
    patch.positions = {{0.2, 0.2, 1.1}, {0.8, 0.2, 1.1}, {0.8, 0.8, 1.1}, {0.2, 0.8, 1.1}};
    patch.triangles = {{0, 1, 2}, {0, 2, 3}};
    write_mesh(patch, dir.path("patch.off"));
    const auto r = test::run_cli("render " + dir.path("patch.off") + " " + dir.path("map.png") + " --view z --size 300x300 " +
                                 "--error-map --reference " + dir.path("cube.off") + " -d 0.1 --scale 1e-3");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    uint32_t w = 0, h = 0;
    const auto rgba = decode_png(test::read_file(dir.path("map.png")), w, h);
    ASSERT_EQ(w, 300u);
    size_t coloured = 0, not_low = 0;
    for (uint32_t y = 0; y < h * 3 / 4; ++y) // the legend sits in the bottom quarter
        for (uint32_t x = 0; x < w; ++x) {
            const uint8_t* p = &rgba[(y * w + x) * 4];
            if (is_background(p)) continue;
            ++coloured;
            not_low += !(p[2] > p[0] + 40 && p[2] > p[1] + 40); // blue dominates
        }
    EXPECT_GT(coloured, 1000u);
    EXPECT_EQ(not_low, 0u);
}

} // namespace
