#pragma once
// Thickening an open sheet (beyond the paper): the boundary of the Minkowski sum of a sheet S
// with a ball is the offset of the closed, zero-volume surface made of S and a reversed copy of
// S glued along S's boundary. Its faces give both sides' planes, its folds (the glued boundary
// edges) half cylinders, its fold vertices caps looking across the boundary
// (offset_sheets.cpp), and distances to it are distances to S. So the offset stages run on it
// unchanged.

#include "types/mesh.h"

namespace meshoffset {

//! S followed by its reversed copy; the copy shares S's boundary vertices and duplicates the
//! others, so every edge has two faces. \pre S is a consistently oriented 2-manifold with
//! boundary (validate first; see check_sheet in the CLI).
Mesh make_two_sided(const Mesh& sheet);

} // namespace meshoffset
