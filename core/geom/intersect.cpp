#include "geom/intersect.h"

#include "geom/predicates.h"

namespace meshoffset {

bool segment_crosses_triangle(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b,
                              const glm::dvec3& c)
{
    // p and q strictly on opposite sides of the plane, and the line pq passing each edge of the
    // triangle on the same side: exact signs, so touching (a zero) is never a crossing.
    const int sp = orient3d(a, b, c, p), sq = orient3d(a, b, c, q);
    if (sp == 0 || sq == 0 || sp == sq) return false;
    const int s0 = orient3d(p, q, a, b);
    if (s0 == 0) return false;
    return orient3d(p, q, b, c) == s0 && orient3d(p, q, c, a) == s0;
}

bool triangles_cross(const std::array<glm::dvec3, 3>& t, const std::array<glm::dvec3, 3>& u)
{
    // A triangle strictly on one side of the other's plane meets nothing of it.
    auto one_side = [](const std::array<glm::dvec3, 3>& plane, const std::array<glm::dvec3, 3>& x) {
        const int s0 = orient3d(plane[0], plane[1], plane[2], x[0]);
        return s0 != 0 && orient3d(plane[0], plane[1], plane[2], x[1]) == s0 &&
               orient3d(plane[0], plane[1], plane[2], x[2]) == s0;
    };
    if (one_side(u, t) || one_side(t, u)) return false;
    for (int k = 0; k < 3; ++k)
        if (segment_crosses_triangle(t[k], t[(k + 1) % 3], u[0], u[1], u[2]) ||
            segment_crosses_triangle(u[k], u[(k + 1) % 3], t[0], t[1], t[2]))
            return true;
    return false;
}

bool faces_cross(const std::vector<glm::dvec3>& positions, const std::array<uint32_t, 3>& t, const std::array<uint32_t, 3>& u)
{
    int shared = 0, ti = -1, ui = -1;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            if (t[a] == u[b]) ++shared, ti = a, ui = b;
    const std::array<glm::dvec3, 3> T = {positions[t[0]], positions[t[1]], positions[t[2]]};
    const std::array<glm::dvec3, 3> U = {positions[u[0]], positions[u[1]], positions[u[2]]};
    if (shared == 0) return triangles_cross(T, U);
    if (shared > 1) return false;
    // Edges at the shared vertex meet the other triangle's plane only there; the crossing, if
    // any, leaves through an opposite edge.
    return segment_crosses_triangle(T[(ti + 1) % 3], T[(ti + 2) % 3], U[0], U[1], U[2]) ||
           segment_crosses_triangle(U[(ui + 1) % 3], U[(ui + 2) % 3], T[0], T[1], T[2]);
}

} // namespace meshoffset
