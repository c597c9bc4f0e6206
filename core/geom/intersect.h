#pragma once
// Exact crossing tests (geom/predicates.h) between triangles, shared by the check, the evaluator and hole patching.

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace meshoffset {

//! True if segment pq passes through the interior of triangle abc (touching an edge, or lying
//! in its plane, is not a crossing).
bool segment_crosses_triangle(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b,
                              const glm::dvec3& c);

//! True if two triangles (given by corner positions) cross: an edge of one through the other.
bool triangles_cross(const std::array<glm::dvec3, 3>& t, const std::array<glm::dvec3, 3>& u);

//! Two faces over \p positions (either may be no face of a mesh yet: a candidate patch) cross:
//! never when they share an edge; when they share one vertex, an edge opposite it passes
//! through the other (a fold); else triangles_cross().
bool faces_cross(const std::vector<glm::dvec3>& positions, const std::array<uint32_t, 3>& t, const std::array<uint32_t, 3>& u);

//! Two faces lie one on the other: every corner of each within \p gap of the other's plane, and
//! their shadows on that plane overlap in more than a line or a point (whichever way each faces).
//! Crossing tests miss such pairs (lying in a plane is no crossing), yet just in front of one of
//! them may be the other's side of the solid over part of the face only.
bool faces_stacked(const std::vector<glm::dvec3>& positions, const std::array<uint32_t, 3>& t, const std::array<uint32_t, 3>& u,
                   double gap);

} // namespace meshoffset
