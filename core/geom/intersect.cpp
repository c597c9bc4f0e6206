#include "geom/intersect.h"

#include <glm/geometric.hpp>

namespace meshoffset {
namespace {

// Relative margin for "strictly inside": shared edges and vertices never count.
constexpr double kInsideMargin = 1e-12;

} // namespace

bool segment_crosses_triangle(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b,
                              const glm::dvec3& c)
{
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const double dp = glm::dot(p - a, n), dq = glm::dot(q - a, n);
    if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0) || dp == 0 || dq == 0) return false;
    const glm::dvec3 x = p + (dp / (dp - dq)) * (q - p);
    const double eps = kInsideMargin * glm::dot(n, n);
    return glm::dot(glm::cross(b - a, x - a), n) > eps && glm::dot(glm::cross(c - b, x - b), n) > eps &&
           glm::dot(glm::cross(a - c, x - c), n) > eps;
}

bool triangles_cross(const std::array<glm::dvec3, 3>& t, const std::array<glm::dvec3, 3>& u)
{
    for (int k = 0; k < 3; ++k)
        if (segment_crosses_triangle(t[k], t[(k + 1) % 3], u[0], u[1], u[2]) ||
            segment_crosses_triangle(u[k], u[(k + 1) % 3], t[0], t[1], t[2]))
            return true;
    return false;
}

} // namespace meshoffset
