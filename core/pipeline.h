#pragma once
// offset_mesh(): the stages of the paper in order (DESIGN.md pipeline table).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cloud/prefilter.h"
#include "progress.h"
#include "types/clouds.h"
#include "types/mesh.h"

namespace meshoffset {

class TriangleTree;

struct OffsetOptions {
    double distance = 0;   // d, world units; < 0: inward (offset_mesh only)
    double tolerance = 0;  // t, world units; > 0 (the CLI defaults it to 1e-3 of the diagonal)
    double resolution = 0; // r override, world units; 0 = from the tolerance
    uint64_t seed = 1;     // same seed -> same output at any thread count
    bool check = true;     // check the mesh against t (check/check_offset.h) and repair it
};

struct StageStats {
    std::string name;
    double seconds = 0;
    size_t points = 0;     // what the stage produced (points, or triangles for meshing stages)
    size_t peak_rss_kb = 0;
};

struct OffsetStats {
    std::vector<StageStats> stages;
    double distance = 0, tolerance = 0, spacing = 0, dense_spacing = 0, ball_radius = 0;
    bool spacing_capped = false;
    size_t refined_faces = 0;  // faces whose offset bends tighter than d (local spacing)
    double finest_spacing = 0;
    size_t dense_points = 0, repeat_points = 0, valid_points = 0, near_points = 0, crease_points = 0, cloud_points = 0;
    size_t crease_seeds = 0, crease_bisections = 0; // invalid points searched from; segments bisected
    size_t shallow_seeds = 0; // near points not searched from: their crease is meshed straight across
    size_t dropped_opposed = 0, prefilter_valid = 0;
    // Plane points on parts of faces certified clear (clear_sheets.h), which skipped the trim,
    // and the certificate's tests.
    size_t clear_points = 0, clear_tests = 0;
    // The solid (solid.h): input faces off its boundary, faces crossed by others, and points
    // valid by distance that lie inside it; closer_points: valid points behind a triangle within
    // d, each asked by the winding number (TrimResult::closer).
    size_t solid_faces_off = 0, solid_faces_crossed = 0, inside_points = 0, closer_points = 0;
    size_t own_face_points = 0; // sphere and cylinder points invalid by a face at their own vertex or edge, not trimmed
    std::string prefilter; // what ran, or why none did
    size_t triangles = 0, failed_edges = 0, holes_patched = 0, largest_hole = 0, patch_splits = 0, vertices_split = 0, components = 0;
    size_t boundary_edges = 0, nonmanifold_edges = 0, nonmanifold_vertices = 0;
    // The output check (absent when it did not run): the largest deviation from the offset,
    // where it is, crossing pairs, shells found inside the solid and dropped, repair rounds.
    bool checked = false, check_passed = false;
    double check_deviation = 0, check_output_deviation = 0, check_reference_deviation = 0;
    double check_where[3] = {0, 0, 0};
    size_t crossing_pairs = 0, inside_shells_dropped = 0, reference_points = 0;
    size_t interior_points = 0; // the check's test points between facing walls, off by more than t
    size_t repatched_faces = 0; // crossing triangles (and neighbours) taken out and patched again
    size_t points_inserted = 0; // points of the offset the mesh missed or bridged, added for a second ball
    size_t repair_rounds = 0, kept_round = 0; // rounds after the first; the one whose mesh was kept
    double seconds = 0;

    std::string json() const;
};

//! The sheet cloud before any trimming, with what made it (for the prefilter profile).
struct SheetCloud {
    OffsetCloud cloud;
    double distance = 0, dense_spacing = 0, trim_slack = 0, spacing = 0, gather = 0;
};

//! Sampling and offset sheets only.
SheetCloud make_sheet_cloud(const Mesh& mesh, const OffsetOptions& options);

//! Spacing caps on the input's entities (world units, +inf or empty = none), below what
//! local_spacing() chooses: the repair of regions that failed the check.
struct Refinement {
    std::vector<double> face, edge, vertex;
};

struct CloudResult {
    OrientedCloud cloud; // decimated, with normals and crease tags
    OffsetStats stats;
    // Points of the true offset (valid dense samples, crease points) and their outward normals,
    // for the check; empty unless OffsetOptions::check.
    std::vector<glm::dvec3> reference, reference_normal;
    std::vector<uint8_t> reference_corner; // 1 for corner points
    std::vector<double> face_spacing, edge_spacing, vertex_spacing; // what was used, world units
    SheetCloud sheets;   // its cloud only with sheets_only (make_sheet_cloud)
};

struct OffsetResult {
    Mesh mesh;
    OrientedCloud cloud;
    OffsetStats stats;
    bool watertight() const { return stats.boundary_edges == 0 && stats.nonmanifold_edges == 0 && stats.nonmanifold_vertices == 0; }
    //! Watertight and, where the check ran, within t with no crossing pairs.
    bool ok() const { return watertight() && (!stats.checked || stats.check_passed); }
};

struct Hooks {
    Prefilter prefilter;          // may be empty: every point is trimmed exactly
    //! Where \p prefilter is empty: asked for one as the sheets are about to be made (a device
    //! probe that ran beside the stages before). May be empty, and may return an empty one.
    std::function<Prefilter()> prefilter_later;
    Progress* progress = nullptr; // may be null
};

//! Stages up to the uniform oriented cloud (sampling .. Poisson-disk decimation); a negative
//! distance gives the inward offset's cloud, normals facing out of it.
//! \pre mesh is closed, 2-manifold, outward oriented   \throw InputError for bad options
CloudResult make_offset_cloud(const Mesh& mesh, const OffsetOptions& options, const Hooks& hooks = {});

//! make_offset_cloud() for a positive distance, or with \p sheets_only the stages up to the
//! offset sheets.
//! \param complement the mesh is given reversed, as the boundary of a part's complement (solid.h)
//! \param tree a TriangleTree of \p mesh, or null: one is made
CloudResult make_offset_cloud(const Mesh& mesh, const OffsetOptions& options, const Hooks& hooks, bool sheets_only,
                              const Refinement& refine = {}, bool complement = false, const TriangleTree* tree = nullptr);

//! The whole offset: cloud, interior ball pivoting, hole patching, checks.
OffsetResult offset_mesh(const Mesh& mesh, const OffsetOptions& options, const Hooks& hooks = {});

} // namespace meshoffset
