#pragma once
// Exact trim (paper §3.3, Alg. 2): a sheet point is valid iff its distance to M is at least
// d - trim_slack. Points the prefilter already marked valid are not tested again.

#include "geom/meeting.h"
#include "index/triangle_tree.h"
#include "types/clouds.h"
#include "types/topology.h"

namespace meshoffset {

struct TrimOptions {
    double distance = 0;     // d, world units
    double slack = 0;        // trim_slack, world units (Spacing::trim_slack)
    double search = 0;       // crease search length r, world units: invalid points closer than
                             // d - slack - search to M cannot reach a valid point and are "deep"
    double gather = 0;       // walls within d + gather in opposite directions make a point
                             // interior (a gap of exactly 2d: paper Fig. 6), world units
};

//! The validity rule shared by trimming and the crease searches: dist(x, M) >= d - slack, and
//! x does not lie between two walls facing each other at distance d (then the offset solid is
//! on both sides of x, and x is not on its boundary).
//! \param witness as TriangleTree::clear_and_unopposed's.
//! \param behind if given, set where x is on the offset: TriangleTree::behind_within(x, d + gather)
//! \param within as TriangleTree::clear_and_unopposed's, at radius d + gather
bool on_offset(const TriangleTree& grid, const glm::dvec3& x, const TrimOptions& options, uint32_t* witness = nullptr,
               bool* behind = nullptr, std::vector<std::pair<uint32_t, ClosestPoint>>* within = nullptr);

enum class TrimState : uint8_t { deep = 0, near = 1, valid = 2 };

struct TrimResult {
    ValidMask valid;                 // 1 = valid
    std::vector<TrimState> state;    // per point
    //! Valid points behind a triangle within d (TriangleTree::behind_within, up to rounding).
    //! Only these can lie inside the solid although valid by distance: M between a point and
    //! its base, within the slack in front of the base (a slit narrower than that cut into the
    //! solid, an overhang), which no classification of the sheet's face sees, or a sphere point
    //! past its vertex's normal cone at the end of a slot.
    std::vector<uint8_t> closer;
    //! Near points: the first triangle closer than d - slack that the trim met, kNoTriangle
    //! where walls facing each other came first; kNoTriangle for the others.
    std::vector<uint32_t> by;
    size_t valid_count = 0, near_count = 0, skipped = 0; // skipped: known valid beforehand
};

//! TrimResult::closer for points that the trim did not see (crease points, which lie within
//! the slack of distance d, so M may lie between them and their base too): one query each.
std::vector<uint8_t> behind_a_closer_wall(const TriangleTree& grid, const std::vector<glm::dvec3>& points, double distance);

//! The points of the offset nearest to \p points: each moved along the direction from its
//! closest point on M to distance d. From a point at least d from M that is valid (no feature
//! is nearer than the one it moved toward); from one closer it may not be, and is left out.
struct OffsetPoints {
    std::vector<glm::dvec3> position, normal; // normal: away from the closest point
    std::vector<uint8_t> behind;              // TriangleTree::behind_within(position, d + gather)
};
OffsetPoints onto_offset(const TriangleTree& grid, const std::vector<glm::dvec3>& points, const TrimOptions& options);

//! \param surely_valid empty, or one byte per point: 1 = already known valid (prefilter)
//! \param begin, end only the points begin .. end - 1 (clamped to the cloud), whose results
//! come first in the TrimResult; the groups of TriangleTree::kGroup points that go down the
//! tree together start at begin
TrimResult trim_exact(const TriangleTree& grid, const OffsetCloud& cloud, const ValidMask& surely_valid,
                      const TrimOptions& options, size_t begin = 0, size_t end = SIZE_MAX);

//! 1 for each point of a full sphere or cylinder (at a vertex whose faces make no single fan,
//! generous_vertices(), or an edge without exactly two faces) that is nearer than d - slack to a
//! face holding that vertex or edge: invalid, as trim_exact() finds it (the same distance to the
//! same triangle), so that it need not be trimmed at all. Where such a point's sheet turns
//! valid, it meets the sheets of that face's own features tangentially (a vertex's sphere
//! touches its faces' planes and its edges' cylinders), and no crease lies between two features
//! of one face: a point at d from both is nearer than d to the segment between them, which lies
//! in the face. cat_01.stl at 2 %: 2.36 M of its 10.6 M sheet points, 0.45 M of them near
//! (crease seeds 2.83 M -> 2.38 M), the valid ones the same. The round caps and arcs of other
//! vertices and edges are left alone: their points past the polyhedral normal cone (part at
//! 2 %: every near point of its spheres) did find crease points that mattered (spot.obj at 2 %,
//! seeds 1-3: eval's crease error 0.32-0.41 t with them, 0.37-0.61 t without).
//! \param full_vertex generous_vertices(mesh, topo)
std::vector<uint8_t> invalid_by_own_faces(const Mesh& mesh, const MeshTopology& topo, const std::vector<uint8_t>& full_vertex,
                                          const OffsetCloud& cloud, const TrimOptions& options);

} // namespace meshoffset
