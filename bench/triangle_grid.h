#pragma once
// Uniform grid over the triangles of a mesh, for distance queries within a fixed radius: the
// index the pipeline used before its BVH, kept with only the query bench/triangle_index.cpp times.
// Paper §3.3 uses a voxel grid of offset-distance resolution; we do the same (cell >= d).

#include <cstdint>
#include <vector>

#include "geom/point_triangle.h"
#include "types/mesh.h"

namespace meshoffset {

class TriangleGrid {
public:
    //! \param cell cell edge in world units (>= the largest query radius keeps queries to 27 cells)
    TriangleGrid(const Mesh& mesh, double cell);

    //! The trim's three-way test in one pass: 0 if a triangle is closer than \p deep, else 1
    //! if one is closer than \p limit or two within \p radius face each other, else 2.
    int trim_class(const glm::dvec3& p, double deep, double limit, double radius, double cos_limit) const;

private:
    template <class F> bool visit(const glm::dvec3& p, double radius, F&& f) const;

    const Mesh& mesh_;
    double cell_;
    glm::dvec3 origin_;
    int dims_[3];
    std::vector<uint32_t> offsets_; // CSR over cells
    std::vector<uint32_t> items_;
    std::vector<glm::dvec3> lo_, hi_; // triangle AABBs
};

} // namespace meshoffset
