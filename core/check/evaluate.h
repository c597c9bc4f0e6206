#pragma once
// The project's evaluator (DESIGN.md "Measuring quality"): two-sided Hausdorff distance between
// an offset mesh and the true offset, crease error, topology and self-intersections.

#include <string>

#include "types/mesh.h"

namespace meshoffset {

struct EvalOptions {
    double distance = 0;  // d, world units
    double spacing = 0;   // reference/output sample spacing, world units; 0 = 1e-3 of the diagonal
    double tolerance = 0; // t, world units; 0 = 1e-3 of the diagonal. Walls facing each other
                          // closer than 4e-3 t count as touching, as in the pipeline
    uint64_t seed = 7;    // reference sampling seed (independent of the offset's)
};

struct EvalResult {
    double diagonal = 0;              // of the input
    double out_to_true = 0;           // max |dist(p, M) - d| over output samples, world units
    double true_to_out = 0;           // max distance of true-offset samples to the output
    double crease_error = 0;          // max distance of exact crease samples to the output
    double mean_abs_error = 0;        // mean |dist(p, M) - d| over output samples
    glm::dvec3 worst_output{0};       // where out_to_true is reached (an output sample)
    glm::dvec3 worst_reference{0};    // where true_to_out is reached (a true-offset sample)
    size_t crease_samples = 0, reference_samples = 0, output_samples = 0;
    size_t boundary_edges = 0, nonmanifold_edges = 0, nonmanifold_vertices = 0, inconsistent_edges = 0;
    size_t self_intersections = 0;    // pairs of non-adjacent triangles that cross
    size_t components = 0;
    long euler = 0, genus = -1;
    double min_angle_deg = 0;         // smallest triangle angle (slivers and fans show here)
    size_t slivers = 0;               // triangles with an angle below kSliverAngleDeg
    double volume = 0;

    double hausdorff() const { return out_to_true > true_to_out ? out_to_true : true_to_out; }
    std::string json() const;
};

inline constexpr double kSliverAngleDeg = 5;

//! \pre input closed and outward oriented
EvalResult evaluate_offset(const Mesh& input, const Mesh& offset, const EvalOptions& options);

//! Pairs of triangles sharing no vertex whose interiors intersect (segment-triangle tests).
size_t count_self_intersections(const Mesh& mesh);

} // namespace meshoffset
