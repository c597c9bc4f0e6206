#pragma once
// Last resort for small leftover holes (paper §4.4): boundary loops of at most max_edges edges
// are closed by a minimal-area triangulation of the loop.

#include "types/mesh.h"

namespace meshoffset {

struct PatchOptions {
    size_t max_edges = 64; // loops longer than this stay open and are reported
};

struct PatchResult {
    Mesh mesh;
    size_t holes_patched = 0;
    size_t largest_patched = 0; // edges of the largest loop closed
    size_t holes_left = 0;
};

PatchResult patch_holes(const Mesh& mesh, const PatchOptions& options = {});

} // namespace meshoffset
