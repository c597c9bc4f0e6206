#pragma once
// Uniform grid over the triangles of a mesh, for distance queries within a fixed radius.
// Paper §3.3 uses a voxel grid of offset-distance resolution; we do the same (cell >= d).

#include <cstdint>
#include <functional>
#include <vector>

#include "geom/point_triangle.h"
#include "types/mesh.h"

namespace meshoffset {

class TriangleGrid {
public:
    //! \param cell cell edge in world units (>= the largest query radius keeps queries to 27 cells)
    TriangleGrid(const Mesh& mesh, double cell);

    //! True if some triangle is strictly closer to \p p than \p radius (early exit).
    bool any_closer(const glm::dvec3& p, double radius) const;
    //! Squared distance to the nearest triangle within \p radius, or +inf when none is.
    double distance2_within(const glm::dvec3& p, double radius) const;
    //! One pass for the validity rule: false as soon as a triangle is closer than \p limit;
    //! otherwise false if two triangles within \p radius (>= limit) are reached in nearly
    //! opposite directions ((p - c1).(p - c2) < -cos_limit |p - c1| |p - c2|: p lies between
    //! two facing walls); true else.
    bool clear_and_unopposed(const glm::dvec3& p, double limit, double radius, double cos_limit) const;
    //! The trim's three-way test in one pass: 0 if a triangle is closer than \p deep, else 1
    //! if one is closer than \p limit or two within \p radius face each other, else 2.
    int trim_class(const glm::dvec3& p, double deep, double limit, double radius, double cos_limit) const;
    //! Calls fn(triangle, closest) for every triangle whose distance to \p p is <= radius.
    void for_each_within(const glm::dvec3& p, double radius,
                         const std::function<void(uint32_t, const ClosestPoint&)>& fn) const;

    double cell() const { return cell_; }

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
