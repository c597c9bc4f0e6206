#pragma once
// Trim-boundary (crease) points, paper §3.4, Alg. 3: from each invalid point near the trim
// boundary, segments along the point's own sheet (two tangent lines on a plane; the axis line
// and the circular arc on a cylinder; two great arcs on a sphere) whose far end is valid are
// bisected to the valid/invalid boundary.

#include "index/triangle_tree.h"
#include "cloud/trim_exact.h"
#include "types/clouds.h"
#include "types/mesh.h"
#include "types/topology.h"

namespace meshoffset {

struct TrimPointOptions {
    double distance = 0;  // d, world units
    double slack = 0;     // trim slack, world units (same as trim_exact)
    double search = 0;    // segment length, world units (the final spacing r)
    double precision = 0; // bisection stops below this, world units (well below t)
    double gather = 0;    // as TrimOptions::gather
    // find_trim_points thins what it finds to this fraction of the local spacing (the sheet's,
    // from the arrays where given, else `search`); 0 keeps every point.
    double thin = 0;
    // A plane seed whose crease turns by at most this angle (radians, a bound from the seed) is
    // not searched from: meshed straight across, such a crease costs at most (triangle size) *
    // angle / 4. 0 searches from every seed.
    double shallow = 0;
    const std::vector<double>* face_spacing = nullptr;
    const std::vector<double>* edge_spacing = nullptr;
    const std::vector<double>* vertex_spacing = nullptr;
    uint64_t seed = 1;
};

struct TrimPointResult {
    TrimPoints points;
    size_t searched = 0;   // invalid points whose segments were tried (the near ones)
    std::vector<uint32_t> shallow; // near points not searched from (their crease is shallower than options.shallow), in order
    size_t bisections = 0; // segments found crossing the trim boundary (each bisected)
};

TrimPointResult find_trim_points(const Mesh& mesh, const MeshTopology& topo, const TriangleTree& grid,
                                 const OffsetCloud& cloud, const TrimResult& trim, const TrimPointOptions& options);

//! Corner and fill points: where a third sheet cuts a crease, the crease ends. From every crease
//! point with two meeting sheets, the crease line (tangent to both) is followed by three times
//! `search` both ways; where it turns invalid, bisection finds where the third sheet cuts it,
//! and Newton's method on the three sheets the corner (a curved crease leaves its tangent before
//! it ends); the points half a search along it
//! that still lie on the crease are added too, so no gap along a crease exceeds the spacing (DESIGN.md: the crease is where accuracy
//! is won or lost, and a corner is where three creases end).
//! Also records the meeting sheets of every crease point in creases.meet_*, and of every point
//! it returns in theirs.
TrimPoints find_corner_points(const TriangleTree& grid, TrimPoints& creases, const TrimPointOptions& options);

} // namespace meshoffset
