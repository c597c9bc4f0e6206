#pragma once
// Offscreen, shaded images of meshes through the same headless Vulkan context.

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "types/mesh.h"

namespace meshoffset::render {

struct ImageOptions {
    uint32_t width = 1024, height = 768;      // pixels
    std::string view = "iso";                 // iso, x, y, z, -x, -y, -z (looking along -axis for "x")
    glm::vec4 color{0.62f, 0.72f, 0.86f, 1};  // mesh colour, RGBA in [0, 1]
    const std::vector<glm::vec3>* face_colors = nullptr; // per triangle, overrides `color`
    const Mesh* overlay = nullptr;            // drawn opaque inside; the mesh then goes translucent
    glm::vec4 overlay_color{0.85f, 0.55f, 0.3f, 1};
    float translucency = 0.45f;               // alpha of the mesh when there is an overlay
    glm::vec3 background{1, 1, 1};
};

struct ImageOutcome {
    bool ok = false;
    std::string error;
    std::string device;
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;     // row-major, top row first
    double pixels_per_unit = 0;    // orthographic scale: world length -> pixels
};

//! \throw nothing: environment failures come back in ImageOutcome::error
ImageOutcome render_mesh_image(const Mesh& mesh, const ImageOptions& options);

} // namespace meshoffset::render
