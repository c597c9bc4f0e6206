#pragma once
// Pairs of triangles of one mesh that cross each other (self-intersections), found through a
// grid of triangle boxes and decided by exact predicates (geom/predicates.h).

#include <cstdint>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "types/mesh.h"

namespace meshoffset {

//! Triangles binned into cubic cells (PointGrid's cells: PointGrid::cell_key of
//! floor(p / cell)): every cell that a triangle's box, grown by a margin, touches. A query
//! that reaches at most the margin past a point's cell finds every triangle it could meet there.
struct TriangleBins {
    double cell = 0;
    double margin = 0;
    std::vector<glm::dvec3> lo, hi; // each triangle's box, not grown
    //! (cell key, triangle + kCore where the box not grown touches the cell too), run by run,
    //! each run sorted: its core entries come last.
    std::vector<std::pair<uint64_t, uint64_t>> entries;
    std::vector<size_t> runs; // where each cell's run starts in entries; entries.size() last
    //! Each run's cell key: ascending where the entries were sorted, in the dense array's
    //! order where they were counted into place.
    std::vector<uint64_t> keys;
    static constexpr uint64_t kCore = uint64_t(1) << 32;
    size_t cells() const { return keys.size(); }
    //! The run of the cell that holds \p p, or cells() when no triangle comes near it.
    size_t run_at(const glm::dvec3& p) const;

    //! Where the grown boxes span few enough cells (a surface of even triangles), every cell of
    //! that box has its run here (cells() for none): found without a search, and the entries
    //! counted into place without a sort. Empty otherwise.
    glm::ivec3 first_cell{0}, dims{0};
    std::vector<uint32_t> dense;
    //! Where cell \p c (absolute) is in \p dense.
    size_t dense_index(const glm::ivec3& c) const
    {
        const glm::ivec3 q = c - first_cell;
        return (size_t(q.x) * size_t(dims.y) + size_t(q.y)) * size_t(dims.z) + size_t(q.z);
    }
};
//! Cells of about two mean edges, so that a cell holds a handful of triangles.
TriangleBins bin_triangles(const Mesh& mesh, double margin);

//! Pairs (i < j) of triangles whose interiors cross: an edge of one passes through the interior
//! of the other. Triangles sharing an edge are never a pair; triangles sharing one vertex are a
//! pair when an edge opposite the shared vertex passes through the other. Sorted.
//! \param bins bin_triangles(mesh, any margin), or null to bin here
std::vector<std::pair<uint32_t, uint32_t>> crossing_pairs(const Mesh& mesh, const TriangleBins* bins = nullptr);

//! Pairs (i < j) that cross (crossing_pairs()) or lie one on the other within \p gap
//! (faces_stacked()). Sorted.
std::vector<std::pair<uint32_t, uint32_t>> crossing_or_stacked_pairs(const Mesh& mesh, double gap);

} // namespace meshoffset
