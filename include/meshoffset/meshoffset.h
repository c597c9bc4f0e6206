#pragma once
// meshoffset's public C++ API: offsets of triangle meshes held in memory.
//
//   find_package(meshoffset REQUIRED)
//   target_link_libraries(app PRIVATE meshoffset::meshoffset)
//
//   meshoffset::TriangleMesh part = meshoffset::load("part.stl");
//   meshoffset::Result r = meshoffset::offset(part, {.distance = 0.02, .relative = true});
//   meshoffset::save(r.mesh, "part-offset.ply");
//
// Every call either returns a result within its tolerance (checked, see Stats) or throws.
// Errors: meshoffset::InputError (meshoffset/error.h) with a one-line message and a kind(),
// the same ExitCode the CLI exits with: input_corrupt, input_nonfinite, input_topology (a mesh
// without inside: thicken it), bad_distance, output_path, defective_result (an offset that
// missed its tolerance or is not watertight; Settings::keep_defective returns it instead).
// A std::logic_error is a bug in meshoffset.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "meshoffset/error.h"

namespace meshoffset {

//! A triangle mesh as flat arrays. Triangles index vertices and are counter-clockwise seen from
//! outside the solid. The input may be defective (several or overlapping shells, cracks,
//! non-manifold or flipped faces): it is read as the solid it bounds, and every repair is named
//! in Result::warnings.
struct TriangleMesh {
    std::vector<std::array<double, 3>> vertices;
    std::vector<std::array<uint32_t, 3>> triangles;
};

//! Called at the start of each stage with its name ("sample surface", "trim", ...), on the
//! calling thread.
using ProgressCallback = std::function<void(const std::string& stage)>;

struct Settings {
    double distance = 0;         // offset distance d, world units (a fraction of the bbox diagonal when
                                 // relative); < 0: inward (offset only)
    double tolerance = 0;        // accuracy promise t (Hausdorff to the true offset), same units as
                                 // distance; 0 = 1e-3 of the diagonal
    bool relative = false;       // distance and tolerance are fractions of the input's bbox diagonal
    bool force = false;          // allow |d| above 10 bbox diagonals (almost always a unit mistake)
    uint64_t seed = 1;           // same seed and input -> the same output at any thread count
    int threads = 0;             // worker threads; 0 = all cores
    bool check = true;           // check the output against t and repair it where it fails
    bool strict = false;         // refuse every input that is not a clean closed 2-manifold
    bool keep_defective = false; // return an output that failed its check instead of throwing
    ProgressCallback progress;   // may be empty
};

//! What a run made; every number of it is in `json` (the CLI's --stats report).
struct Stats {
    double distance = 0, tolerance = 0; // world units, as resolved
    size_t triangles = 0, components = 0;
    bool checked = false, check_passed = false;
    double deviation = 0;                    // the check's largest deviation, world units
    std::array<double, 3> deviation_at{};    // where it is
    size_t crossing_pairs = 0;               // pairs of output triangles that cross
    size_t repair_rounds = 0;
    double seconds = 0;
    std::string json;
};

struct Result {
    TriangleMesh mesh;
    Stats stats;
    std::vector<std::string> warnings; // one line per kind of repair of the input
};

//! The boundary of the input's Minkowski sum with a ball of radius distance (> 0), or the
//! inward offset (distance < 0): the boundary of the points at least |d| inside.
Result offset(const TriangleMesh& input, const Settings& settings);

//! An open sheet thickened by distance on both sides (its two-sided offset).
//! \throw InputError(input_topology) for a closed mesh or one that is not a consistently
//! oriented 2-manifold with a boundary
Result thicken(const TriangleMesh& sheet, const Settings& settings);

//! The part hollowed to a wall of thickness \p wall (same units as settings.distance): the
//! outside, offset first by settings.distance where that is not 0, and the cavity facing into
//! itself, as one mesh of two or more shells. Stats are of the cavity's offset.
Result hollow(const TriangleMesh& input, double wall, const Settings& settings);

//! How far \p output is from the true offset of \p input by settings.distance, measured by
//! dense sampling (the CLI's `eval`).
struct Evaluation {
    double hausdorff = 0, out_to_true = 0, true_to_out = 0; // world units
    double crease_error = 0;                                 // at the offset's concave creases
    double mean_abs_error = 0;
    size_t self_intersections = 0, boundary_edges = 0, nonmanifold_edges = 0, components = 0;
    double volume = 0;
    std::string json;
};
Evaluation evaluate(const TriangleMesh& input, const TriangleMesh& output, const Settings& settings);

//! What a mesh is and how offset will read it (the CLI's `info`).
struct MeshInfo {
    size_t vertices = 0, faces = 0, boundary_edges = 0, nonmanifold_edges = 0, nonmanifold_vertices = 0;
    size_t degenerate_faces = 0, components = 0;
    long genus = 0;
    double area = 0, volume = 0, diagonal = 0;
    bool closed_manifold = false;
    std::string read_as;               // "a clean closed 2-manifold", "the winding number's solid, ...", "no solid ..."
    std::vector<std::string> repairs;  // what reading it as a solid repairs
    std::string json;
};
MeshInfo info(const TriangleMesh& mesh);

//! Read STL (ASCII or binary), OBJ, PLY or OFF; vertices that coincide exactly are shared.
//! \throw InputError(input_missing, input_corrupt, input_nonfinite)
TriangleMesh load(const std::string& path);

//! Write by the extension (.stl .obj .ply .off), atomically (a temporary file, then rename).
//! \throw InputError(output_path)
void save(const TriangleMesh& mesh, const std::string& path);

//! "0.1.0"
const char* version();

} // namespace meshoffset
