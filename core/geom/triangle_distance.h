#pragma once
// Distances between segments and between triangles (Ericson, Real-Time Collision Detection
// §5.1.9 and §5.2.7), for the certificate that a face's sheet is clear of the rest of the mesh.

#include <array>

#include <glm/vec3.hpp>

namespace meshoffset {

//! Squared distance between segments pq and rs (degenerate ones, points, allowed).
double segment_distance2(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& r, const glm::dvec3& s);

//! Squared distance between two closed triangles: 0 where they meet, else the least of the
//! corner-to-triangle and edge-to-edge distances (one of those pairs is always nearest).
double triangle_distance2(const std::array<glm::dvec3, 3>& t, const std::array<glm::dvec3, 3>& u);

} // namespace meshoffset
