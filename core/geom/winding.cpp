#include "geom/winding.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "geom/fast_angle.h"

namespace meshoffset {

namespace {

//! Van Oosterom and Strackee's numerator and denominator: the solid angle is twice their atan2.
template <class Angle>
double solid_angle_over_4pi(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, Angle angle)
{
    const glm::dvec3 x = a - q, y = b - q, z = c - q;
    const double lx = glm::length(x), ly = glm::length(y), lz = glm::length(z);
    const double det = glm::dot(x, glm::cross(y, z));
    const double den = lx * ly * lz + glm::dot(x, y) * lz + glm::dot(y, z) * lx + glm::dot(z, x) * ly;
    return angle(det, den) / (2 * std::numbers::pi);
}

} // namespace

double triangle_winding(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c)
{
    return solid_angle_over_4pi(q, a, b, c, [](double y, double x) { return std::atan2(y, x); });
}

double triangle_winding_fast(const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c)
{
    const glm::dvec3 x = a - q, y = b - q, z = c - q;
    return triangle_winding_fast(x, y, z, glm::length(x), glm::length(y), glm::length(z));
}

double winding_number(const Mesh& m, const glm::dvec3& q)
{
    double w = 0;
    for (const auto& t : m.triangles) w += triangle_winding(q, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
    return w;
}

} // namespace meshoffset
