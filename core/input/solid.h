#pragma once
// The solid S a mesh bounds (DESIGN.md "solid"): the points where its generalized winding number
// is at least 1/2. The ordinary inside of a clean closed mesh; the union of overlapping or
// nested shells; blind to cracks and small holes. A sheet point valid by distance (at least
// d - slack from M) is on the offset only if it is also outside S.
//
// Cost: a sheet point p = s + d n valid by distance is outside S whenever the solid does not lie
// just in front of its base s (else the segment from s to p would cross the boundary of S closer
// than d to p). So each face is classified once, by the winding number just in front of its
// centroid; a face with the outside on both sides (a thickened sheet's two-sided surface, a
// loose fin) counts with the solid, so what is offset is S together with such surfaces. Only
// faces that another face crosses, and the cylinders and spheres around edges and vertices that
// touch such faces or faces in the solid, need a winding number at each point.

#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "geom/fast_winding.h"
#include "types/clouds.h"
#include "types/mesh.h"
#include "types/topology.h"

namespace meshoffset {

//! Pairs of faces that cross, or lie on each other (geom/intersect faces_stacked) within the
//! probe distance of the mesh's longest edge: where a face may have the solid in front of one
//! part and the outside in front of the rest. Sorted.
std::vector<std::pair<uint32_t, uint32_t>> meeting_pairs(const Mesh& mesh);

enum class OnBoundary : uint8_t {
    yes = 0,     // its sheet points that are valid by distance are outside S
    no = 1,      // S lies in front of it: inside S, or a wall between two parts of S
    unsure = 2,  // crossed by another face, or next to one: ask each point
};

struct SolidOptions {
    //! The mesh is given reversed, as the boundary of the complement of a part (an inward
    //! offset): the solid is where its winding number is > -1/2.
    bool complement = false;
};

class Solid {
public:
    //! \param mesh kept by reference; must outlive this
    Solid(const Mesh& mesh, const MeshTopology& topo, const SolidOptions& options = {});

    bool inside(const glm::dvec3& p) const;
    //! The (fast) winding number at \p p, whether it means inside, and the value between.
    double winding(const glm::dvec3& p) const;
    bool inside_at(double w) const;
    double threshold() const { return complement_ ? -0.5 : 0.5; }
    //! How the sheet of \p ref relates to the boundary of S.
    OnBoundary sheet(SheetRef ref) const;
    //! Counts for the stats: faces off the boundary, faces crossed by others.
    size_t faces_off = 0, faces_crossed = 0;
    //! True when every face is on the boundary and none is crossed: nothing to ask per point.
    bool trivial() const { return faces_off == 0 && faces_crossed == 0; }

private:
    const Mesh& mesh_;
    //! Built at the first reading: a part whose faces are decided without one (closed, oriented
    //! shells that cross nothing) and whose points need none never pays for it.
    mutable std::once_flag made_;
    mutable std::unique_ptr<FastWinding> winding_;
    bool complement_;
    std::vector<OnBoundary> face_, edge_, vertex_;
};

//! \p reversed (a part's mesh turned inside out, as inward offsets read it) without the faces
//! that the complement's solid reads as off its boundary: walls inside the part, where its
//! shells nest or overlap, with the part's material on both sides. Offset inward, such a wall
//! is no part of the surface, yet by distance it would trim the offset it lies within d of (a
//! cube nested in a box, at -10 %: 1210 boundary edges). Unchanged where there are none.
Mesh without_walls_inside(Mesh reversed);

//! Clears the \p valid bits of points inside S (and counts what it cleared). A point flagged in
//! \p closer (TrimResult::closer; may be null) is asked whatever its sheet says.
//! \p clearance > 0: every valid point is at least this far from M. Then points closer than that
//! to one whose winding number is clear (far from 1/2) take its answer: the ball about a point
//! that holds no part of M holds no part of the solid's boundary either. One query per cell of
//! points instead of one per point; 0 asks every point (the evaluator's independent reading).
size_t keep_outside(const Solid& solid, const std::vector<glm::dvec3>& position, const std::vector<SheetRef>& sheet,
                    std::vector<uint8_t>& valid, const std::vector<uint8_t>* closer = nullptr, double clearance = 0);

} // namespace meshoffset
