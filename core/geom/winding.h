#pragma once
// Generalized winding number (Jacobson et al. 2013): the solid angle a triangle soup subtends
// at a point, over 4 pi. 1 inside a closed outward mesh, 0 outside, the union's count for
// nested or overlapping shells, and a smooth value across cracks and small holes.

#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "geom/fast_angle.h"

#include "types/mesh.h"

namespace meshoffset {

//! Signed solid angle of triangle abc seen from q, over 4 pi (Van Oosterom and Strackee):
//! positive when q lies on the side opposite to the right-hand normal.
double triangle_winding(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);
//! triangle_winding() through fast_angle(): within 3e-7 of it (1e-5 / 2 pi).
double triangle_winding_fast(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);
//! The same from the corners' offsets from the query point, \p x = a - q and so on, and their
//! lengths: a caller whose triangles share corners takes each offset and length once.
inline double triangle_winding_fast(const glm::dvec3& x, const glm::dvec3& y, const glm::dvec3& z, double lx, double ly, double lz)
{
    const double det = glm::dot(x, glm::cross(y, z));
    const double den = lx * ly * lz + glm::dot(x, y) * lz + glm::dot(y, z) * lx + glm::dot(z, x) * ly;
    return fast_angle(det, den) / (2 * std::numbers::pi);
}

//! The exact sum over every triangle: O(faces) per query.
double winding_number(const Mesh& mesh, const glm::dvec3& q);

} // namespace meshoffset
