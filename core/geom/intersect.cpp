#include "geom/intersect.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "geom/predicates.h"

namespace meshoffset {
namespace {

//! The line through \p p and \p q passes each edge of triangle abc on the same side, strictly:
//! it meets the triangle's interior.
bool line_through(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c)
{
    const int s0 = orient3d(p, q, a, b);
    return s0 != 0 && orient3d(p, q, b, c) == s0 && orient3d(p, q, c, a) == s0;
}

} // namespace

bool segment_crosses_triangle(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& a, const glm::dvec3& b,
                              const glm::dvec3& c)
{
    // p and q strictly on opposite sides of the plane, and the line pq passing each edge of the
    // triangle on the same side: exact signs, so touching (a zero) is never a crossing.
    // Most segments tested (an edge of a neighbour in the fan of a shared corner) lie well to one
    // side: one normal for both ends settles that first. The computed n . (x - a) is within
    // 13 u |b - a| |c - a| |x - a| of the exact determinant (u = 2^-53: rounding of the
    // differences, the cross product and the dot product); beyond 32 u its sign is exact.
    {
        const glm::dvec3 e1 = b - a, e2 = c - a, n = glm::cross(e1, e2), wp = p - a, wq = q - a;
        const double hp = glm::dot(n, wp), hq = glm::dot(n, wq);
        constexpr double k = 32 * 1.1102230246251565e-16;
        const double scale2 = k * k * glm::dot(e1, e1) * glm::dot(e2, e2);
        if (hp * hq > 0 && hp * hp > scale2 * glm::dot(wp, wp) && hq * hq > scale2 * glm::dot(wq, wq)) return false;
    }
    // One side at a time: for a segment in the plane (neighbours in a flat fan) each sign takes
    // the exact arithmetic, and the first zero settles it (a third of reading blade.off was
    // exact orientations).
    const int sp = orient3d(a, b, c, p);
    if (sp == 0) return false;
    const int sq = orient3d(a, b, c, q);
    if (sq == 0 || sp == sq) return false;
    return line_through(p, q, a, b, c);
}

bool triangles_cross(const std::array<glm::dvec3, 3>& t, const std::array<glm::dvec3, 3>& u)
{
    // Each corner's side of the other's plane once: a triangle strictly on one side meets
    // nothing of it, and an edge crosses the other triangle only where its ends lie strictly on
    // opposite sides and the line through it passes each edge of the other on the same side (as
    // segment_crosses_triangle() has it, without taking each sign twice: neighbours in a flat
    // region, in each other's plane, took eight exact zeros a pair, a third of reading blade.off).
    int s[3], r[3];
    for (int k = 0; k < 3; ++k) s[k] = orient3d(u[0], u[1], u[2], t[k]);
    if (s[0] != 0 && s[1] == s[0] && s[2] == s[0]) return false;
    for (int k = 0; k < 3; ++k) r[k] = orient3d(t[0], t[1], t[2], u[k]);
    if (r[0] != 0 && r[1] == r[0] && r[2] == r[0]) return false;
    auto opposite = [](int a, int b) { return a != 0 && b != 0 && a != b; };
    for (int k = 0; k < 3; ++k) {
        const int j = (k + 1) % 3;
        if (opposite(s[k], s[j]) && line_through(t[k], t[j], u[0], u[1], u[2])) return true;
        if (opposite(r[k], r[j]) && line_through(u[k], u[j], t[0], t[1], t[2])) return true;
    }
    return false;
}

bool faces_cross(const std::vector<glm::dvec3>& positions, const std::array<uint32_t, 3>& t, const std::array<uint32_t, 3>& u)
{
    int shared = 0, ti = -1, ui = -1;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            if (t[a] == u[b]) ++shared, ti = a, ui = b;
    if (shared > 1) return false;
    const std::array<glm::dvec3, 3> T = {positions[t[0]], positions[t[1]], positions[t[2]]};
    const std::array<glm::dvec3, 3> U = {positions[u[0]], positions[u[1]], positions[u[2]]};
    if (shared == 0) return triangles_cross(T, U);
    // Edges at the shared vertex meet the other triangle's plane only there; the crossing, if
    // any, leaves through an opposite edge.
    return segment_crosses_triangle(T[(ti + 1) % 3], T[(ti + 2) % 3], U[0], U[1], U[2]) ||
           segment_crosses_triangle(U[(ui + 1) % 3], U[(ui + 2) % 3], T[0], T[1], T[2]);
}

bool faces_stacked(const std::vector<glm::dvec3>& positions, const std::array<uint32_t, 3>& t, const std::array<uint32_t, 3>& u,
                   double gap)
{
    const std::array<glm::dvec3, 3> T = {positions[t[0]], positions[t[1]], positions[t[2]]};
    const std::array<glm::dvec3, 3> U = {positions[u[0]], positions[u[1]], positions[u[2]]};
    auto within_plane = [gap](const std::array<glm::dvec3, 3>& plane, const std::array<glm::dvec3, 3>& x, glm::dvec3* unit) {
        const glm::dvec3 n = glm::cross(plane[1] - plane[0], plane[2] - plane[0]);
        const double len = glm::length(n);
        if (!(len > 0)) return false;
        *unit = n / len;
        for (const auto& p : x)
            if (std::abs(glm::dot(p - plane[0], *unit)) > gap) return false;
        return true;
    };
    glm::dvec3 n, m;
    if (!within_plane(T, U, &n) || !within_plane(U, T, &m)) return false;
    // Separating axes of two triangles in T's plane: the in-plane normals of their edges. An
    // overlap of the shadows along every axis, by more than rounding of the coordinates, is an
    // overlap in area; triangles that only touch (a shared edge, a shared corner) have a zero.
    double scale = 0;
    for (int k = 0; k < 3; ++k) scale = std::max({scale, glm::length(T[(k + 1) % 3] - T[k]), glm::length(U[(k + 1) % 3] - U[k])});
    const double eps = 1e-9 * scale;
    for (const auto* tri : {&T, &U})
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 e = (*tri)[(k + 1) % 3] - (*tri)[k];
            glm::dvec3 axis = glm::cross(n, e);
            const double len = glm::length(axis);
            if (!(len > 0)) continue;
            axis /= len;
            double t0 = 1e300, t1 = -1e300, u0 = 1e300, u1 = -1e300;
            for (int j = 0; j < 3; ++j) {
                const double a = glm::dot(T[j], axis), b = glm::dot(U[j], axis);
                t0 = std::min(t0, a), t1 = std::max(t1, a), u0 = std::min(u0, b), u1 = std::max(u1, b);
            }
            if (std::min(t1, u1) - std::max(t0, u0) <= eps) return false;
        }
    return true;
}

} // namespace meshoffset
