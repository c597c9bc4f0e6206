#pragma once
// PNG output for rendered images, and the small raster helpers the legend needs.

#include <cstdint>
#include <string>
#include <vector>

namespace meshoffset::cli {

//! Encode RGBA8 (top row first) as PNG bytes, with libpng.
std::vector<uint8_t> encode_png(const std::vector<uint8_t>& rgba, uint32_t width, uint32_t height);

//! Draw \p text (digits, '.', '-', 'e', '+', ' ') at (x, y) with 5x7 glyphs scaled by \p scale.
void draw_text(std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, int x, int y, const std::string& text,
               int scale, uint8_t r, uint8_t g, uint8_t b);

} // namespace meshoffset::cli
