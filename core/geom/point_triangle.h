#pragma once
// Exact closest point on a triangle (Ericson, Real-Time Collision Detection §5.1.5), with the
// feature it lies on.

#include <glm/vec3.hpp>

namespace meshoffset {

enum class TriangleFeature : uint8_t { face, edge01, edge12, edge20, vertex0, vertex1, vertex2 };

struct ClosestPoint {
    glm::dvec3 point;
    TriangleFeature feature = TriangleFeature::face;
    double distance2 = 0;
};

ClosestPoint closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                       const glm::dvec3& c);

} // namespace meshoffset
