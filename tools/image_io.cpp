#include "image_io.h"

#include <png.h>

#include "error.h"

namespace meshoffset::cli {
namespace {

// 5x7 glyphs, one byte per row, bit 4 = leftmost column.
struct Glyph {
    char c;
    uint8_t rows[7];
};
constexpr Glyph kGlyphs[] = {
    {'0', {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}}, {'1', {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}},
    {'2', {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}}, {'3', {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}},
    {'4', {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}}, {'5', {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}},
    {'6', {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}}, {'7', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}}, {'9', {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c}}, {'-', {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00}}, {'e', {0x00, 0x00, 0x0e, 0x11, 0x1f, 0x10, 0x0e}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},
};

} // namespace

std::vector<uint8_t> encode_png(const std::vector<uint8_t>& rgba, uint32_t width, uint32_t height)
{
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = width;
    image.height = height;
    image.format = PNG_FORMAT_RGBA;
    png_alloc_size_t size = 0;
    // The first call measures, the second writes.
    if (!png_image_write_to_memory(&image, nullptr, &size, 0, rgba.data(), 0, nullptr))
        throw InputError(ExitCode::internal, std::string("PNG encoding failed: ") + image.message);
    std::vector<uint8_t> png(size);
    if (!png_image_write_to_memory(&image, png.data(), &size, 0, rgba.data(), 0, nullptr))
        throw InputError(ExitCode::internal, std::string("PNG encoding failed: ") + image.message);
    png.resize(size);
    return png;
}

void draw_text(std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, int x, int y, const std::string& text,
               int scale, uint8_t r, uint8_t g, uint8_t b)
{
    for (char c : text) {
        const Glyph* glyph = nullptr;
        for (const auto& gl : kGlyphs)
            if (gl.c == c) glyph = &gl;
        if (glyph)
            for (int row = 0; row < 7; ++row)
                for (int col = 0; col < 5; ++col) {
                    if (!(glyph->rows[row] & (0x10 >> col))) continue;
                    for (int sy = 0; sy < scale; ++sy)
                        for (int sx = 0; sx < scale; ++sx) {
                            const int px = x + col * scale + sx, py = y + row * scale + sy;
                            if (px < 0 || py < 0 || px >= int(width) || py >= int(height)) continue;
                            uint8_t* p = &rgba[(size_t(py) * width + px) * 4];
                            p[0] = r, p[1] = g, p[2] = b, p[3] = 255;
                        }
                }
        x += 6 * scale;
    }
}

} // namespace meshoffset::cli
