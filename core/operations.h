#pragma once
// What the CLI and the public API (include/meshoffset/meshoffset.h) share around the pipeline:
// the input read as the solid it bounds (or as a sheet to thicken), lengths resolved against
// it, the result judged, a hollow part put together. One place, so that both say the same.

#include <string>
#include <vector>

#include "pipeline.h"
#include "types/mesh.h"
#include "input/validate_mesh.h"

namespace meshoffset {

//! Above this multiple of the bbox diagonal a distance is almost surely a unit mistake.
inline constexpr double kMaxRelativeDistance = 10.0;

//! The default accuracy promise, as a fraction of the bbox diagonal.
inline constexpr double kDefaultToleranceOfDiagonal = 1e-3;

//! \p value as world units (\p relative: a fraction of \p diagonal), checked: finite, > 0 (or
//! != 0 with \p allow_negative), and at most kMaxRelativeDistance diagonals unless \p force.
//! \param name  how the user gave it ("--distance"), for the message.
//! \throw InputError(bad_distance)
double resolve_length(double value, bool relative, double diagonal, bool force, const std::string& name,
                      bool allow_negative = false);

//! The input as the solid it bounds: a clean closed mesh as it is; anything else repaired and
//! read generously, one line in \p warnings per kind of repair, unless it bounds no solid.
//! \param strict refuse all but clean closed 2-manifolds.
//! \throw InputError(input_topology) for a mesh without inside (an open sheet: thicken it)
void read_as_solid(Mesh& mesh, MeshReport& report, bool strict, std::vector<std::string>& warnings);

//! How read_as_solid will read a mesh, without reading it (info).
struct Reading {
    std::string verdict;              // "a clean closed 2-manifold", "the winding number's solid, ...", "no solid ..."
    std::vector<std::string> repairs; // what it would repair
    double ambiguous_area = 0;        // fraction of the area where the winding number is near 1/2
    size_t crossing_pairs = 0;        // pairs of faces that cross (self-intersections)
    size_t stacked_pairs = 0;         // pairs of faces lying one on the other (shells face to face)
    size_t shells_inside = 0;         // components inside the rest's solid (nested shells, facing
                                      // out: inside the union; facing in: cavities)
};
Reading how_read(const Mesh& mesh, const MeshReport& report);

//! An open sheet for thicken, replaced by its two-sided closed surface (two_sided.h).
//! \throw InputError(input_topology) unless it is a consistently oriented 2-manifold with a boundary
void read_as_sheet(Mesh& mesh, MeshReport& report);

//! The input as eval reads it: a sheet without an inside (open, and --strict or its winding
//! number ambiguous) as the two-sided surface that thicken offset; anything else as read_as_solid
//! does, without its warnings.
void read_as_evaluated(Mesh& mesh, MeshReport& report, bool strict);

//! \throw InputError(bad_distance) when an inward offset by \p distance (< 0) leaves nothing of
//! a part with bounding box \p box.
void require_something_left(const Box& box, double distance);

//! Why \p r is not the offset it should be, in one line; "" when it is.
//! \param distance and \p option name the offset for the "nothing is left" message.
std::string defect_of(const OffsetResult& r, double distance, const std::string& option);

//! A hollow part as one mesh: \p outer facing out, \p inner (its inward offset) facing into the cavity.
Mesh hollow_shell(const Mesh& outer, const Mesh& inner);

} // namespace meshoffset
