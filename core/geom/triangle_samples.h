#pragma once
// Points spread over a triangle, for tests that a point sample decides (hole patching's fill,
// the output check between its test points).

#include <type_traits>

#include <glm/vec3.hpp>

namespace meshoffset {

//! The points of a barycentric grid of \p steps a side over triangle abc (corners included),
//! (steps + 1)(steps + 2)/2 of them.
constexpr int grid_points(int steps) { return (steps + 1) * (steps + 2) / 2; }

//! Calls f(p) for each point of grid_points(steps), rows from a towards b, until f returns
//! false; returns whether it never did. f may also take the point's steps (i towards b, j
//! towards c): f(p, i, j).
template <class F> bool for_grid_points(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, int steps, F&& f)
{
    for (int i = 0; i <= steps; ++i)
        for (int j = 0; i + j <= steps; ++j) {
            const glm::dvec3 p = a + (double(i) / steps) * (b - a) + (double(j) / steps) * (c - a);
            if constexpr (std::is_invocable_v<F&, const glm::dvec3&, int, int>) {
                if (!f(p, i, j)) return false;
            } else if (!f(p)) {
                return false;
            }
        }
    return true;
}

} // namespace meshoffset
