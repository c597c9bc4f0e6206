#pragma once
// Exact crossing tests (geom/predicates.h) between triangles, shared by the evaluator and hole patching.

#include <array>
#include <cstdint>

#include <glm/vec3.hpp>

namespace meshoffset {

//! True if segment pq passes through the interior of triangle abc (touching an edge, or lying
//! in its plane, is not a crossing).
bool segment_crosses_triangle(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b,
                              const glm::dvec3& c);

//! True if two triangles (given by corner positions) cross: an edge of one through the other.
bool triangles_cross(const std::array<glm::dvec3, 3>& t, const std::array<glm::dvec3, 3>& u);

} // namespace meshoffset
