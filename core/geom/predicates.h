#pragma once
// Exact geometric predicates on double coordinates: a floating-point filter with Shewchuk's
// error bound, and exact expansion arithmetic where the filter cannot decide. Used where a
// wrong sign is a wrong answer (crossing triangles in the output check).

#include <glm/vec3.hpp>

namespace meshoffset {

//! Sign of det[a-d; b-d; c-d]: +1 when d lies below the plane of a, b, c (a, b, c
//! counter-clockwise seen from above, the right-hand normal pointing up), -1 above, 0 on it.
//! Exact for any finite doubles.
int orient3d(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d);

} // namespace meshoffset
