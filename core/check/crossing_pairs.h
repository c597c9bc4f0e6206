#pragma once
// Pairs of triangles of one mesh that cross each other (self-intersections), found through a
// grid of triangle boxes and decided by exact predicates (geom/predicates.h).

#include <cstdint>
#include <utility>
#include <vector>

#include "types/mesh.h"

namespace meshoffset {

//! Pairs (i < j) of triangles whose interiors cross: an edge of one passes through the interior
//! of the other. Triangles sharing an edge are never a pair; triangles sharing one vertex are a
//! pair when an edge opposite the shared vertex passes through the other. Sorted.
std::vector<std::pair<uint32_t, uint32_t>> crossing_pairs(const Mesh& mesh);

//! Pairs (i < j) that cross (crossing_pairs()) or lie one on the other within \p gap
//! (faces_stacked()). Sorted.
std::vector<std::pair<uint32_t, uint32_t>> crossing_or_stacked_pairs(const Mesh& mesh, double gap);

} // namespace meshoffset
