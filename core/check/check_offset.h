#pragma once
// The check of every output (DESIGN.md "check + repair"): is the mesh the offset, within t?
// Three sides, each of which a wrong mesh fails:
//  - every triangle's vertices, edge midpoints and centroid lie at |dist(p, M) - d| <= t (and
//    finer grids on a triangle where one of those is off by more than 0.3 t), and
//    outside the solid (a closed shell inside the solid is no part of the offset);
//  - every reference point (points of the true offset: the pipeline's valid dense samples and
//    crease points) lies within t of the mesh, so a capped tube or a patched-over region fails;
//    features of the offset thinner than t (a slit, a tube) may be closed over;
//  - no two triangles cross (exact predicates).

#include <cstdint>
#include <vector>

#include "index/triangle_tree.h"
#include "types/mesh.h"

namespace meshoffset {

struct CheckOptions {
    double distance = 0;  // d > 0, world units: the mesh is meant as the outward offset of M
    double tolerance = 0; // t, world units
    //! M is given reversed, as the boundary of the complement of a part (an inward offset,
    //! offset_mesh): the solid is where M's winding number is > -1/2, not >= 1/2.
    bool complement = false;
    const std::vector<glm::dvec3>* reference = nullptr; // may be null: that side is skipped
    //! Outward normals of the reference points. A point farther than t from the mesh is a
    //! failure only where the offset solid does not come back within t in front of it
    //! (dist(p + t n, M) >= d): a slit or tube of the offset narrower than t may be closed.
    const std::vector<glm::dvec3>* reference_normal = nullptr;
    //! Where given, nonzero for corner points (three sheets meet): they are never let off that
    //! way. Their normal is the mean of the three sheets' directions, which can point back into
    //! the solid where the outside between them is wide open (gears.stl at 1 %: a corner point
    //! 1.08 t from the mesh let off). A crease point's mean of two lies in the outside between
    //! them unless the two face each other (a fold, a slit thinner than t, which may be closed).
    const std::vector<uint8_t>* reference_corner = nullptr;
    //! Where given (> 0), the trim's rule for the inside of the offset solid: a test point with
    //! two walls of M within d + gather in nearly opposite directions lies inside it (the mid-plane
    //! of a slot exactly 2d wide), however near d its distance. It is off by at least its
    //! distance to the nearest reference point less \p reference_gap, how far a point of the
    //! offset may be from the nearest reference point (the dense spacing).
    double gather = 0;
    double reference_gap = 0;
};

struct CheckResult {
    double output_deviation = 0;    // max |dist(p, M) - d| over the mesh's test points, world units
    glm::dvec3 output_where{0};
    double reference_deviation = 0; // max distance of a reference point to the mesh where one is
                                    // farther than t, world units; 0 when each is within t
    glm::dvec3 reference_where{0};
    size_t components = 0;
    std::vector<uint32_t> inside_components; // component ids (of component_of) inside the solid
    std::vector<uint32_t> component_of;      // per triangle
    size_t crossing_pairs = 0;
    std::vector<uint32_t> crossing_faces; // the triangles of those pairs, sorted, each once
    std::vector<uint32_t> missed_reference; // reference points farther than t, by index, sorted
    std::vector<glm::dvec3> off_output;     // the mesh's test points off by more than t, in mesh order
    size_t interior_points = 0;             // test points between facing walls, off by more than t
    //! Where the check failed: test points off by more than t, reference points farther than t,
    //! centroids of crossing triangles. Sorted by position in the mesh / reference.
    std::vector<glm::dvec3> failures;

    double deviation() const { return output_deviation > reference_deviation ? output_deviation : reference_deviation; }
    glm::dvec3 where() const { return output_deviation > reference_deviation ? output_where : reference_where; }
    bool passed(double tolerance) const
    {
        return deviation() <= tolerance && crossing_pairs == 0 && inside_components.empty();
    }
};

//! \param grid the pipeline's tree over \p input
CheckResult check_offset(const Mesh& input, const TriangleTree& grid, const Mesh& mesh, const CheckOptions& options);

//! The mesh without the triangles of the given components (unreferenced vertices removed).
Mesh without_components(const Mesh& mesh, const std::vector<uint32_t>& component_of, const std::vector<uint32_t>& drop);

} // namespace meshoffset
