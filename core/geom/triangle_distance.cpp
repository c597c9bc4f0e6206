#include "geom/triangle_distance.h"

#include <algorithm>

#include <glm/geometric.hpp>

#include "geom/intersect.h"
#include "geom/point_triangle.h"

namespace meshoffset {

double segment_distance2(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& r, const glm::dvec3& s)
{
    const glm::dvec3 d1 = q - p, d2 = s - r, w = p - r;
    const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, w);
    double u = 0, v = 0;
    if (a <= 0 && e <= 0) return glm::dot(w, w);
    if (a <= 0) {
        v = std::clamp(f / e, 0.0, 1.0);
    } else {
        const double c = glm::dot(d1, w);
        if (e <= 0) {
            u = std::clamp(-c / a, 0.0, 1.0);
        } else {
            const double b = glm::dot(d1, d2), den = a * e - b * b;
            // Parallel segments (den 0): any u will do, the clamped v below finds the pair.
            u = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
            v = (b * u + f) / e;
            if (v < 0) v = 0, u = std::clamp(-c / a, 0.0, 1.0);
            else if (v > 1) v = 1, u = std::clamp((b - c) / a, 0.0, 1.0);
        }
    }
    const glm::dvec3 g = (p + u * d1) - (r + v * d2);
    return glm::dot(g, g);
}

double triangle_distance2(const std::array<glm::dvec3, 3>& t, const std::array<glm::dvec3, 3>& u)
{
    if (triangles_cross(t, u)) return 0;
    double best = 1e300;
    for (int i = 0; i < 3; ++i) {
        best = std::min(best, closest_point_on_triangle(t[i], u[0], u[1], u[2]).distance2);
        best = std::min(best, closest_point_on_triangle(u[i], t[0], t[1], t[2]).distance2);
        for (int j = 0; j < 3; ++j)
            best = std::min(best, segment_distance2(t[i], t[(i + 1) % 3], u[j], u[(j + 1) % 3]));
    }
    return best;
}

} // namespace meshoffset
