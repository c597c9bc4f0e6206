#pragma once
// Input as real files come (issue "real-world meshes"): the repairs that make a triangle soup
// with a meaningful inside ready for the offset, each counted so the CLI can say one line per
// kind. What is not repaired is read generously downstream: non-manifold edges and vertices
// and boundary edges get full cylinders and spheres, and the winding-number solid (solid.h)
// trims what lies inside.

#include <cstddef>
#include <string>
#include <vector>

#include "types/mesh.h"

namespace meshoffset {

struct RepairOptions {
    //! Vertices closer than this merge, as a fraction of the largest coordinate magnitude: four
    //! float roundings (STL stores floats, and copies of a vertex agree to their rounding).
    double weld_of_magnitude = 4.0 * 5.96e-8;
};

struct RepairResult {
    Mesh mesh;
    size_t welded = 0;              // vertices merged into a coincident one (within the weld distance)
    size_t degenerate_dropped = 0;  // faces of zero area, or collapsed by the weld
    size_t duplicates_dropped = 0;  // copies of a face; both of a pair facing opposite ways
    size_t faces_flipped = 0;       // turned to agree with their component's orientation
    size_t components_flipped = 0;  // components turned outward (inverted, not a cavity)
    size_t t_junctions_split = 0;   // faces split at another face's boundary vertex on their edge
    size_t holes_filled = 0;        // loops of boundary edges closed by a fan
    size_t fins_doubled = 0;        // faces with the outside behind them, given a reversed copy
    // What was found and is read generously (boundary edges: before the fans closed them).
    size_t boundary_edges = 0, nonmanifold_edges = 0, nonmanifold_vertices = 0, components = 0;
    double ambiguous_area = 0;      // fraction of the area where the winding number is not
                                    // near an integer on both sides (an open sheet: near all)

    //! One line per kind of repair or generous reading, for the CLI's warnings.
    std::vector<std::string> warnings() const;
};

RepairResult repair_input(const Mesh& mesh, const RepairOptions& options = {});

//! Throws InputError(input_topology) when the mesh bounds no solid: the winding number is
//! ambiguous over more than kMaxAmbiguousArea of its area (an open sheet: thicken it).
void require_inside(const RepairResult& r);

inline constexpr double kMaxAmbiguousArea = 0.25;

} // namespace meshoffset
