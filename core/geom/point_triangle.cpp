#include "geom/point_triangle.h"

#include <glm/geometric.hpp>

namespace meshoffset {

ClosestPoint closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                       const glm::dvec3& c)
{
    using glm::dot;
    auto done = [&](const glm::dvec3& q, TriangleFeature f) {
        const glm::dvec3 v = p - q;
        return ClosestPoint{q, f, dot(v, v)};
    };
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return done(a, TriangleFeature::vertex0);
    const glm::dvec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return done(b, TriangleFeature::vertex1);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return done(a + (d1 / (d1 - d3)) * ab, TriangleFeature::edge01);
    const glm::dvec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return done(c, TriangleFeature::vertex2);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return done(a + (d2 / (d2 - d6)) * ac, TriangleFeature::edge20);
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return done(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), TriangleFeature::edge12);
    const double denom = 1.0 / (va + vb + vc);
    return done(a + ab * (vb * denom) + ac * (vc * denom), TriangleFeature::face);
}

} // namespace meshoffset
