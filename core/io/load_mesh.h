#pragma once
// File -> Mesh: reads STL (ASCII and binary), OBJ, PLY and OFF with io/read_formats, welds, validates.

#include <string>

#include "types/mesh.h"
#include "input/validate_mesh.h"

namespace meshoffset {

struct LoadResult {
    Mesh mesh;
    MeshReport report;          // of the mesh as returned (after welding and any flip)
    size_t welded_vertices = 0; // exact duplicates merged (not counted for STL, which shares none)
    size_t dropped_faces = 0;   // faces that collapsed to fewer than three distinct vertices
    bool flipped = false;       // the input was consistently inverted and has been turned outward
};

//! Read a mesh, weld exactly coincident vertices, fan-triangulate polygons and validate it.
//! Orientation policy: a consistently oriented closed mesh with negative signed volume is
//! inverted; it is flipped and `flipped` is set, so the caller can say so.
//! \throw InputError for a missing, unreadable, empty or corrupt file, or an unknown extension.
//!        Topology problems are not thrown here; see require_closed_manifold().
LoadResult load_mesh(const std::string& path);

//! What load_mesh does with the triangles it parsed: weld, validate, turn an inverted mesh outward.
//! \param name  the mesh's name in the message. \throw InputError(input_corrupt) when every face collapses
LoadResult prepare_mesh(Mesh mesh, const std::string& name);

//! Lower-case extension without the dot, or "" when there is none.
std::string file_extension(const std::string& path);
//! True for the formats read and written: stl, obj, ply, off.
bool is_mesh_extension(const std::string& ext);

//! Merge vertices with exactly equal coordinates and drop faces that collapse; returns the
//! number of vertices merged. Unreferenced vertices are removed.
size_t weld_exact(Mesh& mesh, size_t* dropped_faces = nullptr);

} // namespace meshoffset
