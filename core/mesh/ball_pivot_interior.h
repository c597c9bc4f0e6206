#pragma once
// Interior ball pivoting (paper §4): the Ball-Pivoting Algorithm of Bernardini et al. with the
// ball rolled inside the offset solid (centre against the normals), where every sharp crease
// of the offset is convex. Passes with a growing radius retry the edges that failed.

#include <cstdint>
#include <functional>
#include <vector>

#include "types/clouds.h"
#include "types/mesh.h"

namespace meshoffset {

struct BallPivotOptions {
    double radius = 0;      // rho, world units; spacing r < rho < d
    double max_radius = 0;  // last pass radius, world units (< d); 0 = radius only
    int passes = 3;         // radii grow geometrically from radius to max_radius
    //! Optional: how far a point is off the surface being meshed (world units). A triangle of a
    //! later, larger ball is taken only if its centroid and edge midpoints are within
    //! max_deviation of it; the first radius is small enough by construction (the spacing).
    std::function<double(const glm::dvec3&)> deviation;
    double max_deviation = 0;
    //! Optional, one per point in (0, 1]: the ball is smaller by this factor where the points
    //! are (the lesser of an edge's two, a seed's own), so that it fits into a feature that the
    //! cloud was sampled finer for. Where the neighbouring triangle is too wide for the smaller
    //! ball, the pass's own radius pivots.
    const std::vector<double>* scale = nullptr;
};

struct BallPivotResult {
    Mesh mesh;                // CCW seen from outside (normals agree with the cloud's)
    size_t seeds = 0;         // seed triangles (one or more per connected part)
    size_t failed_edges = 0;  // front edges no pass could close
    size_t unused_points = 0; // cloud points in no triangle
};

//! \pre cloud normals unit and outward   \throw InputError if radius <= 0
BallPivotResult ball_pivot_interior(const OrientedCloud& cloud, const BallPivotOptions& options);

} // namespace meshoffset
