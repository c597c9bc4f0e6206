#pragma once
// `meshoffset render` and `offset --render`: a shaded PNG of a mesh, optionally with the input
// inside it or coloured by its distance error.

#include <string>

#include "types/mesh.h"

namespace meshoffset::cli {

struct RenderArgs {
    std::string view = "iso";
    std::string size = "1024x768";
    const Mesh* overlay = nullptr;   // the input part drawn inside the translucent offset
    const Mesh* reference = nullptr; // for the error map: colour by | dist(p, reference) - distance |
    double distance = 0;
    double error_scale = 0;          // error mapped to the top colour; 0 = the largest error
};

//! \throw InputError(usage) unless \p view is one of iso, x, y, z, -x, -y, -z and \p size is
//! WIDTHxHEIGHT within 1..8192: checked before any work is done.
void check_render_args(const std::string& view, const std::string& size);

//! Render \p mesh to the PNG \p path (written atomically). \throw InputError on failure.
void render_png(const Mesh& mesh, const std::string& path, const RenderArgs& args);

} // namespace meshoffset::cli
