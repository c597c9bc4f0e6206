#pragma once
// Normals of the cloud to triangulate. Sheet points take their exact sheet normal. A crease
// point takes the normalised mean of the normals of every sheet that meets there, found from the
// closest features of M within d + gather (DESIGN.md: not from neighbour averaging, the paper's
// weak point, §4.2-4.3).

#include <cmath>

#include <glm/geometric.hpp>

#include "geom/meeting.h"
#include "index/triangle_tree.h"
#include "types/clouds.h"

namespace meshoffset {

struct NormalOptions {
    double distance = 0; // d, world units
    double gather = 0;   // features with distance <= d + gather meet at a crease point, world units
    double spacing = 0;  // r, recorded with each point for the decimation, world units
    const std::vector<double>* face_spacing = nullptr;   // per face: plane-sheet points take it
    const std::vector<double>* edge_spacing = nullptr;   // per edge: cylinder points
    const std::vector<double>* vertex_spacing = nullptr; // per vertex: sphere points
};

struct NormalResult {
    OrientedCloud cloud;          // valid sheet points first, then crease points
    size_t sheet_points = 0, crease_points = 0;
    size_t dropped_opposed = 0;   // crease points whose sheets face each other (mean normal ~ 0)
};

//! Unit normals of the sheets meeting at \p x: one per distinct direction (x - c)/|x - c| over
//! the triangles within \p radius; directions within kMinCreaseAngle of a listed one are merged.
//! \p triangles, where given, gets the first triangle of each direction. \p behind, where
//! given, says what TriangleTree::behind_within(x, radius) says, from the same walk.
std::vector<glm::dvec3> meeting_normals(const TriangleTree& grid, const glm::dvec3& x, double radius,
                                        std::vector<uint32_t>* triangles = nullptr, bool* behind = nullptr);
//! Directions closer than kMinCreaseAngle are one sheet: a face split into coplanar triangles,
//! an edge reached through both faces, or a neighbour's near miss (meeting_normals' rule).
inline bool one_sheet(const glm::dvec3& u, const glm::dvec3& v) { return glm::dot(u, v) > std::cos(kMinCreaseAngle); }
//! meeting_normals() from a walk already made: \p within the triangles within the radius and
//! their closest points in the order the walk met them (TriangleTree::clear_and_unopposed's).
std::vector<glm::dvec3> meeting_normals(const glm::dvec3& x, const std::vector<std::pair<uint32_t, ClosestPoint>>& within,
                                        std::vector<uint32_t>* triangles = nullptr);

//! Below this length the mean of the meeting normals has no direction (two sheets face each other).
inline constexpr double kMinMeanNormal = 1e-3;

//! The normal of a point where the sheets of \p dirs meet, scaled by the length of their sum
//! (below kMinMeanNormal per sheet it has no direction): for two, their mean; for three or
//! more, the axis of the narrowest cone around them, whose least angle to any of them is the
//! largest possible. Ball pivoting keeps a triangle at a crease or corner point only if its
//! normal is within 90 degrees of the point's; at a corner where two of the sheets nearly face
//! each other (a knife 5 degrees wide, on the way into a wall a little more than 2d thick)
//! the mean is nearly square to both, and the triangles on them fail by rounding.
glm::dvec3 meeting_normal(const std::vector<glm::dvec3>& dirs);

NormalResult assign_normals(const TriangleTree& grid, const OffsetCloud& cloud, const ValidMask& valid,
                            const TrimPoints& creases, const NormalOptions& options);

} // namespace meshoffset
