#pragma once
// Last resort for small leftover holes (paper §4.4): boundary loops of at most max_edges edges
// are closed by a minimal-area triangulation of the loop; longer ones (up to kMaxThinEdges)
// only where that patch lies within `thin` of the loop, i.e. the hole is a strip narrower than
// the tolerance (two crease lines closer together than any ball triangle can span).

#include <functional>

#include "types/mesh.h"

namespace meshoffset {

struct PatchOptions {
    size_t max_edges = 64; // loops longer than this stay open and are reported, unless thin
    double thin = 0;       // world units; 0 = no long loop is closed
    //! Optional: how far a point is off the surface the patch stands in for (world units).
    //! Of the candidate fills that cross their surroundings least, the one whose samples
    //! stray least is kept.
    std::function<double(const glm::dvec3&)> deviation;
    //! Optional, with deviation: a patch triangle that strays more than max_deviation has its
    //! longest edge split at the point `project` puts on the surface (both triangles of that
    //! edge split in two), for up to kMaxRefineRounds rounds.
    std::function<glm::dvec3(const glm::dvec3&)> project;
    double max_deviation = 0;
};

inline constexpr int kMaxRefineRounds = 6;

//! The longest loop tried as a thin strip (the fill is cubic in the loop's length).
constexpr size_t kMaxThinEdges = 512;

struct PatchResult {
    Mesh mesh;
    size_t holes_patched = 0;
    size_t largest_patched = 0; // edges of the largest loop closed
    size_t holes_left = 0;
    size_t vertices_split = 0;  // pinch vertices (two fans meeting at a point) given one copy per fan
    size_t refined = 0;         // edges split to bring straying patch triangles onto the surface
    size_t cancelled = 0;       // pairs of a face and its reverse taken out (a zero-volume shell)
};

//! Closes small holes, then splits any vertex whose faces form more than one fan (ball
//! pivoting's "join" can leave two closed fans meeting at one point) into one vertex per fan.
PatchResult patch_holes(const Mesh& mesh, const PatchOptions& options = {});

//! Takes out every face together with one that has the same corners the other way round;
//! returns the number of such pairs.
size_t cancel_opposite_faces(Mesh& mesh);

//! The vertex split alone; returns the number of copies made.
size_t split_pinched_vertices(Mesh& mesh);

} // namespace meshoffset
