#pragma once

#include <array>
#include <utility>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace meshoffset {

//! Marks an absent index (no face, no vertex, no edge).
inline constexpr uint32_t kNone = 0xffffffffu;

//! A triangle mesh as flat arrays.
//! Invariants (for meshes that leave load_mesh or the pipeline): every index < positions.size();
//! triangles are counter-clockwise seen from outside the solid (right-hand normal points out).
struct Mesh {
    std::vector<glm::dvec3> positions;
    std::vector<std::array<uint32_t, 3>> triangles;

    size_t num_vertices() const { return positions.size(); }
    size_t num_triangles() const { return triangles.size(); }
};

//! Axis-aligned box; empty when lo > hi.
struct Box {
    glm::dvec3 lo{1e300};
    glm::dvec3 hi{-1e300};

    void extend(const glm::dvec3& p);
    double diagonal() const;
    glm::dvec3 center() const { return 0.5 * (lo + hi); }
};

Box bounding_box(const Mesh& mesh);

//! Remove vertices no triangle uses, renumbering the rest in order.
void weld_unreferenced(Mesh& mesh);

//! The same surface facing the other way (the boundary of the complement).
inline Mesh reversed(Mesh mesh)
{
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    return mesh;
}

} // namespace meshoffset
